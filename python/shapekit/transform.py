"""Affine and projective 4x4 transforms for 3-D points, normals and meshes.

Convention
----------
Every matrix in this module is a ``(4, 4)`` ``float64`` homogeneous matrix
that acts on **column vectors**: a point ``p = (x, y, z)`` is lifted to
``(x, y, z, 1)`` and transformed as ``p' = M @ p``.  Translations therefore
live in the last *column* (``M[:3, 3]``) and an affine matrix has the last
*row* ``[0, 0, 0, 1]``.  Composition follows matrix multiplication:
``compose(A, B, C) == A @ B @ C``, which means ``C`` is applied **first**,
then ``B``, then ``A``.  Angles are in radians and rotations are
right-handed (counter-clockwise when looking down the axis toward the
origin).

Many textbooks use the row-vector form instead, ``P' = P · T``, where ``P``
is a ``(n, 4)`` array whose rows are points.  The two forms describe the same
transform when ``T = M.T``; :func:`to_row_form` and :func:`from_row_form`
convert between them.  In the row form the composition order reverses:
``P · T_C · T_B · T_A`` applies ``C`` first.

>>> import numpy as np
>>> from shapekit.transform import (apply, compose, rotation_z, translation,
...                                 to_row_form)
>>> M = compose(translation([1.0, 0.0, 0.0]), rotation_z(np.pi / 2))
>>> pts = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
>>> column = (M @ np.c_[pts, np.ones(2)].T).T[:, :3]   # p' = M @ p
>>> row = (np.c_[pts, np.ones(2)] @ to_row_form(M))[:, :3]   # P' = P . T
>>> np.allclose(column, row), np.allclose(column, apply(M, pts))
(True, True)
>>> np.round(column, 12) + 0.0   # rotate first, then translate
array([[ 1.,  1.,  0.],
       [-1.,  0.,  0.]])

Inputs are validated: arrays of the wrong shape raise :class:`ValueError`
naming the expected and the actual shape, non-finite entries raise
:class:`ValueError` naming the offending index, and degenerate geometry
(zero-length axis, ``look_at`` with ``up`` parallel to the view direction,
singular matrices) raises :class:`ValueError` with an explanation.
"""

from __future__ import annotations

import math
from typing import Any, Protocol, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "translation",
    "scaling",
    "rotation_x",
    "rotation_y",
    "rotation_z",
    "rotation",
    "shear",
    "reflection",
    "compose",
    "inverse",
    "is_affine",
    "is_rigid",
    "to_row_form",
    "from_row_form",
    "look_at",
    "perspective",
    "frustum",
    "orthographic",
    "viewport",
    "project",
    "apply",
    "apply_to_normals",
    "apply_to_mesh",
]

Matrix = NDArray[np.float64]
"""A ``(4, 4)`` float64 homogeneous transform."""

_AFFINE_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])
# Tolerance used to decide whether the orthogonal fast path of ``inverse`` is
# exact enough; far tighter than the public ``tol`` defaults so the fast path
# never trades accuracy for speed.
_FAST_PATH_TOL = 1e-12


class MeshLike(Protocol):
    """Anything with an ``(n, 3)`` ``vertices`` array and a ``copy()`` method."""

    vertices: Any

    def copy(self) -> Any: ...


_MeshT = TypeVar("_MeshT", bound=MeshLike)


# --------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------


def _check_finite(arr: NDArray[np.float64], name: str) -> None:
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        index = tuple(int(i) for i in bad)
        where = index[0] if len(index) == 1 else index
        raise ValueError(f"{name} contains a non-finite value {float(arr[tuple(bad)])!r} at index {where}")


def _as_float_array(value: ArrayLike, name: str) -> NDArray[np.float64]:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real numeric array: {exc}") from None
    return arr


def _as_matrix(value: ArrayLike, name: str = "M") -> Matrix:
    arr = _as_float_array(value, name)
    if arr.shape != (4, 4):
        raise ValueError(f"{name} must have shape (4, 4), got shape {arr.shape}")
    _check_finite(arr, name)
    return arr


def _as_vec3(value: ArrayLike, name: str) -> NDArray[np.float64]:
    arr = _as_float_array(value, name)
    if arr.shape != (3,):
        raise ValueError(f"{name} must have shape (3,), got shape {arr.shape}")
    _check_finite(arr, name)
    return arr


