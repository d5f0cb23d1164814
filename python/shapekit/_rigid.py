"""Physically based animation of rigid bodies: mass properties of closed meshes, rotation by
angular momentum, contacts against a RayScene and between bodies (:class:`RigidWorld`) by
impulses. Exported through
:mod:`shapekit.animate`.
"""

from __future__ import annotations

from typing import Any, NamedTuple, Optional, Tuple

import numpy as np

from ._faces import fan_triangles
from .mesh import Mesh, as_mesh
from .rays import RayScene

__all__ = ["MassProperties", "mass_properties", "RigidBody", "RigidWorld"]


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
    second = np.einsum(
        "t,tij->ij",
        v / 20.0,
        np.einsum("ti,tj->tij", a, a)
        + np.einsum("ti,tj->tij", b, b)
        + np.einsum("ti,tj->tij", c, c)
        + np.einsum("ti,tj->tij", s, s),
    )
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

    def __init__(
        self,
        mesh: Any,
        *,
        mass: float = 1.0,
        position: Any = None,
        orientation: Any = None,
        velocity: Any = (0.0, 0.0, 0.0),
        angular_velocity: Any = (0.0, 0.0, 0.0),
        gravity: Any = None,
        colliders: Any = None,
        restitution: float = 0.5,
        friction: float = 0.0,
    ) -> None:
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
        self._body_scene: Optional[RayScene] = None

    def rotation(self) -> np.ndarray:
        """The 3x3 body-to-world rotation."""
        from .animate import quaternion_to_matrix

        return quaternion_to_matrix(self.orientation)

    def world_inertia(self) -> np.ndarray:
        r = self.rotation()
        return np.asarray(r @ self.inertia @ r.T)

    @property
    def angular_velocity(self) -> np.ndarray:
        r = self.rotation()
        return np.asarray(r @ (self.inverse_inertia @ (r.T @ self.angular_momentum)))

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
        return np.asarray(self.body.vertices @ self.rotation().T + self.position)

    def kinetic_energy(self) -> float:
        """½ m |v|² + ½ ω·L in J."""
        return float(
            0.5 * self.mass * self.velocity @ self.velocity + 0.5 * self.angular_velocity @ self.angular_momentum
        )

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
        for _ in range(int(n_steps)):  # per step; the vertices go to C++ as one ray batch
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
        impulse = _contact_impulse(
            self._velocity_at(r), n, self.restitution, self.friction, lambda d: self._inverse_mass_along(r, d)
        )
        if impulse is not None:
            self.contacts += 1
            self._apply_impulse(impulse, r)

    def _velocity_at(self, r: np.ndarray) -> np.ndarray:
        """Velocity (m/s) of the body's point at r from the centre of mass (world)."""
        return np.asarray(self.velocity + np.cross(self.angular_velocity, r))

    def _inverse_mass_along(self, r: np.ndarray, direction: np.ndarray) -> float:
        """1/kg: the speed change along ``direction`` of the point at r per unit impulse there."""
        inv_i = self.rotation() @ self.inverse_inertia @ self.rotation().T
        return 1.0 / self.mass + float(direction @ np.cross(inv_i @ np.cross(r, direction), r))

    def _apply_impulse(self, impulse: np.ndarray, r: np.ndarray) -> None:
        self.velocity = self.velocity + impulse / self.mass
        self.angular_momentum = self.angular_momentum + np.cross(r, impulse)

    def _scene(self) -> RayScene:
        """A RayScene of the body's mesh in its own frame (built once), for contacts with others."""
        if self._body_scene is None:
            self._body_scene = RayScene(self.body)
            self._body_normals = self.body.face_normals()
            self._radius = float(np.linalg.norm(self.body.vertices, axis=1).max())
        return self._body_scene

    def momentum(self) -> np.ndarray:
        """The linear momentum m v (kg m/s)."""
        return np.asarray(self.mass * self.velocity)

    def angular_momentum_about(self, point: Any = (0.0, 0.0, 0.0)) -> np.ndarray:
        """The total angular momentum about a fixed world point: L + (x - point) × m v (kg m²/s)."""
        return np.asarray(
            self.angular_momentum + np.cross(self.position - np.asarray(point, dtype=float), self.momentum())
        )


def _contact_impulse(
    v_rel: np.ndarray, n: np.ndarray, restitution: float, friction: float, inverse_mass: Any
) -> Optional[np.ndarray]:
    """The impulse (N s) on the first of two touching bodies (the second gets its negative, a
    static collider none) whose contact points move apart at v_rel along the normal n (towards
    the first): None if they separate already, else Newton's restitution for the normal speed
    and Coulomb friction bounding the tangential impulse. ``inverse_mass(d)`` is the pair's
    speed change along d per unit impulse (1/kg)."""
    approach = float(v_rel @ n)
    if approach >= 0:
        return None
    j = -(1.0 + restitution) * approach / inverse_mass(n)
    impulse = j * n
    tangential = v_rel - approach * n
    speed = np.linalg.norm(tangential)
    if friction > 0 and speed > 1e-12:
        t = tangential / speed
        impulse -= min(friction * j, speed / inverse_mass(t)) * t
    return np.asarray(impulse)


