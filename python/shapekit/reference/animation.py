"""Plain-numpy reference of shapekit.animate's C++ parts: particle forces and the four
integrators (without collisions), the boids' steering by brute force over all pairs, linear
blend skinning, Beier-Neely image warping, and forward kinematics one matrix at a time."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Tuple

import numpy as np

if TYPE_CHECKING:  # the facade's classes, for their annotations only
    from .._flocking import Flock
    from .._mocap import Skeleton
    from .._particles import ParticleSystem


def particle_accelerations(system: ParticleSystem, x: np.ndarray, v: np.ndarray, external: Any = None) -> np.ndarray:
    """The forces of :class:`ParticleSystem` in plain numpy, divided by the masses."""
    m = system.masses[:, None]
    force = m * system.gravity - system.drag * v
    if external is not None:
        force = force + np.asarray(external, dtype=float)
    if system.attractors is not None and system.attractor_strengths is not None:
        for c, s in zip(system.attractors, system.attractor_strengths):
            d = x - c
            r = np.linalg.norm(d, axis=1, keepdims=True)
            force = force - m * s * d / np.where(r > 0, r**3, np.inf)
    if system.springs is not None:
        a, b = system.springs[:, 0], system.springs[:, 1]
        d = x[b] - x[a]
        length = np.linalg.norm(d, axis=1)
        u = d / np.where(length > 0, length, np.inf)[:, None]
        along = np.einsum("ij,ij->i", v[b] - v[a], u)
        f = (np.asarray(system.stiffness) * (length - system.rest_lengths) + np.asarray(system.damping) * along)[
            :, None
        ] * u
        np.add.at(force, a, f)
        np.add.at(force, b, -f)
    acc = force / m
    if system.fixed is not None:
        acc[system.fixed] = 0.0
    return np.asarray(acc)


def particle_steps(system: ParticleSystem, dt: float, n_steps: int) -> Tuple[np.ndarray, np.ndarray]:
    """The integrators in plain numpy, without collisions: (positions, velocities)."""
    x, v = system.positions.copy(), system.velocities.copy()

    def acc(x_: np.ndarray, v_: np.ndarray) -> np.ndarray:
        return particle_accelerations(system, x_, v_)

    for _ in range(n_steps):
        if system.integrator == "euler":
            a = acc(x, v)
            x, v = x + dt * v, v + dt * a
        elif system.integrator == "semi-implicit-euler":
            v = v + dt * acc(x, v)
            x = x + dt * v
        elif system.integrator == "verlet":
            a = acc(x, v)
            x1 = x + dt * v + 0.5 * dt * dt * a
            v = v + 0.5 * dt * (a + acc(x1, v + dt * a))
            x = x1
        else:
            k1x, k1v = v, acc(x, v)
            k2x, k2v = v + 0.5 * dt * k1v, acc(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v)
            k3x, k3v = v + 0.5 * dt * k2v, acc(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v)
            k4x, k4v = v + dt * k3v, acc(x + dt * k3x, v + dt * k3v)
            x = x + dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
            v = v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        if system.fixed is not None:
            x[system.fixed] = system.positions[system.fixed]
            v[system.fixed] = 0.0
    return x, v


def flock_steering(flock: Flock) -> np.ndarray:
    """The separation, alignment, cohesion and bounds rules by brute force in numpy, O(n²)."""
    r = flock.rules
    x, v = flock.positions, flock.velocities
    d = x[:, None, :] - x[None, :, :]
    d2 = np.einsum("ijk,ijk->ij", d, d)
    np.fill_diagonal(d2, np.inf)
    near = d2 < r["radius"] ** 2
    close = (d2 < r["separation_radius"] ** 2) & (d2 > 0)
    sep = np.einsum("ij,ijk->ik", close / np.where(close, d2, 1.0), d)
    count = near.sum(axis=1)[:, None]
    has = count > 0
    mean_v = np.where(has, (near @ v) / np.maximum(count, 1), v)
    mean_x = np.where(has, (near @ x) / np.maximum(count, 1), x)
    out = r["separation"] * sep + r["alignment"] * (mean_v - v) + r["cohesion"] * (mean_x - x)
    if flock.bounds is not None:
        lo, hi = flock.bounds
        out += r["bounds_weight"] * (np.maximum(lo - x, 0) - np.maximum(x - hi, 0))
    magnitude = np.linalg.norm(out, axis=1, keepdims=True)
    return np.asarray(
        np.where(magnitude > r["max_force"], out * r["max_force"] / np.where(magnitude > 0, magnitude, 1), out)
    )


def skin(vertices: np.ndarray, joints: np.ndarray, weights: np.ndarray, matrices: np.ndarray) -> np.ndarray:
    h = np.column_stack([vertices, np.ones(len(vertices))])
    moved = np.einsum("vkrc,vc->vkr", matrices[joints][..., :3, :], h)
    return np.asarray(np.einsum("vk,vkr->vr", weights, moved))


def warp_image(
    image: np.ndarray, destination: np.ndarray, source: np.ndarray, a: float, b: float, p: float
) -> np.ndarray:
    """Beier-Neely in numpy, vectorised over pixels and lines."""
    h, w, _ = image.shape
    y, x = np.mgrid[0:h, 0:w].astype(float)
    X = np.stack([x.ravel(), y.ravel()], axis=1)[:, None, :]  # (pixels, 1, 2)
    P, Q = destination[None, :, :2], destination[None, :, 2:]
    Ps, Qs = source[None, :, :2], source[None, :, 2:]
    e = Q - P
    length = np.linalg.norm(e, axis=2)
    perp = np.stack([-e[..., 1], e[..., 0]], axis=2)
    u = np.einsum("plk,plk->pl", X - P, e) / length**2
    v = np.einsum("plk,plk->pl", X - P, perp) / length
    es = Qs - Ps
    perp_s = np.stack([-es[..., 1], es[..., 0]], axis=2) / np.linalg.norm(es, axis=2)[..., None]
    target = Ps + u[..., None] * es + v[..., None] * perp_s
    distance = np.where(u < 0, np.linalg.norm(X - P, axis=2), np.where(u > 1, np.linalg.norm(X - Q, axis=2), np.abs(v)))
    weight = (length**p / (a + distance)) ** b
    moved = X[:, 0] + np.einsum("pl,plk->pk", weight, target - X) / weight.sum(axis=1, keepdims=True)
    sx = np.clip(moved[:, 0], 0, w - 1)
    sy = np.clip(moved[:, 1], 0, h - 1)
    c0, r0 = np.floor(sx).astype(int), np.floor(sy).astype(int)
    c1, r1 = np.minimum(c0 + 1, w - 1), np.minimum(r0 + 1, h - 1)
    fx, fy = (sx - c0)[:, None], (sy - r0)[:, None]
    top = (1 - fx) * image[r0, c0] + fx * image[r0, c1]
    bottom = (1 - fx) * image[r1, c0] + fx * image[r1, c1]
    return np.asarray(((1 - fy) * top + fy * bottom).reshape(image.shape).astype(np.float32))


def forward_kinematics(skeleton: Skeleton, motion: np.ndarray) -> np.ndarray:
    """(F, J, 4, 4) global joint transforms, per frame and per joint, from 4x4 matrices built one
    channel at a time."""
    out = np.zeros((len(motion), skeleton.n_joints, 4, 4))
    for f, row in enumerate(motion):
        for k in range(skeleton.n_joints):
            m = np.eye(4)
            m[:3, 3] = skeleton.offsets[k]
            for c, name in enumerate(skeleton.channels[k]):
                value = row[skeleton.channel_starts[k] + c]
                axis = "XYZ".index(name[0])
                if name.endswith("position"):
                    m[axis, 3] += value
                else:
                    a = np.radians(value)
                    r = np.eye(4)
                    i, j = [(1, 2), (2, 0), (0, 1)][axis]
                    r[i, i] = r[j, j] = np.cos(a)
                    r[i, j], r[j, i] = -np.sin(a), np.sin(a)
                    m = m @ r
            out[f, k] = m if skeleton.parents[k] < 0 else out[f, skeleton.parents[k]] @ m
    return out