def _as_points(value: ArrayLike, name: str = "points") -> NDArray[np.float64]:
    arr = _as_float_array(value, name)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name} must have shape (n, 3), got shape {arr.shape}")
    _check_finite(arr, name)
    return arr


def _as_scalar(value: float, name: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {x!r}")
    return x


def _unit(v: NDArray[np.float64], name: str) -> NDArray[np.float64]:
    norm = float(np.linalg.norm(v))
    if norm == 0.0:
        raise ValueError(f"{name} must be a non-zero vector, got {v.tolist()}")
    return v / norm


def _about_center(linear: NDArray[np.float64], center: ArrayLike | None) -> Matrix:
    """Embed a 3x3 linear map in a 4x4 matrix that keeps ``center`` fixed."""
    M = np.eye(4)
    M[:3, :3] = linear
    if center is not None:
        c = _as_vec3(center, "center")
        M[:3, 3] = c - linear @ c
    return M


# --------------------------------------------------------------------------
# basic affine transforms
# --------------------------------------------------------------------------


def translation(t: ArrayLike) -> Matrix:
    """Return the ``(4, 4)`` float64 matrix translating points by ``t``.

    ``t`` is a length-3 offset ``(tx, ty, tz)`` in the same length units as
    the points; the result is the identity with ``t`` in the last column, so
    ``translation(t) @ (x, y, z, 1) == (x + tx, y + ty, z + tz, 1)``.
    """
    M = np.eye(4)
    M[:3, 3] = _as_vec3(t, "t")
    return M


def scaling(s: float | ArrayLike, center: ArrayLike | None = None) -> Matrix:
    """Return the ``(4, 4)`` float64 matrix scaling by ``s`` about ``center``.

    ``s`` is a dimensionless scalar (uniform scale) or a length-3 sequence
    ``(sx, sy, sz)`` of per-axis factors; negative factors mirror and zero
    factors flatten (such a matrix is singular).  ``center`` is an optional
    length-3 point that stays fixed (default: the origin), i.e. the result is
    ``translation(c) @ S @ translation(-c)``.
    """
    arr = _as_float_array(s, "s")
    if arr.shape == ():
        factors = np.full(3, float(arr))
        _check_finite(factors, "s")
    elif arr.shape == (3,):
        _check_finite(arr, "s")
        factors = arr
    else:
        raise ValueError(f"s must be a scalar or have shape (3,), got shape {arr.shape}")
    return _about_center(np.diag(factors), center)


def rotation_x(angle: float) -> Matrix:
    """Return the ``(4, 4)`` float64 rotation by ``angle`` radians about +x.

    The rotation is right-handed: counter-clockwise when looking down the
    +x axis toward the origin, so ``rotation_x(pi/2)`` maps +y to +z.
    """
    a = _as_scalar(angle, "angle")
    c, s = math.cos(a), math.sin(a)
    return _about_center(np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]), None)


def rotation_y(angle: float) -> Matrix:
    """Return the ``(4, 4)`` float64 rotation by ``angle`` radians about +y.

    The rotation is right-handed: counter-clockwise when looking down the
    +y axis toward the origin, so ``rotation_y(pi/2)`` maps +z to +x.
    """
    a = _as_scalar(angle, "angle")
    c, s = math.cos(a), math.sin(a)
    return _about_center(np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]), None)


def rotation_z(angle: float) -> Matrix:
    """Return the ``(4, 4)`` float64 rotation by ``angle`` radians about +z.

    The rotation is right-handed: counter-clockwise when looking down the
    +z axis toward the origin, so ``rotation_z(pi/2)`` maps +x to +y.
    """
    a = _as_scalar(angle, "angle")
    c, s = math.cos(a), math.sin(a)
    return _about_center(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), None)


def rotation(axis: ArrayLike, angle: float, center: ArrayLike | None = None) -> Matrix:
    """Return the ``(4, 4)`` float64 rotation by ``angle`` radians about ``axis``.

    ``axis`` is a non-zero length-3 direction (any length; it is normalised)
    and the rotation is right-handed about it (counter-clockwise looking down
    ``axis`` toward its base), computed with Rodrigues' formula
    ``R = cos(a) I + sin(a) [k]x + (1 - cos(a)) k k^T``.  The axis passes
    through the optional length-3 point ``center`` (default: the origin),
    which stays fixed.  A zero axis raises :class:`ValueError`.
    """
    k = _unit(_as_vec3(axis, "axis"), "axis")
    a = _as_scalar(angle, "angle")
    c, s = math.cos(a), math.sin(a)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    R = c * np.eye(3) + s * kx + (1.0 - c) * np.outer(k, k)
    return _about_center(R, center)