class RigidWorld:
    """Rigid bodies that collide with each other as well as with their own colliders.

    Each step advances every :class:`RigidBody` (gravity, rotation, its static ``colliders``),
    then answers body-body contacts pair by pair: the vertices of each body of a pair that lie
    inside the other (tested in the other's frame against its mesh through a
    :class:`shapekit.RayScene` built once per body) give the contact, at the mean of those
    vertices and their closest surface points, along the mean of the surface normals there
    (pointing from the second body to the first), and the deepest penetration, split between
    the two by their inverse masses, moves them apart along it (their common centre of mass
    stays; for a glancing contact this shifts the total angular momentum by d n × μ (v_a - v_b),
    d the distance moved, μ the reduced mass: second order in dt). One impulse per touching pair,
    equal and opposite on the two at the same point, so it keeps linear and angular momentum
    exactly; its normal part gives
    the relative normal speed ``-e`` times its approach (``e`` the smaller restitution of the
    two; e = 1 keeps the kinetic energy exactly), Coulomb friction (the smaller coefficient)
    bounds the tangential part. Contacts are found where vertices enter the other body, so
    meshes should be fine enough that an edge cannot cross another deeply without a vertex
    following; pairs whose bounding spheres do not meet are skipped."""

    def __init__(self, bodies: Any) -> None:
        self.bodies = list(bodies)
        for body in self.bodies:
            if not isinstance(body, RigidBody):
                raise TypeError(f"a RigidWorld holds RigidBody objects, got {type(body).__name__}")
        self.time = 0.0
        self.contacts = 0

    def momentum(self) -> np.ndarray:
        """The total linear momentum (kg m/s)."""
        return np.asarray(np.sum([b.momentum() for b in self.bodies], axis=0))

    def angular_momentum(self, point: Any = (0.0, 0.0, 0.0)) -> np.ndarray:
        """The total angular momentum about a fixed world point (kg m²/s)."""
        return np.asarray(np.sum([b.angular_momentum_about(point) for b in self.bodies], axis=0))

    def kinetic_energy(self) -> float:
        """The total kinetic energy (J)."""
        return float(sum(b.kinetic_energy() for b in self.bodies))

    def energy(self) -> float:
        """Kinetic plus gravitational potential energy of all bodies (J)."""
        return float(sum(b.energy() for b in self.bodies))

    def step(self, dt: float, n_steps: int = 1, *, record: bool = False) -> Optional[np.ndarray]:
        """Advance ``n_steps`` steps of ``dt`` seconds; with ``record``, returns the
        (n_steps, n_bodies, 4, 4) transforms after each step."""
        dt = float(dt)
        if not dt > 0 or int(n_steps) < 0:
            raise ValueError(f"dt must be positive and n_steps >= 0, got {dt!r} and {n_steps!r}")
        frames = []
        for _ in range(int(n_steps)):
            for body in self.bodies:
                body.step(dt)
            for i in range(len(self.bodies)):
                for k in range(i + 1, len(self.bodies)):
                    self._collide(self.bodies[i], self.bodies[k])
            self.time += dt
            if record:
                frames.append([b.transform() for b in self.bodies])
        return np.array(frames) if record else None

    @staticmethod
    def _inside(body: RigidBody, other: RigidBody) -> Optional[Tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """The world vertices of ``body`` inside ``other``, their closest points on other's
        surface and other's outward normals there (world)."""
        scene = other._scene()
        rot = other.rotation()
        local = (body._world_vertices() - other.position) @ rot  # into other's frame
        near = np.linalg.norm(local, axis=1) <= other._radius
        if not near.any():
            return None
        local = local[near]
        inside = scene.contains(local)
        if not inside.any():
            return None
        closest = scene.closest_point(local[inside])

        def to_world(p: np.ndarray) -> np.ndarray:
            return np.asarray(p @ rot.T + other.position)

        return to_world(local[inside]), to_world(closest.point), other._body_normals[closest.face_id] @ rot.T

    def _collide(self, a: RigidBody, b: RigidBody) -> None:
        a._scene(), b._scene()
        if np.linalg.norm(a.position - b.position) > a._radius + b._radius:
            return
        into_b, into_a = self._inside(a, b), self._inside(b, a)
        if into_b is None and into_a is None:
            return
        points, normals, depths = [], [], []
        for found, sign in ((into_b, 1.0), (into_a, -1.0)):  # normals from b towards a
            if found is not None:
                vertices, surface, n = found
                points.append((vertices + surface) / 2)
                normals.append(sign * n)
                depths.append(np.linalg.norm(vertices - surface, axis=1))
        n = np.concatenate(normals).mean(axis=0)
        if not np.linalg.norm(n) > 0:
            return
        n /= np.linalg.norm(n)
        contact = np.concatenate(points).mean(axis=0)
        # Apart by the deepest penetration (and a hair), about their common centre of mass.
        apart = float(np.concatenate(depths).max()) + 1e-9 * (a._radius + b._radius)
        share = b.mass / (a.mass + b.mass)
        for body, move in ((a, share * apart * n), (b, -(1.0 - share) * apart * n)):
            before = body._world_vertices() if body.colliders is not None else None
            body.position = body.position + move
            if before is not None:  # the push is a motion too: not through the body's colliders
                body._collide(before)
        ra, rb = contact - a.position, contact - b.position
        impulse = _contact_impulse(
            a._velocity_at(ra) - b._velocity_at(rb),
            n,
            min(a.restitution, b.restitution),
            min(a.friction, b.friction),
            lambda d: a._inverse_mass_along(ra, d) + b._inverse_mass_along(rb, d),
        )
        if impulse is None:
            return
        self.contacts += 1
        a._apply_impulse(impulse, ra)
        b._apply_impulse(-impulse, rb)
