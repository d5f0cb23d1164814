"""Animation: keyframes and in-betweens, quaternion rotations, morphing, physically based,
behavioural, procedural and performance-based motion, and frame-by-frame output.

The seeds' last chapter: an animation is a set of keyframes, and the frames between them (the
in-betweens) are interpolated -- linearly, or along a spline through the keys (Catmull-Rom, or
Kochanek-Bartels with tension, continuity and bias) -- with ease-in/ease-out remapping time
inside each segment so motion starts and stops gently. Rotations are interpolated as unit
quaternions by spherical linear interpolation (slerp) or its smooth spline form (squad), which
turn at constant angular speed and never leave the rotation group, unlike interpolated matrices.
Morphing turns one shape into another: per vertex for meshes of the same connectivity, and
through signed distance fields for any two closed meshes; two images morph by warping both onto
interpolated feature lines and cross-dissolving them.

Beyond keys: physically based motion integrates particles under forces (gravity, drag,
attractors, springs; explicit or semi-implicit Euler, velocity Verlet, Runge-Kutta 4) with
collisions against a :class:`shapekit.RayScene`, mass-spring cloth on a mesh
(:class:`ParticleSystem`, :func:`cloth`) and rigid bodies bounded by closed meshes
(:class:`RigidBody`, colliding with each other in a :class:`RigidWorld`); behavioural motion
lets flocking agents steer themselves (:class:`Flock`); procedural motion runs rules from initial conditions
(:class:`Procedure`, :func:`ripple`); performance-based motion plays recorded BVH motion capture
on a skeleton by forward kinematics and skins a mesh to it (:func:`read_bvh`, :class:`Skeleton`,
:func:`skin`). A :class:`Timeline` at a frame rate renders frames, written as PNGs, a GIF or an MP4 video.

Everything evaluates whole arrays of times at once; the costs are O(times x value size).
Quaternions are ``(w, x, y, z)`` with ``w`` the scalar part; matrices follow
:mod:`shapekit.transform` (column vectors, ``p' = M @ p``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Sequence, Tuple, Union

import numpy as np

from .mesh import Mesh
from .rendering import render_mesh, save_png
from .volume import Volume, mesh_to_dense_sdf

__all__ = [
    "EASINGS",
    "ease",
    "Keyframes",
    "RotationKeyframes",
    "TransformKeyframes",
    "quaternion_from_matrix",
    "quaternion_to_matrix",
    "quaternion_from_axis_angle",
    "quaternion_multiply",
    "slerp",
    "squad",
    "morph",
    "morph_sequence",
    "morph_level_set",
    "render_frames",
    "save_mesh_sequence",
    "INTEGRATORS",
    "STANDARD_GRAVITY",
    "ParticleSystem",
    "cloth",
    "cloth_springs",
    "grid_mesh",
    "Flock",
    "Procedure",
    "ripple",
    "ripple_mode_angle",
    "Skeleton",
    "MotionCapture",
    "read_bvh",
    "write_bvh",
    "skinning_weights",
    "skin",
    "Timeline",
    "save_frames",
    "save_gif",
    "has_gif_writer",
    "MassProperties",
    "mass_properties",
    "RigidBody",
    "RigidWorld",
    "warp_image",
    "morph_images",
    "save_video",
    "has_video_writer",
]

# Each maps u in [0, 1] onto [0, 1] with f(0) = 0, f(1) = 1; the ease-in ones start with zero
# speed, the ease-out ones stop with zero speed.
EASINGS: Dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "linear": lambda u: u,
    "ease-in": lambda u: u * u,
    "ease-out": lambda u: u * (2.0 - u),
    "ease-in-out": lambda u: u * u * (3.0 - 2.0 * u),
    "sine": lambda u: 0.5 - 0.5 * np.cos(np.pi * u),
}
_EASING_SLOPES: Dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "linear": lambda u: np.ones_like(u),
    "ease-in": lambda u: 2.0 * u,
    "ease-out": lambda u: 2.0 - 2.0 * u,
    "ease-in-out": lambda u: 6.0 * u * (1.0 - u),
    "sine": lambda u: 0.5 * np.pi * np.sin(np.pi * u),
}


def _easing(name: str) -> str:
    if name not in EASINGS:
        raise ValueError(f"easing must be one of {sorted(EASINGS)}, got {name!r}")
    return name


def ease(u: Any, easing: str = "ease-in-out") -> np.ndarray:
    """The easing curve ``easing`` (a key of :data:`EASINGS`) at local parameters ``u`` in
    [0, 1] (any shape; values outside are clamped)."""
    return EASINGS[_easing(easing)](np.clip(np.asarray(u, dtype=float), 0.0, 1.0))


def _finite(array: np.ndarray, name: str) -> None:
    if not np.all(np.isfinite(array)):
        bad = np.argwhere(~np.isfinite(array))[0]
        raise ValueError(f"{name} holds a non-finite value at index {tuple(int(i) for i in bad)}")


def _key_times(times: Any, n_values: int) -> np.ndarray:
    t = np.asarray(times, dtype=float)
    if t.ndim != 1 or len(t) < 1:
        raise ValueError(f"key times must be a non-empty 1-D array, got shape {t.shape}")
    if len(t) != n_values:
        raise ValueError(f"{len(t)} key times for {n_values} key values")
    _finite(t, "key times")
    steps = np.diff(t)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0))
        raise ValueError(f"key times must increase strictly: key {i + 1} at {t[i + 1]!r} follows {t[i]!r}")
    return t


class _Segments:
    """Where query times fall among the keys: segment index and local parameter in [0, 1]
    (after easing). Times outside the keys clamp to the first or last key."""

    def __init__(self, key_times: np.ndarray, t: Any, easing: str) -> None:
        self.t = np.asarray(t, dtype=float)
        _finite(self.t, "query times")
        flat = np.clip(self.t.ravel(), key_times[0], key_times[-1])
        if len(key_times) == 1:
            self.index = np.zeros(flat.shape, dtype=np.intp)
            self.raw = np.zeros(flat.shape)
            self.span = np.ones(flat.shape)
        else:
            self.index = np.clip(np.searchsorted(key_times, flat, side="right") - 1, 0, len(key_times) - 2)
            self.span = key_times[self.index + 1] - key_times[self.index]
            self.raw = (flat - key_times[self.index]) / self.span
        self.u = EASINGS[easing](self.raw)
        # d(eased u)/d(time), for velocities
        self.du_dt = _EASING_SLOPES[easing](self.raw) / self.span

    def shaped(self, values: np.ndarray) -> np.ndarray:
        return values.reshape(self.t.shape + values.shape[1:])


class Keyframes:
    """Values (any shape per key: positions, colours, scalars, whole vertex arrays) at strictly
    increasing key times, interpolated between them.

    ``interpolation`` is ``"linear"``, ``"catmull-rom"`` or ``"kochanek-bartels"`` (cubic
    Hermite through every key, tangents from the neighbouring keys; ``tension``,
    ``continuity`` and ``bias`` in [-1, 1] shape them, all zero being Catmull-Rom, tension 1
    giving zero tangents). Tangents are scaled for unevenly spaced key times so that speed is
    continuous across keys, and the ends use reflected neighbours. ``easing`` remaps time inside
    every segment (see :data:`EASINGS`). Calling the object with times of any shape returns
    values of shape ``times.shape + value_shape``; times outside the keys clamp to the ends."""

    def __init__(
        self,
        times: Any,
        values: Any,
        interpolation: str = "catmull-rom",
        *,
        tension: float = 0.0,
        continuity: float = 0.0,
        bias: float = 0.0,
        easing: str = "linear",
    ) -> None:
        v = np.asarray(values, dtype=float)
        if v.ndim < 1:
            raise ValueError("key values must have one entry per key")
        self.times = _key_times(times, len(v))
        _finite(v, "key values")
        if interpolation not in ("linear", "catmull-rom", "kochanek-bartels"):
            raise ValueError(
                f"interpolation must be 'linear', 'catmull-rom' or 'kochanek-bartels', got {interpolation!r}"
            )
        for name, value in (("tension", tension), ("continuity", continuity), ("bias", bias)):
            if not -1.0 <= float(value) <= 1.0:
                raise ValueError(f"{name} must be in [-1, 1], got {value!r}")
        if interpolation == "catmull-rom" and (tension or continuity or bias):
            interpolation = "kochanek-bartels"
        self.values = v
        self.interpolation = interpolation
        self.easing = _easing(easing)
        self.tension, self.continuity, self.bias = float(tension), float(continuity), float(bias)
        self._incoming, self._outgoing = self._tangents()

    def _tangents(self) -> Tuple[np.ndarray, np.ndarray]:
        """Kochanek-Bartels tangents per key, in units of value per segment (Hermite form)."""
        p = self.values
        if len(p) < 2:
            zero = np.zeros_like(p)
            return zero, zero
        before = np.concatenate([[2 * p[0] - p[1]], p[:-1]])  # reflected ends
        after = np.concatenate([p[1:], [2 * p[-1] - p[-2]]])
        back, ahead = p - before, after - p
        t, c, b = self.tension, self.continuity, self.bias
        outgoing = 0.5 * (1 - t) * ((1 + b) * (1 + c) * back + (1 - b) * (1 - c) * ahead)
        incoming = 0.5 * (1 - t) * ((1 + b) * (1 - c) * back + (1 - b) * (1 + c) * ahead)
        # Uneven key spacing: scale so the tangent in time units is the same on both sides.
        spans = np.diff(self.times)
        span_before = np.concatenate([[spans[0]], spans])
        span_after = np.concatenate([spans, [spans[-1]]])
        shape = (-1,) + (1,) * (p.ndim - 1)
        total = span_before + span_after
        outgoing = outgoing * (2 * span_after / total).reshape(shape)
        incoming = incoming * (2 * span_before / total).reshape(shape)
        return incoming, outgoing

    def _hermite(self, s: _Segments, derivative: bool) -> np.ndarray:
        i, u = s.index, s.u
        p0, p1 = self.values[i], self.values[np.minimum(i + 1, len(self.values) - 1)]
        shape = (-1,) + (1,) * (self.values.ndim - 1)
        u = u.reshape(shape)
        if self.interpolation == "linear":
            return np.asarray((p1 - p0) * s.du_dt.reshape(shape) if derivative else p0 + u * (p1 - p0))
        m0 = self._outgoing[i]
        m1 = self._incoming[np.minimum(i + 1, len(self.values) - 1)]
        u2, u3 = u * u, u * u * u
        if derivative:
            h = (6 * u2 - 6 * u, 3 * u2 - 4 * u + 1, -6 * u2 + 6 * u, 3 * u2 - 2 * u)
            scale = s.du_dt.reshape(shape)
        else:
            h = (2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, -2 * u3 + 3 * u2, u3 - u2)
            scale = 1.0
        return np.asarray((h[0] * p0 + h[1] * m0 + h[2] * p1 + h[3] * m1) * scale)

    def __call__(self, t: Any) -> np.ndarray:
        s = _Segments(self.times, t, self.easing)
        return s.shaped(self._hermite(s, derivative=False))

    def velocity(self, t: Any) -> np.ndarray:
        """d(value)/d(time) at times ``t``, same shape as the values (zero outside the keys is not
        enforced: the end segments' slopes are returned)."""
        s = _Segments(self.times, t, self.easing)
        return s.shaped(self._hermite(s, derivative=True))


# ---------------------------------------------------------------------------- quaternions
def _as_quaternions(q: Any, name: str = "quaternions") -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (4,):
        raise ValueError(f"{name} must have shape (..., 4) as (w, x, y, z), got {q.shape}")
    _finite(q, name)
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(norm < 1e-12):
        bad = np.argwhere(norm[..., 0] < 1e-12)[0]
        raise ValueError(f"{name}: the quaternion at index {tuple(int(i) for i in bad)} is zero")
    return np.asarray(q / norm)


def quaternion_multiply(a: Any, b: Any) -> np.ndarray:
    """Hamilton products ``a * b`` of (..., 4) quaternion arrays (broadcast): rotating by the
    result rotates by ``b`` first, then ``a``."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def quaternion_from_axis_angle(axis: Any, angle: Any) -> np.ndarray:
    """Unit quaternions (..., 4) rotating by ``angle`` radians about ``axis`` (..., 3)."""
    axis = np.asarray(axis, dtype=float)
    norm = np.linalg.norm(axis, axis=-1, keepdims=True)
    if np.any(norm < 1e-12):
        raise ValueError("a rotation axis has zero length")
    half = 0.5 * np.asarray(angle, dtype=float)[..., None]
    return np.concatenate([np.cos(half), np.sin(half) * axis / norm], axis=-1)


def quaternion_to_matrix(q: Any) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of quaternions (..., 4) (normalised first)."""
    w, x, y, z = np.moveaxis(_as_quaternions(q), -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=-1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=-1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1),
        ],
        axis=-2,
    )


