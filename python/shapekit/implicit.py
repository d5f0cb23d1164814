"""Implicit surfaces as vectorized numpy functions ``f(x, y, z) -> values``.

Convention: f < 0 inside, f = 0 on the surface, f > 0 outside; the outward normal is the
normalised gradient. :func:`sphere`, :func:`box`, :func:`torus` and :func:`cylinder` return exact
signed distances (so :func:`shapekit.volume.from_function` gives a true narrow-band level set);
:func:`quadric` is the algebraic A x² + B y² + C z² + D xy + E xz + F yz + G x + H y + I z + J
(the same coefficient order as :meth:`shapekit.RayScene.add_quadric`), not a distance: divide by
its gradient's length for an approximate one (``normalized=True``). Beyond the quadrics, the
two classic implicit examples of graphics courses: :func:`superquadric` (Barr's
superellipsoid, from a rounded box to an octahedron by two exponents) and :func:`blobby`
(Blinn's blobby molecules, a sum of Gaussian bumps thresholded; blobs merge smoothly). Neither
is a distance; ``normalized=True`` gives the same first-order estimate. The two example
surfaces of the course text "Object Modeling" are :func:`heart` (its heart-shaped sextic) and
:func:`genus_two` (its quintic, a closed surface of genus 2 with three-fold symmetry about z), algebraic as the text writes
them. Every function takes broadcastable arrays and returns float64 arrays of the broadcast
shape.
"""

from __future__ import annotations

from typing import Any, Callable, Iterator, Sequence, Tuple

import numpy as np

from ._args import size_number

__all__ = [
    "sphere",
    "box",
    "torus",
    "cylinder",
    "quadric",
    "superquadric",
    "blobby",
    "heart",
    "genus_two",
    "HEART_BOUNDS",
    "GENUS_TWO_BOUNDS",
    "union",
    "intersection",
    "difference",
    "smooth_union",
    "smooth_intersection",
    "smooth_difference",
]

Implicit = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
Gradient = Callable[[np.ndarray, np.ndarray, np.ndarray], Tuple[np.ndarray, np.ndarray, np.ndarray]]


def _vec3(value: Any, name: str) -> np.ndarray:
    v = np.asarray(value, dtype=float).reshape(-1)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be 3 finite numbers, got {value!r}")
    return v


def _positive(value: Any, name: str) -> float:
    v = size_number(value, name)
    if not np.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return v


def sphere(radius: float = 1.0, *, center: Sequence[float] = (0, 0, 0)) -> Implicit:
    """Signed distance to the sphere |p - center| = radius (world units)."""
    c, r = _vec3(center, "center"), _positive(radius, "radius")
    return lambda x, y, z: np.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2) - r


def box(half_extents: Sequence[float] = (1, 1, 1), *, center: Sequence[float] = (0, 0, 0)) -> Implicit:
    """Exact signed distance to the axis-aligned box of half sizes ``half_extents`` (3,) around
    ``center``."""
    c, h = _vec3(center, "center"), _vec3(half_extents, "half_extents")
    if np.any(h <= 0):
        raise ValueError(f"half_extents must be > 0, got {half_extents!r}")

    def f(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        qx, qy, qz = np.abs(x - c[0]) - h[0], np.abs(y - c[1]) - h[1], np.abs(z - c[2]) - h[2]
        outside = np.sqrt(np.maximum(qx, 0) ** 2 + np.maximum(qy, 0) ** 2 + np.maximum(qz, 0) ** 2)
        return np.asarray(outside + np.minimum(np.maximum(qx, np.maximum(qy, qz)), 0))

    return f


def torus(major_radius: float = 1.0, minor_radius: float = 0.25, *, center: Sequence[float] = (0, 0, 0)) -> Implicit:
    """Signed distance to a torus around the z axis through ``center``."""
    c = _vec3(center, "center")
    R, r = _positive(major_radius, "major_radius"), _positive(minor_radius, "minor_radius")
    return lambda x, y, z: np.sqrt((np.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2) - R) ** 2 + (z - c[2]) ** 2) - r