def shear(
    xy: float = 0.0,
    xz: float = 0.0,
    yx: float = 0.0,
    yz: float = 0.0,
    zx: float = 0.0,
    zy: float = 0.0,
) -> Matrix:
    """Return the ``(4, 4)`` float64 shear matrix with dimensionless factors.

    Each argument is named *offset coordinate* then *driving coordinate*:
    ``xy`` adds ``xy * y`` to ``x``, ``xz`` adds ``xz * z`` to ``x``, ``yx``
    adds ``yx * x`` to ``y``, and so on, i.e. ``x' = x + xy*y + xz*z``,
    ``y' = y + yx*x + yz*z``, ``z' = z + zx*x + zy*y``.  Factor ``ab`` sits at
    ``M[a, b]``; a shear by angle ``theta`` uses the factor ``tan(theta)``.
    """
    M = np.eye(4)
    names = {"xy": (0, 1), "xz": (0, 2), "yx": (1, 0), "yz": (1, 2), "zx": (2, 0), "zy": (2, 1)}
    values = {"xy": xy, "xz": xz, "yx": yx, "yz": yz, "zx": zx, "zy": zy}
    for key, (i, j) in names.items():
        M[i, j] = _as_scalar(values[key], key)
    return M


def reflection(normal: ArrayLike, point: ArrayLike | None = None) -> Matrix:
    """Return the ``(4, 4)`` float64 mirror through a plane.

    The plane has the non-zero length-3 ``normal`` (normalised internally)
    and passes through the optional length-3 ``point`` (default: the origin):
    ``p' = p - 2 ((p - point) . n) n``.  The linear part ``I - 2 n n^T`` has
    determinant -1.
    """
    n = _unit(_as_vec3(normal, "normal"), "normal")
    return _about_center(np.eye(3) - 2.0 * np.outer(n, n), point)


# --------------------------------------------------------------------------
# composition, inversion, classification
# --------------------------------------------------------------------------


def compose(*matrices: ArrayLike) -> Matrix:
    """Return the ``(4, 4)`` float64 product ``matrices[0] @ ... @ matrices[-1]``.

    With column vectors the **last** matrix is applied first:
    ``compose(A, B, C) @ p == A @ (B @ (C @ p))``.  Each argument must be a
    finite ``(4, 4)`` array; with no arguments the identity is returned.
    """
    result = np.eye(4)
    for i, m in enumerate(matrices):
        result = result @ _as_matrix(m, f"matrices[{i}]")
    return result


def is_affine(M: ArrayLike, tol: float = 1e-9) -> bool:
    """Return True if the ``(4, 4)`` matrix ``M`` has last row ``[0, 0, 0, 1]``.

    Entries are compared with absolute tolerance ``tol`` (dimensionless).
    Affine matrices map points without a perspective divide.
    """
    A = _as_matrix(M)
    return bool(np.allclose(A[3], _AFFINE_LAST_ROW, rtol=0.0, atol=tol))


def _is_orthogonal(linear: NDArray[np.float64], tol: float) -> bool:
    return bool(np.allclose(linear.T @ linear, np.eye(3), rtol=0.0, atol=tol))


def is_rigid(M: ArrayLike, tol: float = 1e-9) -> bool:
    """Return True if the ``(4, 4)`` matrix ``M`` is a proper rigid motion.

    A rigid motion is a rotation followed by a translation: ``M`` is affine,
    its upper-left 3x3 block ``R`` satisfies ``R^T R = I`` and ``det R = +1``
    (mirrors are excluded), all within absolute tolerance ``tol``.
    """
    A = _as_matrix(M)
    if not is_affine(A, tol):
        return False
    R = A[:3, :3]
    return _is_orthogonal(R, tol) and abs(float(np.linalg.det(R)) - 1.0) <= tol