def quaternion_from_matrix(m: Any) -> np.ndarray:
    """Unit quaternions (..., 4) with w >= 0 of rotation matrices (..., 3, 3) (or the upper-left
    3x3 of (..., 4, 4) transforms). Uses the largest of the four diagonal combinations, so it
    is accurate for every angle; raises ValueError for matrices that are not rotations."""
    m = np.asarray(m, dtype=float)
    if m.shape[-2:] == (4, 4):
        m = m[..., :3, :3]
    if m.shape[-2:] != (3, 3):
        raise ValueError(f"rotation matrices must have shape (..., 3, 3), got {m.shape}")
    _finite(m, "rotation matrices")
    flat = m.reshape(-1, 3, 3)
    orthogonal = np.abs(flat @ np.swapaxes(flat, 1, 2) - np.eye(3)).max(axis=(1, 2)) < 1e-6
    proper = np.linalg.det(flat) > 0
    if not np.all(orthogonal & proper):
        i = int(np.argmin(orthogonal & proper))
        raise ValueError(f"matrix {i} is not a rotation (orthogonal with determinant +1)")
    d = np.einsum("nii->ni", flat)
    trace = d.sum(axis=1)
    candidates = np.stack([1 + trace, 1 + 2 * d[:, 0] - trace, 1 + 2 * d[:, 1] - trace, 1 + 2 * d[:, 2] - trace], 1)
    pick = np.argmax(candidates, axis=1)
    q = np.empty((len(flat), 4))
    r = flat
    for k in range(4):  # four branches, each vectorised over its matrices
        sel = pick == k
        if not np.any(sel):
            continue
        s = np.sqrt(candidates[sel, k]) * 2  # 4 * |component k|
        a = r[sel]
        if k == 0:
            q[sel] = np.stack(
                [s / 4, (a[:, 2, 1] - a[:, 1, 2]) / s, (a[:, 0, 2] - a[:, 2, 0]) / s, (a[:, 1, 0] - a[:, 0, 1]) / s], 1
            )
        elif k == 1:
            q[sel] = np.stack(
                [(a[:, 2, 1] - a[:, 1, 2]) / s, s / 4, (a[:, 0, 1] + a[:, 1, 0]) / s, (a[:, 0, 2] + a[:, 2, 0]) / s], 1
            )
        elif k == 2:
            q[sel] = np.stack(
                [(a[:, 0, 2] - a[:, 2, 0]) / s, (a[:, 0, 1] + a[:, 1, 0]) / s, s / 4, (a[:, 1, 2] + a[:, 2, 1]) / s], 1
            )
        else:
            q[sel] = np.stack(
                [(a[:, 1, 0] - a[:, 0, 1]) / s, (a[:, 0, 2] + a[:, 2, 0]) / s, (a[:, 1, 2] + a[:, 2, 1]) / s, s / 4], 1
            )
    q *= np.where(q[:, :1] < 0, -1.0, 1.0)
    return q.reshape(m.shape[:-2] + (4,))


