"""Physically based animation of rigid bodies: mass properties of closed meshes, rotation by
angular momentum, contacts against a RayScene by impulses. Exported through
:mod:`shapekit.animate`.
"""
from __future__ import annotations

from typing import Any, NamedTuple, Optional

import numpy as np

from ._faces import fan_triangles
from .mesh import Mesh, as_mesh

__all__ = ["MassProperties", "mass_properties", "RigidBody"]


class MassProperties(NamedTuple):
    """``mass`` (kg), ``volume`` (m³), ``center`` (3,) the centre of mass, ``inertia`` (3, 3)
    the inertia tensor about the centre (kg m²), in the mesh's frame."""
    mass: float
    volume: float
    center: np.ndarray
    inertia: np.ndarray


def mass_properties(mesh: Any, *, density: Optional[float] = None, mass: Optional[float] = None) -> MassProperties:
    """Mass, centre of mass and inertia tensor of the solid a closed, outward mesh bounds, of
    uniform ``density`` (kg/m³) or total ``mass`` (kg; default 1 kg): exact for the polyhedron,
    summed over the tetrahedra joining each (fan) triangle to the origin (divergence theorem),
    vectorised over triangles."""
    mesh = as_mesh(mesh)
    tri, _ = fan_triangles(mesh.face_offsets, mesh.face_indices)
    a, b, c = (mesh.vertices[tri[:, k]] for k in range(3))
    v = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0
    volume = float(v.sum())
    if not volume > 0:
        raise ValueError(f"the mesh encloses volume {volume!r}: it must be closed and wound outward")
    s = a + b + c
    center = (v[:, None] * s).sum(axis=0) / 4.0 / volume
    # ∫ x xᵀ over a tetrahedron with one corner at the origin: V/20 (Σ v vᵀ + s sᵀ)
    second = np.einsum("t,tij->ij", v / 20.0, np.einsum("ti,tj->tij", a, a) + np.einsum("ti,tj->tij", b, b) +
                       np.einsum("ti,tj->tij", c, c) + np.einsum("ti,tj->tij", s, s))
    if density is not None and mass is not None:
        raise ValueError("give density or mass, not both")
    rho = float(density) if density is not None else (1.0 if mass is None else float(mass)) / volume
    covariance = rho * (second - volume * np.outer(center, center))
    inertia = np.trace(covariance) * np.eye(3) - covariance
    return MassProperties(rho * volume, volume, center, inertia)


def _rotation_quaternion(rotation_vector: np.ndarray) -> np.ndarray:
    angle = float(np.linalg.norm(rotation_vector))
    if angle < 1e-300:
        return np.array([1.0, 0.0, 0.0, 0.0])
    return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * rotation_vector / angle])