def cylinder(radius: float = 1.0, half_height: float = 1.0, *, center: Sequence[float] = (0, 0, 0)) -> Implicit:
    """Exact signed distance to a capped cylinder along z, ``half_height`` above and below ``center``."""
    c = _vec3(center, "center")
    r, h = _positive(radius, "radius"), _positive(half_height, "half_height")

    def f(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        dr = np.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2) - r
        dz = np.abs(z - c[2]) - h
        return np.asarray(np.minimum(np.maximum(dr, dz), 0) + np.sqrt(np.maximum(dr, 0) ** 2 + np.maximum(dz, 0) ** 2))

    return f


def _normalized(f: Implicit, grad: Gradient) -> Implicit:
    """f divided by its gradient's length: a first-order distance near the surface."""

    def g(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        gx, gy, gz = grad(x, y, z)
        return np.asarray(f(x, y, z) / np.maximum(np.sqrt(gx * gx + gy * gy + gz * gz), 1e-12))

    return g


def quadric(coefficients: Sequence[float], normalized: bool = False) -> Implicit:
    """A x² + B y² + C z² + D xy + E xz + F yz + G x + H y + I z + J from ten coefficients (E on
    xz and F on yz, the coefficient order of the course texts).

    ``normalized=True`` divides by the gradient's length (a first-order distance estimate)."""
    q = np.asarray(coefficients, dtype=float).reshape(-1)
    if q.shape != (10,) or not np.all(np.isfinite(q)):
        raise ValueError(f"a quadric needs 10 finite coefficients A..J, got {coefficients!r}")
    A, B, C, D, E, F, G, H, I, J = q

    def f(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        return np.asarray(
            A * x * x + B * y * y + C * z * z + D * x * y + E * x * z + F * y * z + G * x + H * y + I * z + J
        )

    def grad(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        return 2 * A * x + D * y + E * z + G, 2 * B * y + D * x + F * z + H, 2 * C * z + E * x + F * y + I

    return _normalized(f, grad) if normalized else f


def _power(base: np.ndarray, exponent: float) -> np.ndarray:
    """base ** exponent for base >= 0, with 0 where base is 0 and the power would be singular
    (the gradient's direction is undefined there; any finite value serves)."""
    base = np.asarray(base, dtype=float)
    if exponent >= 0:
        return np.asarray(base**exponent)
    return np.where(base > 0, np.where(base > 0, base, 1.0) ** exponent, 0.0)


def superquadric(
    radii: Sequence[float] = (1, 1, 1),
    e1: float = 1.0,
    e2: float = 1.0,
    normalized: bool = False,
    *,
    center: Sequence[float] = (0, 0, 0),
) -> Implicit:
    """Barr's superellipsoid ``((|x|/a)^(2/e2) + (|y|/b)^(2/e2))^(e2/e1) + (|z|/c)^(2/e1) - 1``
    around ``center`` with semi-axes ``radii`` (a, b, c), world units. ``e1`` shapes the
    profile along z and ``e2`` the cross-section: both 1 is the ellipsoid, towards 0 a box,
    2 an octahedron (exponents in (0, 4]). Its volume is
    ``2 a b c e1 e2 B(e1/2 + 1, e1) B(e2/2, e2/2)`` (B the beta function)."""
    c, r = _vec3(center, "center"), _vec3(radii, "radii")
    if np.any(r <= 0):
        raise ValueError(f"radii must be > 0, got {radii!r}")
    for name, e in (("e1", e1), ("e2", e2)):
        if not (np.isfinite(e) and 0 < e <= 4):
            raise ValueError(f"{name} must be in (0, 4], got {e!r}")

    def parts(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        u, v, w = np.abs(x - c[0]) / r[0], np.abs(y - c[1]) / r[1], np.abs(z - c[2]) / r[2]
        return u, v, w, u ** (2 / e2) + v ** (2 / e2)

    def f(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        _u, _v, w, xy = parts(x, y, z)
        return np.asarray(xy ** (e2 / e1) + w ** (2 / e1) - 1)

    def grad(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        u, v, w, xy = parts(x, y, z)
        outer = (2 / e1) * _power(xy, e2 / e1 - 1)
        return (
            outer * _power(u, 2 / e2 - 1) * np.sign(x - c[0]) / r[0],
            outer * _power(v, 2 / e2 - 1) * np.sign(y - c[1]) / r[1],
            (2 / e1) * _power(w, 2 / e1 - 1) * np.sign(z - c[2]) / r[2],
        )

    return _normalized(f, grad) if normalized else f


def blobby(
    centers: Sequence[Sequence[float]],
    a: Sequence[float] | float = 1.0,
    b: Sequence[float] | float = 1.0,
    threshold: float = 0.5,
    normalized: bool = False,
) -> Implicit:
    """Blinn's blobby object ``threshold - sum_k b_k exp(-a_k |p - centers_k|^2)``: negative
    where the summed Gaussian densities exceed ``threshold``. ``centers`` (n, 3) world points,
    ``a`` (decay, 1/length^2) and ``b`` (strength) one number or one per blob. A lone blob is
    the sphere of radius ``sqrt(ln(b / threshold) / a)``; nearby blobs merge smoothly."""
    cs = np.atleast_2d(np.asarray(centers, dtype=float))  # one (3,) centre is one blob
    if cs.ndim != 2 or cs.shape[1] != 3 or len(cs) == 0 or not np.all(np.isfinite(cs)):
        raise ValueError(f"blobby needs centers of shape (n, 3), n >= 1, all finite, got {centers!r}")
    av = np.broadcast_to(np.asarray(a, dtype=float), (len(cs),)).copy()
    bv = np.broadcast_to(np.asarray(b, dtype=float), (len(cs),)).copy()
    for name, v in (("a", av), ("b", bv)):
        if not np.all(np.isfinite(v)) or np.any(v <= 0):
            raise ValueError(f"{name} must be finite and > 0 for every blob, got {v.tolist()}")
    t = _positive(threshold, "threshold")

    def terms(
        x: np.ndarray, y: np.ndarray, z: np.ndarray
    ) -> Iterator[Tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        for k in range(len(cs)):  # one vectorized pass per blob (blobs are few; points are many)
            dx, dy, dz = x - cs[k, 0], y - cs[k, 1], z - cs[k, 2]
            yield k, dx, dy, dz, bv[k] * np.exp(-av[k] * (dx * dx + dy * dy + dz * dz))

    def f(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        return np.asarray(t - sum(term for *_, term in terms(x, y, z)))

    def grad(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        g = [np.zeros_like(x, dtype=float) for _ in range(3)]
        for k, dx, dy, dz, term in terms(x, y, z):
            for i, d in enumerate((dx, dy, dz)):
                g[i] = g[i] + 2 * av[k] * d * term
        return g[0], g[1], g[2]

    return _normalized(f, grad) if normalized else f


# Boxes ((lo), (hi)) holding each example surface's bounded part with a margin, for meshing.
HEART_BOUNDS = ((-1.5, -1.0, -1.3), (1.5, 1.0, 1.5))
GENUS_TWO_BOUNDS = ((-2.0, -2.2, -1.2), (2.0, 1.4, 1.2))


def heart(normalized: bool = False) -> Implicit:
    """The course text's heart-shaped sextic ``(x² + 9/4 y² + z² - 1)³ - x² z³ - 9/200 y² z³``,
    negative inside: 2.28 wide (x), 1.35 deep (y) and 2.24 tall (z from -1 at the tip to 1.24
    at the top of the lobes), inside :data:`HEART_BOUNDS`, enclosing a volume of about 3.33. It
    passes through (±1, 0, 0), (0, ±2/3, 0), (0, 0, ±1) and (±1, 0, 1); the tip (0, 0, -1) and
    the dimple (0, 0, 1) are singular points (zero gradient). ``normalized=True`` divides by the
    gradient's length (a first-order distance estimate); mesh it with a band of a few voxels
    more than the default, since the estimate is poor at the singular points::

        volume.from_function(heart(normalized=True), HEART_BOUNDS, 0.025, half_width=6).to_mesh()
    """

    def f(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        a = x * x + 2.25 * y * y + z * z - 1
        z3 = z * z * z
        return np.asarray(a * a * a - x * x * z3 - (9 / 200) * y * y * z3)

    def grad(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        a = x * x + 2.25 * y * y + z * z - 1
        z2 = z * z
        return (
            6 * a * a * x - 2 * x * z2 * z,
            13.5 * a * a * y - (9 / 100) * y * z2 * z,
            6 * a * a * z - 3 * x * x * z2 - (27 / 200) * y * y * z2,
        )

    return _normalized(f, grad) if normalized else f


def genus_two(normalized: bool = False) -> Implicit:
    """The course text's second example, ``2 y (y² - 3 x²)(1 - z²) + (x² + y²)² - (9 z² - 1)(1 - z²)``,
    negative inside: a quintic whose bounded part is a closed surface of genus 2, symmetric under
    rotations by 120° about z and the mirror x -> -x, within |x| <= 1.61, -1.84 <= y <= 1,
    |z| <= 1 (inside :data:`GENUS_TWO_BOUNDS`; it closes at (0, 0, ±1)), enclosing a volume of
    about 5.99. Beyond |z| > 1 the zero set also has unbounded sheets far out (|(x, y)| of
    about z² and more), so mesh it in that box. It passes through (0, 0, ±1), (0, 0, ±1/3) and
    (0, -1, 0). ``normalized=True`` divides by the gradient's length::

        volume.from_function(genus_two(normalized=True), GENUS_TWO_BOUNDS, 0.025, half_width=6).to_mesh()
    """

    def f(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        w, r2 = 1 - z * z, x * x + y * y
        return np.asarray(2 * y * (y * y - 3 * x * x) * w + r2 * r2 - (9 * z * z - 1) * w)

    def grad(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        w, r2 = 1 - z * z, x * x + y * y
        return (
            -12 * x * y * w + 4 * x * r2,
            6 * (y * y - x * x) * w + 4 * y * r2,
            -4 * z * y * (y * y - 3 * x * x) + 36 * z * z * z - 20 * z,
        )

    return _normalized(f, grad) if normalized else f


def union(*fs: Implicit) -> Implicit:
    """min of the functions (exact outside for distances, a bound inside)."""
    return lambda x, y, z: np.minimum.reduce([f(x, y, z) for f in fs])


def intersection(*fs: Implicit) -> Implicit:
    """max of the functions."""
    return lambda x, y, z: np.maximum.reduce([f(x, y, z) for f in fs])


def difference(a: Implicit, b: Implicit) -> Implicit:
    """a minus b: max(a, -b)."""
    return lambda x, y, z: np.maximum(a(x, y, z), -b(x, y, z))


def _smooth_min(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    """Polynomial smooth minimum (Quilez): min(a, b) where |a - b| >= k, a blend within k."""
    h = np.clip(0.5 + 0.5 * (b - a) / k, 0.0, 1.0)
    return np.asarray(b + (a - b) * h - k * h * (1 - h))


def smooth_union(a: Implicit, b: Implicit, k: float) -> Implicit:
    """A blend of a and b: their union, with a fillet of width ~k where they meet."""
    k = _positive(k, "k")
    return lambda x, y, z: _smooth_min(a(x, y, z), b(x, y, z), k)


def smooth_intersection(a: Implicit, b: Implicit, k: float) -> Implicit:
    """Their intersection with the crease rounded over ~k."""
    k = _positive(k, "k")
    return lambda x, y, z: -_smooth_min(-a(x, y, z), -b(x, y, z), k)


def smooth_difference(a: Implicit, b: Implicit, k: float) -> Implicit:
    """a minus b with the cut edge rounded over ~k."""
    k = _positive(k, "k")
    return lambda x, y, z: -_smooth_min(-a(x, y, z), b(x, y, z), k)