def slerp(q0: Any, q1: Any, u: Any) -> np.ndarray:
    """Spherical linear interpolation between unit quaternions q0 and q1 (..., 4) at
    parameters ``u`` (broadcast against the leading shape): constant angular speed along the
    shorter arc (q1 is negated when the two lie more than 90 degrees apart in 4-D). Nearly equal
    quaternions fall back to normalised linear interpolation. Results are unit quaternions."""
    q0, q1 = _as_quaternions(q0, "q0"), _as_quaternions(q1, "q1")
    u = np.asarray(u, dtype=float)[..., None]
    dot = np.sum(q0 * q1, axis=-1, keepdims=True)
    q1 = np.where(dot < 0, -q1, q1)
    dot = np.abs(dot)
    theta = np.arccos(np.clip(dot, -1.0, 1.0))
    sin_theta = np.sin(theta)
    near = sin_theta < 1e-9
    safe = np.where(near, 1.0, sin_theta)
    w0 = np.where(near, 1.0 - u, np.sin((1.0 - u) * theta) / safe)
    w1 = np.where(near, u, np.sin(u * theta) / safe)
    q = w0 * q0 + w1 * q1
    return np.asarray(q / np.linalg.norm(q, axis=-1, keepdims=True))


def _quaternion_log(q: np.ndarray) -> np.ndarray:
    v = q[..., 1:]
    norm_v = np.linalg.norm(v, axis=-1, keepdims=True)
    angle = np.arctan2(norm_v, q[..., :1])
    factor = np.where(norm_v < 1e-12, 1.0, angle / np.where(norm_v < 1e-12, 1.0, norm_v))
    return np.concatenate([np.zeros_like(angle), v * factor], axis=-1)