def inverse(M: ArrayLike) -> Matrix:
    """Return the ``(4, 4)`` float64 inverse of the transform ``M``.

    Fast paths avoid a general 4x4 inversion: when ``M`` is affine with an
    orthogonal 3x3 block ``R`` (rigid motion, possibly mirrored) the inverse
    is ``[R^T | -R^T t]``; for other affine matrices only the 3x3 block is
    inverted, ``[A^-1 | -A^-1 t]``; projective matrices use a full inverse.
    A singular matrix raises :class:`ValueError`.
    """
    A = _as_matrix(M)
    if np.array_equal(A[3], _AFFINE_LAST_ROW):
        linear, t = A[:3, :3], A[:3, 3]
        if _is_orthogonal(linear, _FAST_PATH_TOL):
            inv_linear = linear.T
        else:
            inv_linear = _inv_or_raise(linear)
        out = np.eye(4)
        out[:3, :3] = inv_linear
        out[:3, 3] = -inv_linear @ t
        return out
    return _inv_or_raise(A)


def _inv_or_raise(A: NDArray[np.float64]) -> NDArray[np.float64]:
    try:
        inv = np.linalg.inv(A)
    except np.linalg.LinAlgError:
        raise ValueError("matrix is singular and cannot be inverted") from None
    if not np.all(np.isfinite(inv)):
        raise ValueError("matrix is singular and cannot be inverted")
    return np.asarray(inv, dtype=np.float64)


def to_row_form(M: ArrayLike) -> Matrix:
    """Return the row-vector form ``T = M.T`` of the column-form matrix ``M``.

    ``M`` is ``(4, 4)``; the result is a new ``(4, 4)`` float64 array such
    that for ``(n, 4)`` homogeneous row points ``P``, ``P @ T`` equals
    ``(M @ P.T).T`` (the textbook ``P' = P · T`` convention).
    """
    return _as_matrix(M).T.copy()


def from_row_form(T: ArrayLike) -> Matrix:
    """Return the column-vector matrix ``M = T.T`` for a row-form matrix ``T``.

    ``T`` is a ``(4, 4)`` matrix used as ``P' = P · T`` on ``(n, 4)`` row
    points; the result is a new ``(4, 4)`` float64 array used as
    ``p' = M @ p``.  This is the inverse of :func:`to_row_form`.
    """
    return _as_matrix(T, "T").T.copy()


# --------------------------------------------------------------------------
# camera and projection (OpenGL conventions)
# --------------------------------------------------------------------------


def look_at(eye: ArrayLike, target: ArrayLike, up: ArrayLike = (0.0, 1.0, 0.0)) -> Matrix:
    """Return the ``(4, 4)`` float64 view matrix (world to camera), as gluLookAt.

    ``eye``, ``target`` and ``up`` are length-3 world-space vectors.  In
    camera space the eye sits at the origin looking down -z, +x points to
    the right and +y is ``up`` made orthogonal to the view direction.  The
    matrix is a rigid motion.  ``eye == target`` or an ``up`` that is zero or
    parallel to the view direction raises :class:`ValueError`.
    """
    e = _as_vec3(eye, "eye")
    view = _as_vec3(target, "target") - e
    u = _as_vec3(up, "up")
    if not np.any(view):
        raise ValueError("look_at: eye and target coincide; the view direction is undefined")
    f = view / np.linalg.norm(view)
    if not np.any(u):
        raise ValueError("look_at: up must be a non-zero vector")
    side = np.cross(f, u / np.linalg.norm(u))
    side_norm = float(np.linalg.norm(side))
    if side_norm < 1e-10:
        raise ValueError(
            "look_at: up is parallel to the view direction (target - eye); "
            "choose an up vector that is not collinear with it"
        )
    s = side / side_norm
    true_up = np.cross(s, f)
    M = np.eye(4)
    M[0, :3] = s
    M[1, :3] = true_up
    M[2, :3] = -f
    M[:3, 3] = -M[:3, :3] @ e
    return M


def frustum(left: float, right: float, bottom: float, top: float, near: float, far: float) -> Matrix:
    """Return the ``(4, 4)`` float64 perspective matrix of glFrustum.

    The bounds are camera-space lengths: ``left/right`` and ``bottom/top``
    are the x and y extents of the view window on the near plane, and
    ``0 < near < far`` are *distances* along -z.  Camera-space points map to
    clip space; after the divide by w the visible volume becomes the NDC
    cube ``[-1, 1]^3`` with the near plane at z = -1 and the far plane at +1.
    """
    l, r = _as_scalar(left, "left"), _as_scalar(right, "right")
    b, t = _as_scalar(bottom, "bottom"), _as_scalar(top, "top")
    n, f = _as_scalar(near, "near"), _as_scalar(far, "far")
    if l == r or b == t:
        raise ValueError(f"frustum: left/right ({l}, {r}) and bottom/top ({b}, {t}) must differ")
    if not 0.0 < n < f:
        raise ValueError(f"frustum: need 0 < near < far, got near={n}, far={f}")
    return np.array(
        [
            [2.0 * n / (r - l), 0.0, (r + l) / (r - l), 0.0],
            [0.0, 2.0 * n / (t - b), (t + b) / (t - b), 0.0],
            [0.0, 0.0, -(f + n) / (f - n), -2.0 * f * n / (f - n)],
            [0.0, 0.0, -1.0, 0.0],
        ]
    )