class RigidBody:
    """A rigid solid bounded by a closed mesh, moving under gravity and bouncing off a
    :class:`shapekit.RayScene`.

    The state is the centre of mass ``position`` (m), ``orientation`` (unit quaternion
    (w, x, y, z), body to world), ``velocity`` (m/s) and ``angular_momentum`` L (world, kg m²/s);
    the angular velocity is ω = I_world⁻¹ L with I_world = R I_body Rᵀ. Each step: the impulse of
    gravity on the velocity, a drift of the position, and a rotation by the exact quaternion of
    ω dt (the torque-free L is kept exactly, so a free body's angular momentum never drifts).
    With ``colliders``, each vertex's motion over the step is cast as a ray; the hit contacts are
    answered by one impulse at their mean point along their mean normal (restitution e for the
    normal speed there, Coulomb ``friction`` coefficient bounding the tangential impulse) and the
    body is moved back out of the surface."""

    def __init__(self, mesh: Any, *, mass: float = 1.0, position: Any = None, orientation: Any = None,
                 velocity: Any = (0.0, 0.0, 0.0), angular_velocity: Any = (0.0, 0.0, 0.0), gravity: Any = None,
                 colliders: Any = None, restitution: float = 0.5, friction: float = 0.0) -> None:
        mesh = as_mesh(mesh)
        props = mass_properties(mesh, mass=mass)
        self.mass, self.inertia = props.mass, props.inertia
        self.inverse_inertia = np.linalg.inv(props.inertia)
        # The body frame has its origin at the centre of mass.
        self.body = Mesh(mesh.vertices - props.center, (mesh.face_offsets, mesh.face_indices))
        self.position = props.center.copy() if position is None else np.asarray(position, dtype=float).reshape(3)
        q = np.array([1.0, 0, 0, 0]) if orientation is None else np.asarray(orientation, dtype=float).reshape(4)
        self.orientation = q / np.linalg.norm(q)
        self.velocity = np.asarray(velocity, dtype=float).reshape(3).copy()
        self.angular_momentum = self.world_inertia() @ np.asarray(angular_velocity, dtype=float).reshape(3)
        self.gravity = np.zeros(3) if gravity is None else np.asarray(gravity, dtype=float).reshape(3)
        if colliders is not None and not hasattr(colliders, "_scene"):
            raise TypeError(f"colliders must be a shapekit.RayScene, got {type(colliders).__name__}")
        if not 0 <= restitution <= 1 or friction < 0:
            raise ValueError(f"restitution must lie in [0, 1] and friction be >= 0, got {restitution!r}, {friction!r}")
        self.colliders, self.restitution, self.friction = colliders, float(restitution), float(friction)
        self.time = 0.0
        self.contacts = 0

    def rotation(self) -> np.ndarray:
        """The 3x3 body-to-world rotation."""
        from .animate import quaternion_to_matrix

        return quaternion_to_matrix(self.orientation)

    def world_inertia(self) -> np.ndarray:
        r = self.rotation()
        return r @ self.inertia @ r.T

    @property
    def angular_velocity(self) -> np.ndarray:
        r = self.rotation()
        return r @ (self.inverse_inertia @ (r.T @ self.angular_momentum))

    def transform(self) -> np.ndarray:
        """The 4x4 body-to-world transform (column vectors)."""
        m = np.eye(4)
        m[:3, :3] = self.rotation()
        m[:3, 3] = self.position
        return m

    def mesh(self) -> Mesh:
        """The body's mesh where it is now."""
        return Mesh(self._world_vertices(), (self.body.face_offsets, self.body.face_indices))

    def _world_vertices(self) -> np.ndarray:
        return self.body.vertices @ self.rotation().T + self.position

    def kinetic_energy(self) -> float:
        """½ m |v|² + ½ ω·L in J."""
        return float(0.5 * self.mass * self.velocity @ self.velocity + 0.5 * self.angular_velocity @ self.angular_momentum)

    def energy(self) -> float:
        """Kinetic energy plus the potential -m g·x, in J."""
        return self.kinetic_energy() - float(self.mass * self.gravity @ self.position)

    def step(self, dt: float, n_steps: int = 1, *, record: bool = False) -> Optional[np.ndarray]:
        """Advance ``n_steps`` steps of ``dt`` seconds; with ``record``, returns the (n_steps, 4, 4)
        transforms after each step."""
        from .animate import quaternion_multiply

        dt = float(dt)
        if not dt > 0 or int(n_steps) < 0:
            raise ValueError(f"dt must be positive and n_steps >= 0, got {dt!r} and {n_steps!r}")
        frames = []
        for _ in range(int(n_steps)):   # per step; the vertices go to C++ as one ray batch
            before = self._world_vertices() if self.colliders is not None else None
            self.velocity = self.velocity + dt * self.gravity
            self.position = self.position + dt * self.velocity
            q = quaternion_multiply(_rotation_quaternion(self.angular_velocity * dt), self.orientation)
            self.orientation = q / np.linalg.norm(q)
            if before is not None:
                self._collide(before)
            self.time += dt
            if record:
                frames.append(self.transform())
        return np.array(frames) if record else None

    def _collide(self, before: np.ndarray) -> None:
        after = self._world_vertices()
        moving = np.linalg.norm(after - before, axis=1) > 0
        if not moving.any():
            return
        hits = self.colliders.intersect(before[moving], (after - before)[moving], tfar=np.ones(int(moving.sum())))
        hit = hits.hit
        if not hit.any():
            return
        points = hits.point[hit]
        normals = hits.normal[hit].astype(float)
        directions = (after - before)[moving][hit]
        normals *= np.where(np.einsum("ij,ij->i", normals, directions) > 0, -1.0, 1.0)[:, None]
        n = normals.mean(axis=0)
        n /= np.linalg.norm(n)
        contact = points.mean(axis=0)
        # Push the body back out: the deepest vertex returns to the surface along n.
        depth = np.max(np.einsum("ij,j->i", points - after[moving][hit], n))
        self.position = self.position + max(depth, 0.0) * n + 1e-9 * n
        r = contact - self.position
        w = self.angular_velocity
        v_contact = self.velocity + np.cross(w, r)
        approach = float(v_contact @ n)
        if approach >= 0:
            return
        self.contacts += 1
        inv_i = self.rotation() @ self.inverse_inertia @ self.rotation().T

        def effective(direction):
            return 1.0 / self.mass + direction @ np.cross(inv_i @ np.cross(r, direction), r)

        j = -(1.0 + self.restitution) * approach / effective(n)
        impulse = j * n
        tangential = v_contact - approach * n
        speed = np.linalg.norm(tangential)
        if self.friction > 0 and speed > 1e-12:
            t = tangential / speed
            impulse -= min(self.friction * j, speed / effective(t)) * t
        self.velocity = self.velocity + impulse / self.mass
        self.angular_momentum = self.angular_momentum + np.cross(r, impulse)