def _quaternion_exp(q: np.ndarray) -> np.ndarray:
    v = q[..., 1:]
    angle = np.linalg.norm(v, axis=-1, keepdims=True)
    factor = np.where(angle < 1e-12, 1.0, np.sin(angle) / np.where(angle < 1e-12, 1.0, angle))
    return np.concatenate([np.cos(angle), v * factor], axis=-1)


def _conjugate(q: np.ndarray) -> np.ndarray:
    return np.asarray(q * np.array([1.0, -1.0, -1.0, -1.0]))


def squad(q0: Any, a0: Any, a1: Any, q1: Any, u: Any) -> np.ndarray:
    """Shoemake's spherical quadrangle interpolation between q0 and q1 with inner control
    quaternions a0, a1 (as :class:`RotationKeyframes` computes them): a C1-continuous rotation
    spline through the keys. Shapes as in :func:`slerp`."""
    u = np.asarray(u, dtype=float)
    return slerp(slerp(q0, q1, u), slerp(a0, a1, u), 2.0 * u * (1.0 - u))


class RotationKeyframes:
    """Rotations at strictly increasing key times, as unit quaternions (N, 4) ``(w, x, y, z)``
    or rotation matrices (N, 3, 3), interpolated by ``"slerp"`` (constant angular speed per
    segment) or ``"squad"`` (smooth across keys). Consecutive keys are sign-aligned so every
    segment takes the shorter arc. Calling it with times of any shape returns unit quaternions
    of shape ``times.shape + (4,)``; :meth:`matrices` returns rotation matrices."""

    def __init__(self, times: Any, rotations: Any, interpolation: str = "slerp", *, easing: str = "linear") -> None:
        r = np.asarray(rotations, dtype=float)
        q = quaternion_from_matrix(r) if r.ndim == 3 and r.shape[1:] == (3, 3) else _as_quaternions(r, "rotations")
        if q.ndim != 2:
            raise ValueError(f"rotations must be (N, 4) quaternions or (N, 3, 3) matrices, got {r.shape}")
        self.times = _key_times(times, len(q))
        for i in range(1, len(q)):  # per key, not per query: N is the number of keys
            if np.dot(q[i - 1], q[i]) < 0:
                q[i] = -q[i]
        if interpolation not in ("slerp", "squad"):
            raise ValueError(f"interpolation must be 'slerp' or 'squad', got {interpolation!r}")
        self.quaternions, self.interpolation, self.easing = q, interpolation, _easing(easing)
        if interpolation == "squad" and len(q) > 1:
            before = np.concatenate([q[:1], q[:-1]])
            after = np.concatenate([q[1:], q[-1:]])
            inv = _conjugate(q)
            tangent = -0.25 * (
                _quaternion_log(quaternion_multiply(inv, after)) + _quaternion_log(quaternion_multiply(inv, before))
            )
            self._inner = quaternion_multiply(q, _quaternion_exp(tangent))

    def __call__(self, t: Any) -> np.ndarray:
        s = _Segments(self.times, t, self.easing)
        i, j = s.index, np.minimum(s.index + 1, len(self.quaternions) - 1)
        q0, q1 = self.quaternions[i], self.quaternions[j]
        if self.interpolation == "squad" and len(self.quaternions) > 1:
            q = squad(q0, self._inner[i], self._inner[j], q1, s.u)
        else:
            q = slerp(q0, q1, s.u)
        return s.shaped(q)

    def matrices(self, t: Any) -> np.ndarray:
        """Rotation matrices of shape ``times.shape + (3, 3)``."""
        return quaternion_to_matrix(self(t))