def perspective(fov_y: float, aspect: float, near: float, far: float) -> Matrix:
    """Return the ``(4, 4)`` float64 perspective matrix of gluPerspective.

    ``fov_y`` is the full vertical field of view in **radians** (0 < fov_y <
    pi), ``aspect`` is width / height (> 0) and ``0 < near < far`` are
    distances along the camera's -z axis.  After the divide by w the near
    plane maps to NDC z = -1 and the far plane to z = +1 (OpenGL clip space).
    """
    fov = _as_scalar(fov_y, "fov_y")
    a = _as_scalar(aspect, "aspect")
    n, f = _as_scalar(near, "near"), _as_scalar(far, "far")
    if not 0.0 < fov < math.pi:
        raise ValueError(f"perspective: fov_y must be in (0, pi) radians, got {fov}")
    if a <= 0.0:
        raise ValueError(f"perspective: aspect must be positive, got {a}")
    if not 0.0 < n < f:
        raise ValueError(f"perspective: need 0 < near < far, got near={n}, far={f}")
    top = n * math.tan(fov / 2.0)
    right = top * a
    return frustum(-right, right, -top, top, n, f)


def orthographic(left: float, right: float, bottom: float, top: float, near: float, far: float) -> Matrix:
    """Return the ``(4, 4)`` float64 orthographic projection of glOrtho.

    The box ``[left, right] x [bottom, top]`` (camera-space lengths) between
    the planes z = -near and z = -far maps to the NDC cube ``[-1, 1]^3``,
    with z = -near going to -1 and z = -far to +1.  ``near`` and ``far`` may
    be negative but must differ; the matrix is affine (w stays 1).
    """
    l, r = _as_scalar(left, "left"), _as_scalar(right, "right")
    b, t = _as_scalar(bottom, "bottom"), _as_scalar(top, "top")
    n, f = _as_scalar(near, "near"), _as_scalar(far, "far")
    if l == r or b == t or n == f:
        raise ValueError(
            "orthographic: left/right, bottom/top and near/far must each differ, "
            f"got ({l}, {r}), ({b}, {t}), ({n}, {f})"
        )
    return np.array(
        [
            [2.0 / (r - l), 0.0, 0.0, -(r + l) / (r - l)],
            [0.0, 2.0 / (t - b), 0.0, -(t + b) / (t - b)],
            [0.0, 0.0, -2.0 / (f - n), -(f + n) / (f - n)],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def viewport(width: float, height: float) -> Matrix:
    """Return the ``(4, 4)`` float64 matrix mapping NDC to pixel coordinates.

    ``width`` and ``height`` are the image size in pixels (> 0).  NDC x in
    [-1, 1] maps to [0, width] and NDC y in [-1, 1] maps to [height, 0]
    (y points down, row 0 at the top); NDC z in [-1, 1] maps to depth
    [0, 1].  Pixel ``(i, j)`` covers ``[i, i+1) x [j, j+1)`` so its centre
    is at ``(i + 0.5, j + 0.5)`` and ``floor`` of a coordinate is its index.
    """
    w = _as_scalar(width, "width")
    h = _as_scalar(height, "height")
    if w <= 0.0 or h <= 0.0:
        raise ValueError(f"viewport: width and height must be positive, got {w} x {h}")
    return np.array(
        [
            [w / 2.0, 0.0, 0.0, w / 2.0],
            [0.0, -h / 2.0, 0.0, h / 2.0],
            [0.0, 0.0, 0.5, 0.5],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _homogeneous(M: Matrix, pts: NDArray[np.float64], divide: bool) -> NDArray[np.float64]:
    out = pts @ M[:3, :3].T + M[:3, 3]
    if divide:
        w = pts @ M[3, :3] + M[3, 3]
        zero = np.flatnonzero(w == 0.0)
        if zero.size:
            raise ValueError(
                f"points[{int(zero[0])}] has homogeneous w = 0 after the transform "
                "(it lies on the camera plane) and cannot be divided"
            )
        out /= w[:, None]
    return out


def project(points: ArrayLike, M: ArrayLike) -> NDArray[np.float64]:
    """Return ``(n, 3)`` float64 coordinates of ``points`` after ``M`` and the divide.

    ``points`` is an ``(n, 3)`` array; each row is lifted to ``(x, y, z, 1)``,
    multiplied by the ``(4, 4)`` matrix ``M`` and divided by the resulting w
    (always, even for affine ``M``).  With ``M = perspective(...) @ view``
    the result is NDC.  A point whose w is exactly 0 raises ValueError.
    """
    A = _as_matrix(M)
    return _homogeneous(A, _as_points(points), divide=True)


# --------------------------------------------------------------------------
# applying transforms
# --------------------------------------------------------------------------


def apply(M: ArrayLike, points: ArrayLike) -> NDArray[np.float64]:
    """Return the ``(n, 3)`` float64 result of transforming ``(n, 3)`` points by ``M``.

    Each row of ``points`` is treated as the column vector ``(x, y, z, 1)``
    and mapped by the ``(4, 4)`` matrix ``M``.  When the last row of ``M`` is
    exactly ``[0, 0, 0, 1]`` no divide is needed; otherwise the result is
    divided by its w coordinate (a point with w = 0 raises ValueError).  The
    input is never modified.
    """
    A = _as_matrix(M)
    pts = _as_points(points)
    return _homogeneous(A, pts, divide=not np.array_equal(A[3], _AFFINE_LAST_ROW))


def apply_to_normals(M: ArrayLike, normals: ArrayLike) -> NDArray[np.float64]:
    """Return ``(n, 3)`` float64 unit normals transformed by the affine ``M``.

    Normals are covectors, so they are mapped by the inverse transpose of
    the 3x3 linear block of ``M`` (translation is ignored) and renormalised
    to unit length; this keeps them perpendicular to transformed tangent
    vectors even under non-uniform scale or shear.  ``normals`` is ``(n, 3)``
    with non-zero rows; ``M`` must be affine with an invertible 3x3 block.
    """
    A = _as_matrix(M)
    if not np.array_equal(A[3], _AFFINE_LAST_ROW):
        raise ValueError(f"apply_to_normals needs an affine M (last row [0, 0, 0, 1]), got last row {A[3].tolist()}")
    n = _as_points(normals, "normals")
    lengths = np.linalg.norm(n, axis=1)
    zero = np.flatnonzero(lengths == 0.0)
    if zero.size:
        raise ValueError(f"normals[{int(zero[0])}] is a zero vector and has no direction")
    inv_linear = _inv_or_raise(A[:3, :3])
    out = n @ inv_linear  # == (inv_linear.T @ n.T).T
    out /= np.linalg.norm(out, axis=1)[:, None]
    return out


def apply_to_mesh(M: ArrayLike, mesh: _MeshT) -> _MeshT:
    """Return ``mesh.copy()`` with its vertices transformed by ``M``.

    Works on any object with an ``(n, 3)`` ``vertices`` array attribute and
    a ``copy()`` method (duck-typed): the vertices are transformed with
    :func:`apply` (float64 maths) and written into the copy in place via
    ``new.vertices[...] = ...``, so the copy keeps its own array type and
    dtype.  The input mesh is not modified (a ``copy()`` whose vertices
    share memory with the original raises ValueError).  Mirroring transforms
    (``det(M[:3, :3]) < 0``) flip the orientation of the faces.
    """
    if not hasattr(mesh, "vertices") or not callable(getattr(mesh, "copy", None)):
        raise TypeError(
            "apply_to_mesh needs an object with a .vertices (n, 3) array and a .copy() "
            f"method, got {type(mesh).__name__}"
        )
    A = _as_matrix(M)
    pts = _as_points(mesh.vertices, "mesh.vertices")
    transformed = _homogeneous(A, pts, divide=not np.array_equal(A[3], _AFFINE_LAST_ROW))
    new = mesh.copy()
    if np.shares_memory(np.asarray(new.vertices), np.asarray(mesh.vertices)):
        raise ValueError(
            "mesh.copy() returned vertices that share memory with the original; "
            "writing the result would modify the input mesh"
        )
    new.vertices[...] = transformed
    return new  # type: ignore[no-any-return]  # copy() is duck-typed: its type is the caller's
