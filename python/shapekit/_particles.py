"""Physically based animation: particles under forces, integrators, collisions, mass-spring cloth.

Exported through :mod:`shapekit.animate`; the steps run in C++ over whole arrays.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

from . import _checks, _core
from .graph import edges as mesh_edges
from .mesh import Mesh, as_mesh

__all__ = ["INTEGRATORS", "STANDARD_GRAVITY", "ParticleSystem", "cloth", "cloth_springs", "grid_mesh"]

INTEGRATORS = ("euler", "semi-implicit-euler", "verlet", "rk4")
# Standard gravity along -z (m/s^2), for scenes with z up.
STANDARD_GRAVITY = np.array([0.0, 0.0, -9.80665])


def _rows(value: Any, n: int, name: str, default: Optional[float] = None) -> np.ndarray:
    if value is None:
        value = 0.0 if default is None else default
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"{name} must be a scalar or have shape ({n},), got {a.shape}")
    return np.ascontiguousarray(a)


def _points(value: Any, name: str, n: Optional[int] = None) -> np.ndarray:
    a = np.array(value, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3 or (n is not None and len(a) != n):
        want = f"({n}, 3)" if n is not None else "(n, 3)"
        raise ValueError(f"{name} must have shape {want}, got {a.shape}")
    return a


def _scalar_or_rows(value: Any, n: int, name: str) -> Any:
    """A float (one value for all springs) or a contiguous (n,) array, as the core takes them."""
    a = np.asarray(value, dtype=float)
    return float(a) if a.ndim == 0 else _rows(a, n, name)


class ParticleSystem:
    """Point masses under forces, advanced in time by an integrator.

    ``positions`` (n, 3) in m, ``velocities`` (n, 3) in m/s (zero when None), ``masses`` in kg
    (scalar or (n,)), ``fixed`` an (n,) bool mask of particles that never move (pinned cloth
    corners, spring anchors). Forces: uniform ``gravity`` (3-vector acceleration, m/s², zero when
    None; :data:`STANDARD_GRAVITY` is -9.80665 along z), linear ``drag`` F = -drag v (N s/m),
    Hooke ``springs`` (m, 2) with ``rest_lengths`` (m; the current lengths when None),
    ``stiffness`` (N/m) and ``damping`` (N s/m, along the spring) as scalars or per spring, and
    point ``attractors`` (k, 3) pulling with acceleration strength (x - c)/|x - c|³ toward each
    centre (``attractor_strengths`` G M in m³/s²). ``colliders``: a :class:`shapekit.RayScene`
    whose shapes the particles bounce off (each step is cast as a ray, so fast particles do not
    pass through thin or open surfaces) with ``restitution`` (normal speed kept, 0..1) and
    ``friction`` (tangential speed lost, 0..1); with ``radius`` (m) > 0 the particles are balls
    kept that far from the shapes' closest points. ``integrator``: one of :data:`INTEGRATORS`
    (explicit Euler, semi-implicit Euler, velocity Verlet, classical Runge-Kutta 4)."""

    def __init__(
        self,
        positions: Any,
        velocities: Any = None,
        masses: Any = 1.0,
        *,
        fixed: Any = None,
        gravity: Any = None,
        drag: float = 0.0,
        springs: Any = None,
        rest_lengths: Any = None,
        stiffness: Any = 0.0,
        damping: Any = 0.0,
        attractors: Any = None,
        attractor_strengths: Any = None,
        colliders: Any = None,
        restitution: float = 1.0,
        friction: float = 0.0,
        radius: float = 0.0,
        integrator: str = "semi-implicit-euler",
    ) -> None:
        self.positions = _points(positions, "positions")
        n = len(self.positions)
        self.velocities = np.zeros((n, 3)) if velocities is None else _points(velocities, "velocities", n)
        self.masses = _rows(masses, n, "masses")
        self.fixed = None if fixed is None else np.ascontiguousarray(np.asarray(fixed, dtype=bool).reshape(-1))
        if self.fixed is not None and self.fixed.shape != (n,):
            raise ValueError(f"fixed must have shape ({n},), got {self.fixed.shape}")
        self.gravity = np.zeros(3) if gravity is None else np.asarray(gravity, dtype=float).reshape(3)
        self.drag = float(drag)
        self.springs = None
        self.rest_lengths = None
        if springs is not None:
            self.springs = np.ascontiguousarray(np.asarray(springs, dtype=np.int32).reshape(-1, 2))
            bad = (self.springs < 0) | (self.springs >= n)
            if bad.any():
                e = int(np.argwhere(bad)[0, 0])
                raise ValueError(f"spring {e} joins particles {self.springs[e].tolist()}, outside 0..{n - 1}")
            if rest_lengths is None:
                d = self.positions[self.springs[:, 1]] - self.positions[self.springs[:, 0]]
                rest_lengths = np.linalg.norm(d, axis=1)
            m = len(self.springs)
            self.rest_lengths = _rows(rest_lengths, m, "rest_lengths")
            self.stiffness = _scalar_or_rows(stiffness, m, "stiffness")
            self.damping = _scalar_or_rows(damping, m, "damping")
        else:
            self.stiffness, self.damping = 0.0, 0.0
        self.attractors = None if attractors is None else _points(attractors, "attractors")
        self.attractor_strengths: Optional[np.ndarray] = None
        if self.attractors is not None:
            self.attractor_strengths = _rows(attractor_strengths, len(self.attractors), "attractor_strengths", 1.0)
        if colliders is not None and not hasattr(colliders, "_scene"):
            raise TypeError(f"colliders must be a shapekit.RayScene, got {type(colliders).__name__}")
        self.colliders = colliders
        if not 0.0 <= float(restitution) <= 1.0 or not 0.0 <= float(friction) <= 1.0:
            raise ValueError(f"restitution and friction must lie in [0, 1], got {restitution!r} and {friction!r}")
        self.restitution, self.friction = float(restitution), float(friction)
        if not float(radius) >= 0:
            raise ValueError(f"radius must be >= 0, got {radius!r}")
        self.radius = float(radius)
        if integrator not in INTEGRATORS:
            raise ValueError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
        self.integrator = integrator
        self.time = 0.0
        self.collisions = 0

    @property
    def n_particles(self) -> int:
        return len(self.positions)

    def _force_args(self, external: Any) -> Tuple[Any, ...]:
        n = self.n_particles
        ext = None if external is None else np.ascontiguousarray(_points(external, "external forces", n))
        fixed = None if self.fixed is None else self.fixed.astype(np.uint8)
        return (
            self.positions,
            self.velocities,
            self.masses,
            fixed,
            self.gravity,
            self.drag,
            ext,
            self.springs,
            self.rest_lengths,
            self.stiffness,
            self.damping,
            self.attractors,
            self.attractor_strengths,
        )

    def accelerations(self, external: Any = None) -> np.ndarray:
        """Accelerations (n, 3) in m/s² at the current state (zero for fixed particles);
        ``external`` is an optional (n, 3) array of extra forces in N."""
        result = _core.animation.particle_accelerations(*self._force_args(external))
        return _checks.animate.particle_accelerations(result, self, external)

    def step(self, dt: float, n_steps: int = 1, *, external: Any = None, record_every: int = 0) -> Optional[np.ndarray]:
        """Advance ``n_steps`` steps of ``dt`` seconds (``external`` forces, (n, 3) in N, held
        constant). With ``record_every`` = k > 0 returns the positions after every k-th step,
        shape (n_steps // k, n, 3); else None. Cost O(n_steps (n + springs)), plus a ray per
        moving particle per step with colliders."""
        dt, n_steps = float(dt), int(n_steps)
        if n_steps < 0:
            raise ValueError(f"n_steps must be >= 0, got {n_steps}")
        scene = None if self.colliders is None else self.colliders._scene
        motion = (
            self.integrator,
            dt,
            n_steps,
            scene,
            self.restitution,
            self.friction,
            1e-6,
            4,
            self.radius,
            max(1, int(record_every)),
            record_every > 0,
        )
        x, v, trajectory, hits = _core.animation.particle_simulate(*(self._force_args(external) + motion))
        self.positions, self.velocities = x, v
        self.time += dt * n_steps
        self.collisions += int(hits)
        return trajectory if record_every > 0 else None

    def run(self, dt: float, n_steps: int, *, record_every: int = 1, external: Any = None) -> np.ndarray:
        """:meth:`step`, returning the recorded positions (n_steps // record_every, n, 3)."""
        trajectory = self.step(dt, n_steps, external=external, record_every=max(1, int(record_every)))
        assert trajectory is not None  # recorded: record_every >= 1
        return trajectory

    # ------------------------------------------------------------------ measures
    def kinetic_energy(self) -> float:
        """½ Σ m |v|² in J."""
        return float(0.5 * np.sum(self.masses * np.einsum("ij,ij->i", self.velocities, self.velocities)))

    def potential_energy(self) -> float:
        """Gravity (-Σ m g·x), springs (Σ ½ k (L - L0)²) and attractors (-Σ m G M / r), in J."""
        energy = -float(np.sum(self.masses * (self.positions @ self.gravity)))
        if self.springs is not None:
            d = self.positions[self.springs[:, 1]] - self.positions[self.springs[:, 0]]
            stretch = np.linalg.norm(d, axis=1) - self.rest_lengths
            energy += float(np.sum(0.5 * np.asarray(self.stiffness) * stretch**2))
        if self.attractors is not None and self.attractor_strengths is not None:
            r = np.linalg.norm(self.positions[:, None, :] - self.attractors[None], axis=2)
            energy -= float(np.sum(self.masses[:, None] * self.attractor_strengths[None] / r))
        return energy

    def energy(self) -> float:
        """Kinetic plus potential energy in J."""
        return self.kinetic_energy() + self.potential_energy()

    def momentum(self) -> np.ndarray:
        """Σ m v, (3,) in kg m/s."""
        p: np.ndarray = self.masses @ self.velocities
        return p

    def mesh(self, faces: Any) -> Mesh:
        """A Mesh of the current positions with ``faces`` (a Mesh's, or anything Mesh takes)."""
        if isinstance(faces, Mesh):
            faces = (faces.face_offsets, faces.face_indices)
        return Mesh(self.positions.copy(), faces)


# ---------------------------------------------------------------------------- cloth
def grid_mesh(
    rows: int, columns: int, size: Sequence[float] = (1.0, 1.0), center: Sequence[float] = (0.0, 0.0, 0.0)
) -> Mesh:
    """A flat grid of (rows - 1) x (columns - 1) quads in the plane z = center[2], ``size``
    (width along x, depth along y) in m, vertex (i, j) at index i * columns + j, faces wound
    counter-clockwise seen from +z."""
    rows, columns = int(rows), int(columns)
    if rows < 2 or columns < 2:
        raise ValueError(f"a grid needs at least 2 x 2 vertices, got {rows} x {columns}")
    width, depth = (float(s) for s in size)
    x = np.linspace(-width / 2, width / 2, columns) + center[0]
    y = np.linspace(-depth / 2, depth / 2, rows) + center[1]
    gx, gy = np.meshgrid(x, y)
    vertices = np.column_stack([gx.ravel(), gy.ravel(), np.full(rows * columns, float(center[2]))])
    i, j = np.meshgrid(np.arange(rows - 1), np.arange(columns - 1), indexing="ij")
    a = (i * columns + j).ravel()
    faces = np.column_stack([a, a + 1, a + columns + 1, a + columns])
    return Mesh(vertices, faces)


def cloth_springs(mesh: Any, *, shear: bool = True, bend: bool = True) -> Dict[str, np.ndarray]:
    """The springs of a mass-spring surface on ``mesh``'s vertices, as ``{"structural",
    "shear", "bend"}`` (m, 2) int32 arrays: structural along every edge; shear across the
    diagonals of every quad; bend between the two ends of every pair of edges meeting at a vertex
    in a nearly straight line (within about 8 degrees: the next-but-one neighbours along a grid
    line), which resists folding."""
    mesh = as_mesh(mesh)
    structural = mesh_edges(mesh).astype(np.int32)
    out = {"structural": structural, "shear": np.zeros((0, 2), np.int32), "bend": np.zeros((0, 2), np.int32)}
    sizes = np.diff(mesh.face_offsets)
    if shear and np.any(sizes == 4):
        quads = mesh.face_indices[mesh.face_offsets[:-1][sizes == 4, None] + np.arange(4)]
        pairs = np.vstack([quads[:, [0, 2]], quads[:, [1, 3]]])
        out["shear"] = np.unique(np.sort(pairs, axis=1), axis=0).astype(np.int32)
    if bend and len(structural):
        n = mesh.n_vertices
        both = np.vstack([structural, structural[:, ::-1]])
        order = np.argsort(both[:, 0], kind="stable")
        centre, other = both[order, 0], both[order, 1]
        degree = np.bincount(centre, minlength=n)
        start = np.concatenate([[0], np.cumsum(degree)[:-1]])
        width = int(degree.max())
        table = np.full((n, width), -1)
        table[centre, np.arange(len(centre)) - start[centre]] = other
        valid = table >= 0
        d = mesh.vertices[np.where(valid, table, 0)] - mesh.vertices[:, None, :]
        d /= np.maximum(np.linalg.norm(d, axis=2, keepdims=True), 1e-300)
        cosine = np.einsum("nik,njk->nij", d, d)
        straight = (cosine < -0.99) & valid[:, :, None] & valid[:, None, :]
        straight &= np.triu(np.ones((width, width), bool), 1)[None]
        v, i, j = np.nonzero(straight)
        pairs = np.sort(np.column_stack([table[v, i], table[v, j]]), axis=1)
        out["bend"] = np.unique(pairs, axis=0).astype(np.int32) if len(pairs) else out["bend"]
    return out


def cloth(
    mesh: Any,
    *,
    mass: float = 1.0,
    stiffness: float = 500.0,
    shear_stiffness: Optional[float] = None,
    bend_stiffness: Optional[float] = None,
    damping: float = 0.5,
    fixed: Any = None,
    **options: Any,
) -> ParticleSystem:
    """A mass-spring surface on ``mesh`` (e.g. :func:`grid_mesh`): one particle per vertex
    sharing the total ``mass`` (kg) equally, the springs of :func:`cloth_springs` at rest in the
    mesh's shape with ``stiffness`` (structural, N/m), ``shear_stiffness`` and
    ``bend_stiffness`` (default 1/2 and 1/10 of it; 0 leaves that set out), ``damping`` (N s/m)
    on every spring, ``fixed`` a mask or indices of pinned vertices. Other keywords (gravity,
    drag, colliders, restitution, friction, integrator) go to :class:`ParticleSystem`."""
    mesh = as_mesh(mesh)
    shear_k = 0.5 * stiffness if shear_stiffness is None else float(shear_stiffness)
    bend_k = 0.1 * stiffness if bend_stiffness is None else float(bend_stiffness)
    sets = cloth_springs(mesh, shear=shear_k > 0, bend=bend_k > 0)
    springs = np.vstack([sets["structural"], sets["shear"], sets["bend"]])
    k = np.concatenate(
        [
            np.full(len(sets["structural"]), float(stiffness)),
            np.full(len(sets["shear"]), shear_k),
            np.full(len(sets["bend"]), bend_k),
        ]
    )
    n = mesh.n_vertices
    if fixed is not None:
        f = np.asarray(fixed)
        if f.dtype != bool:
            mask = np.zeros(n, bool)
            mask[f.astype(np.intp)] = True
            f = mask
        fixed = f
    return ParticleSystem(
        mesh.vertices,
        masses=float(mass) / n,
        fixed=fixed,
        springs=springs,
        stiffness=k,
        damping=float(damping),
        **options,
    )