class TransformKeyframes:
    """Keyframed rigid-plus-scale transforms: translations (N, 3), rotations (quaternions (N, 4)
    or matrices (N, 3, 3)) and optional scales (N,) or (N, 3) at key times (N,). Translations
    and scales follow :class:`Keyframes` (``interpolation``, tension/continuity/bias), rotations
    :class:`RotationKeyframes` (``rotation_interpolation``), all with the same ``easing``.
    Calling it returns (..., 4, 4) matrices M = T · R · S for column vectors (scale first)."""

    def __init__(
        self,
        times: Any,
        translations: Any,
        rotations: Any = None,
        scales: Any = None,
        *,
        interpolation: str = "catmull-rom",
        rotation_interpolation: str = "slerp",
        easing: str = "linear",
        tension: float = 0.0,
        continuity: float = 0.0,
        bias: float = 0.0,
    ) -> None:
        translations = np.asarray(translations, dtype=float)
        if translations.ndim != 2 or translations.shape[1] != 3:
            raise ValueError(f"translations must have shape (N, 3), got {translations.shape}")
        n = len(translations)
        spline: Dict[str, Any] = dict(
            interpolation=interpolation, tension=tension, continuity=continuity, bias=bias, easing=easing
        )
        self.translation = Keyframes(times, translations, **spline)
        identity = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
        self.rotation = RotationKeyframes(
            times, identity if rotations is None else rotations, rotation_interpolation, easing=easing
        )
        if scales is None:
            scales = np.ones((n, 3))
        scales = np.asarray(scales, dtype=float)
        if scales.ndim == 1:
            scales = np.repeat(scales[:, None], 3, axis=1)
        if scales.shape != (n, 3):
            raise ValueError(f"scales must have shape (N,) or (N, 3) with N = {n}, got {scales.shape}")
        if np.any(scales <= 0):
            raise ValueError(f"scales must be positive, got {scales[np.any(scales <= 0, axis=1)][0].tolist()}")
        self.scale = Keyframes(times, scales, **spline)

    def __call__(self, t: Any) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        m = np.zeros(t.shape + (4, 4))
        m[..., :3, :3] = self.rotation.matrices(t) * self.scale(t)[..., None, :]
        m[..., :3, 3] = self.translation(t)
        m[..., 3, 3] = 1.0
        return m


# ---------------------------------------------------------------------------- morphing
def _same_connectivity(source: Mesh, target: Mesh) -> None:
    if source.n_vertices != target.n_vertices:
        raise ValueError(
            f"morph needs meshes of the same connectivity: {source.n_vertices} vertices vs "
            f"{target.n_vertices}; use morph_level_set for different meshes"
        )
    if not (
        np.array_equal(source.face_offsets, target.face_offsets)
        and np.array_equal(source.face_indices, target.face_indices)
    ):
        mismatch = np.flatnonzero(
            source.face_offsets[: len(target.face_offsets)] != target.face_offsets[: len(source.face_offsets)]
        )
        where = f" (first differing face offset at {int(mismatch[0])})" if len(mismatch) else ""
        raise ValueError(
            "morph needs meshes of the same connectivity: their faces differ"
            + where
            + "; use morph_level_set for different meshes"
        )


def morph(source: Mesh, target: Mesh, t: float) -> Mesh:
    """The in-between of two meshes of the same connectivity (same vertex count and faces) at
    ``t`` in [0, 1]: each vertex moves on the straight line from its source to its target
    position, p = (1 - t) a + t b. Returns a new Mesh with the source's faces."""
    _same_connectivity(source, target)
    t = float(t)
    if not math.isfinite(t):
        raise ValueError(f"t must be finite, got {t!r}")
    vertices = (1.0 - t) * source.vertices + t * target.vertices
    return Mesh(vertices, (source.face_offsets, source.face_indices))


def morph_sequence(source: Mesh, target: Mesh, n_frames: int, easing: str = "ease-in-out") -> List[Mesh]:
    """``n_frames`` meshes from ``source`` (first) to ``target`` (last), same connectivity,
    spaced in time by ``easing``."""
    if n_frames < 2:
        raise ValueError(f"n_frames must be at least 2, got {n_frames}")
    return [morph(source, target, float(u)) for u in ease(np.linspace(0.0, 1.0, n_frames), easing)]


def morph_level_set(
    source: Mesh, target: Mesh, t: Union[float, Sequence[float]], *, resolution: int = 64
) -> Union[Mesh, List[Mesh]]:
    """Morph between any two closed meshes through their signed distance fields: both fields are
    sampled exactly (:func:`shapekit.volume.mesh_to_dense_sdf`) on one grid of ``resolution``
    voxels along the longest side of their joint bounding box, blended as
    (1 - t) d_source + t d_target, and the zero level set of the blend is meshed (OpenVDB
    volume-to-mesh), outward wound. ``t`` may be a scalar (one Mesh) or a sequence (a list).
    Cost: O(resolution^3 log faces) for the fields, once for all t. Topology may change on the
    way, as level sets allow (two blobs merge, a hole opens)."""
    for name, mesh in (("source", source), ("target", target)):
        topo = mesh.topology()
        if not topo.is_closed:
            raise ValueError(
                f"morph_level_set needs closed meshes: the {name} has {topo.n_boundary_edges} boundary edges"
            )
    if resolution < 8:
        raise ValueError(f"resolution must be at least 8, got {resolution}")
    both = np.vstack([source.vertices, target.vertices])
    low, high = both.min(axis=0), both.max(axis=0)
    voxel = float((high - low).max()) / resolution
    # One lattice for both fields, two voxels of room around the surfaces.
    box = np.stack([np.floor(low / voxel) - 2, np.ceil(high / voxel) + 2]).astype(np.int64)
    d_source, low = mesh_to_dense_sdf(source, voxel, index_bbox=box)
    d_target, _ = mesh_to_dense_sdf(target, voxel, index_bbox=box)
    scalar = np.ndim(t) == 0
    frames = []
    for u in np.atleast_1d(np.asarray(t, dtype=float)):
        if not math.isfinite(u):
            raise ValueError(f"t must be finite, got {u!r}")
        blend = (1.0 - u) * d_source + u * d_target
        # A blend of signed distances is a level set (not an exact distance, but signed, inside
        # negative). A background beyond every value keeps all voxels active and counts as outside.
        outside = float(np.abs(blend).max()) + voxel
        grid = Volume.from_dense(blend, voxel_size=voxel, origin=tuple(low), background=outside, grid_class="level_set")
        frames.append(grid.to_mesh(0.0))
    return frames[0] if scalar else frames


# ---------------------------------------------------------------------------- output
def render_frames(
    frames: Iterable[Mesh], camera: Any, directory: Union[str, Path], *, prefix: str = "frame", **render_options: Any
) -> List[Path]:
    """Render each mesh of ``frames`` with :func:`shapekit.render` and ``camera`` (a
    :class:`shapekit.Camera`, or a callable frame index -> Camera for a moving camera) and write
    ``directory/prefix_0000.png``, ... Returns the paths written."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for i, mesh in enumerate(frames):
        cam = camera(i) if callable(camera) else camera
        render_options.pop("return_buffers", None)
        path = out / f"{prefix}_{i:04d}.png"
        save_png(path, render_mesh(mesh, cam, **render_options))
        paths.append(path)
    return paths


def save_mesh_sequence(
    frames: Iterable[Mesh], directory: Union[str, Path], *, prefix: str = "frame", format: str = "ply"
) -> List[Path]:
    """Write each mesh of ``frames`` as ``directory/prefix_0000.<format>`` (any format
    :func:`shapekit.save` writes). Returns the paths written."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for i, mesh in enumerate(frames):
        path = out / f"{prefix}_{i:04d}.{format}"
        mesh.save(str(path))
        paths.append(path)
    return paths


# The other techniques live in their own modules and are part of this namespace.
from ._flocking import Flock  # noqa: E402
from ._image_morph import morph_images, warp_image  # noqa: E402
from ._mocap import MotionCapture, Skeleton, read_bvh, skin, skinning_weights, write_bvh  # noqa: E402
from ._particles import INTEGRATORS, STANDARD_GRAVITY, ParticleSystem, cloth, cloth_springs, grid_mesh  # noqa: E402
from ._procedural import Procedure, ripple, ripple_mode_angle  # noqa: E402
from ._rigid import MassProperties, RigidBody, RigidWorld, mass_properties  # noqa: E402
from ._timeline import Timeline, has_gif_writer, has_video_writer, save_frames, save_gif, save_video  # noqa: E402
