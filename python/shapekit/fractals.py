"""Fractal geometry in C++: Koch curves and snowflakes, any initiator with any generator, the
Sierpinski triangle and tetrahedron, the pyramid fractal (one point inserted per triangle per
step, regular or random for natural mountains), triangle-to-pyramid subdivision, iterated
function systems (deterministic and the chaos game), Mandelbrot and Julia escape-time sets,
random midpoint displacement and diamond-square terrain, the similarity dimension and
box-counting estimates of fractal dimension.

Lengths are in the units of the points given (defaults: unit sizes). Polylines are (n, 2)
float64 arrays; meshes are :class:`shapekit.Mesh`; heightfields are (2^depth + 1, 2^depth + 1)
float64 arrays indexed [row, column]. Generators refuse a depth whose output would exceed
``max_bytes`` (default 2 GiB) with a ValueError giving the estimate. The random generators
are deterministic for a seed and counter-based (the number used at grid point i depends only
on the seed and i), so a run reproduces exactly on any machine and thread count. In checked
mode results are compared with ``shapekit.reference.fractals``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional, Sequence, Tuple

import numpy as np

from . import _checks, _core
from .mesh import Mesh, as_mesh

__all__ = [
    "similarity_dimension",
    "koch",
    "koch_curve",
    "koch_snowflake",
    "sierpinski_triangle",
    "sierpinski_tetrahedron",
    "pyramid_subdivision",
    "regular_tetrahedron",
    "midpoint_displacement",
    "terrain",
    "heightfield_mesh",
    "BoxCounting",
    "box_counting",
    "pyramid_fractal",
    "mountain",
    "generator_curve",
    "KOCH_GENERATOR",
    "self_similar_dimension",
    "generator_dimension",
    "affine_map",
    "SIERPINSKI_IFS",
    "BARNSLEY_FERN",
    "ifs",
    "chaos_game",
    "ifs_dimension",
    "mandelbrot",
    "julia",
]

DEFAULT_MAX_BYTES = 2.0 * 2**30


def _depth(depth: Any) -> int:
    if isinstance(depth, bool) or not float(depth).is_integer() or depth < 0:
        raise ValueError(f"depth must be a non-negative integer, got {depth!r}")
    return int(depth)


def similarity_dimension(n_pieces: float, scale: float) -> float:
    """The similarity dimension D = ln N / ln(1 / s) of a set made of ``n_pieces`` copies of
    itself, each scaled by ``scale`` in (0, 1): Koch ln 4 / ln 3 ~ 1.2619, Sierpinski
    triangle ln 3 / ln 2 ~ 1.585, Sierpinski tetrahedron 2."""
    if not n_pieces >= 1:
        raise ValueError(f"n_pieces must be >= 1, got {n_pieces!r}")
    if not 0 < scale < 1:
        raise ValueError(f"scale must lie in (0, 1), got {scale!r}")
    return math.log(n_pieces) / math.log(1.0 / scale)


def koch(base: Any, depth: int, *, closed: bool = False, max_bytes: float = DEFAULT_MAX_BYTES) -> np.ndarray:
    """Applies the Koch rule ``depth`` times to every segment of the (n, 2) polyline ``base``
    (``closed`` adds the segment back to the first point): each segment becomes four of a
    third of its length with an equilateral bump on its left. Returns (segments * 4^depth
    [+ 1 when open], 2) points; a closed result does not repeat its first point."""
    d = _depth(depth)
    pts = np.ascontiguousarray(np.asarray(base, dtype=float))
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"base must have shape (n, 2), got {pts.shape}")
    result = _core.fractals.koch(pts, bool(closed), d, float(max_bytes))
    return _checks.fractals.koch(result, pts, bool(closed), d)


def koch_curve(
    depth: int, start: Sequence[float] = (0.0, 0.0), end: Sequence[float] = (1.0, 0.0), **kwargs: Any
) -> np.ndarray:
    """The Koch curve from ``start`` to ``end`` (bump on the left: upwards for the default
    unit segment): (4^depth + 1, 2) points, length (4/3)^depth |end - start|."""
    return koch(np.array([start, end], dtype=float), depth, **kwargs)


def koch_snowflake(depth: int, side: float = 1.0, center: Sequence[float] = (0.0, 0.0), **kwargs: Any) -> np.ndarray:
    """The Koch snowflake on an equilateral triangle of side ``side`` centred at ``center``:
    a closed counter-clockwise polygon of 3 * 4^depth points (first not repeated), perimeter
    3 side (4/3)^depth, area tending to 8/5 of the triangle's."""
    if not side > 0:
        raise ValueError(f"side must be positive, got {side!r}")
    angles = np.pi / 2 - 2 * np.pi / 3 * np.arange(3)  # clockwise: the bumps point outwards
    base = np.asarray(center, dtype=float) + side / np.sqrt(3) * np.stack([np.cos(angles), np.sin(angles)], 1)
    return koch(base, depth, closed=True, **kwargs)[::-1].copy()


def _corners(corners: Any, rows: int, default: np.ndarray, name: str) -> np.ndarray:
    if corners is None:
        return default
    c = np.asarray(corners, dtype=float)
    if c.ndim == 2 and c.shape == (rows, 2):
        c = np.hstack([c, np.zeros((rows, 1))])
    if c.shape != (rows, 3):
        raise ValueError(f"{name} must have shape ({rows}, 2) or ({rows}, 3), got {c.shape}")
    return np.ascontiguousarray(c)


def sierpinski_triangle(depth: int, corners: Any = None, *, max_bytes: float = DEFAULT_MAX_BYTES) -> Mesh:
    """The Sierpinski triangle after ``depth`` subdivisions as a triangle Mesh: 3^depth
    triangles of area (3/4)^depth of the initial one in total. The triangles touch only at
    corners, so each has its own three vertices (a shared corner would be a pinch). ``corners``:
    (3, 2) or (3, 3), default the unit equilateral triangle in the z = 0 plane."""
    d = _depth(depth)
    c = _corners(corners, 3, np.array([[0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0]]), "corners")
    points, triangles = _core.fractals.sierpinski_triangle(c, d, float(max_bytes))
    points = _checks.fractals.sierpinski_triangle(points, c, d)
    return Mesh._from_triangles(points, triangles)


def regular_tetrahedron(edge: float = 1.0) -> np.ndarray:
    """(4, 3) corners of a regular tetrahedron of the given edge length, positively oriented
    ((b - a) x (c - a) . (d - a) > 0), centred at the origin."""
    c = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float)
    c = c[[0, 2, 1, 3]]
    corners: np.ndarray = c * edge / (2 * np.sqrt(2))
    return corners


def sierpinski_tetrahedron(depth: int, corners: Any = None, *, max_bytes: float = DEFAULT_MAX_BYTES) -> Mesh:
    """The Sierpinski tetrahedron (tetrix) after ``depth`` subdivisions: 4^depth closed
    tetrahedra of half the previous size, each 4 outward triangles with its own vertices
    (they touch only at corners); total volume (1/2)^depth of the initial one. ``corners``:
    (4, 3), positively oriented; default :func:`regular_tetrahedron`."""
    d = _depth(depth)
    c = _corners(corners, 4, regular_tetrahedron(), "corners")
    if np.dot(np.cross(c[1] - c[0], c[2] - c[0]), c[3] - c[0]) <= 0:
        raise ValueError("corners must be positively oriented: (b - a) x (c - a) . (d - a) > 0")
    points, triangles = _core.fractals.sierpinski_tetrahedron(c, d, float(max_bytes))
    points = _checks.fractals.sierpinski_tetrahedron(points, c, d)
    return Mesh._from_triangles(points, triangles)


def pyramid_subdivision(
    depth: int, mesh: Optional[Mesh] = None, *, height: float = 1.0, max_bytes: float = DEFAULT_MAX_BYTES
) -> Mesh:
    """Triangle-to-pyramid subdivision (the Koch surface): ``depth`` times, every triangle is
    split at its edge midpoints into four and the middle one replaced by the three sides of a
    pyramid raised along its normal to ``height`` times the height of a regular tetrahedron
    on it. Midpoints are shared, so a closed triangle mesh (default: the regular tetrahedron
    of unit edge) stays closed with the same Euler characteristic; faces grow by 6 per level."""
    d = _depth(depth)
    if mesh is None:
        points = regular_tetrahedron()
        triangles = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]], dtype=np.int32)
    else:
        mesh = as_mesh(mesh)
        sizes = np.diff(mesh.face_offsets)
        if len(sizes) and (sizes != 3).any():
            raise ValueError(
                f"pyramid subdivision needs triangles; face {int(np.argmax(sizes != 3))} has {int(sizes[sizes != 3][0])} corners"
            )
        points, triangles = np.array(mesh.vertices), np.asarray(mesh.face_indices, dtype=np.int32).reshape(-1, 3)
    out_points, out_triangles = _core.fractals.pyramid_subdivision(
        np.ascontiguousarray(points, dtype=float), np.ascontiguousarray(triangles), d, float(height), float(max_bytes)
    )
    _checks.fractals.pyramid_subdivision((out_points, out_triangles), points, triangles, d, float(height))
    return Mesh._from_triangles(out_points, out_triangles)


def _seed(seed: Any) -> int:
    if isinstance(seed, bool) or not float(seed).is_integer() or not 0 <= seed < 2**64:
        raise ValueError(f"seed must be an integer in [0, 2^64), got {seed!r}")
    return int(seed)


def midpoint_displacement(
    depth: int, *, hurst: float = 0.5, sigma: float = 1.0, seed: int = 0, max_bytes: float = DEFAULT_MAX_BYTES
) -> np.ndarray:
    """A random fractal profile by midpoint displacement on 2^depth + 1 samples over [0, 1]:
    X(0) = 0, X(1) ~ N(0, sigma^2), and level k sets each new midpoint to its neighbours' mean
    plus N(0, sigma^2 (1 - 2^(2H - 2)) / 2 / 4^(kH)), so increments at lag L have variance
    ~ sigma^2 L^(2H). ``hurst`` H in (0, 1): small is rough, large smooth (D = 2 - H)."""
    d = _depth(depth)
    result = _core.fractals.midpoint_1d(d, float(hurst), float(sigma), _seed(seed), float(max_bytes))
    return _checks.fractals.midpoint_displacement(result, d, hurst, sigma, _seed(seed))


def terrain(
    depth: int,
    *,
    hurst: float = 0.8,
    sigma: float = 1.0,
    seed: int = 0,
    method: str = "diamond-square",
    max_bytes: float = DEFAULT_MAX_BYTES,
) -> np.ndarray:
    """A fractal heightfield of shape (2^depth + 1, 2^depth + 1): random corners, then per level
    the square centres (mean of 4 corners) and the edge midpoints (``method="diamond-square"``:
    mean of up to 4 diamond neighbours; ``"midpoint"``: mean of the edge's 2 ends, Fournier's
    random midpoint displacement) plus Gaussian displacements whose scale shrinks by
    2^(-H/2) per half-step (Saupe). ``hurst`` H in (0, 1) is the roughness (surface dimension
    3 - H); heights in units of ``sigma``."""
    d = _depth(depth)
    if method not in ("diamond-square", "midpoint"):
        raise ValueError(f"method must be 'diamond-square' or 'midpoint', got {method!r}")
    ds = method == "diamond-square"
    result = _core.fractals.terrain(d, float(hurst), float(sigma), _seed(seed), ds, float(max_bytes))
    return _checks.fractals.terrain(result, d, hurst, sigma, _seed(seed), ds)


def heightfield_mesh(heights: Any, size: float = 1.0) -> Mesh:
    """A triangle Mesh of the (rows, cols) heightfield over the square [0, size] x [0, size]
    (columns along x, rows along y, z = height): rows * cols vertices, two counter-clockwise
    (upward) triangles per cell."""
    z = np.asarray(heights, dtype=float)
    if z.ndim != 2 or min(z.shape) < 2:
        raise ValueError(f"heights must be a 2-D array with at least 2 rows and columns, got shape {z.shape}")
    bad = np.argwhere(~np.isfinite(z))
    if len(bad):
        raise ValueError(f"height at row {bad[0, 0]}, column {bad[0, 1]} is not finite")
    rows, cols = z.shape
    y, x = np.meshgrid(np.linspace(0, size, rows), np.linspace(0, size, cols), indexing="ij")
    vertices = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
    i = (np.arange(rows - 1)[:, None] * cols + np.arange(cols - 1)[None, :]).ravel()
    faces = np.concatenate([np.stack([i, i + 1, i + cols + 1], 1), np.stack([i, i + cols + 1, i + cols], 1)]).astype(
        np.int32
    )
    return Mesh(vertices, faces)


@dataclass(frozen=True)
class BoxCounting:
    """A box-counting estimate: ``dimension`` is the least-squares slope of ln counts over
    ln(1 / sizes); ``sizes`` (k,) box edge lengths, ``counts`` (k,) occupied boxes."""

    dimension: float
    sizes: np.ndarray
    counts: np.ndarray


def box_counting(
    points: Any, sizes: Any = None, *, polyline: bool = False, closed: bool = False, origin: Any = None
) -> BoxCounting:
    """Box-counting (Minkowski) dimension of an (n, 2) or (n, 3) point set, or of the polyline
    through the points (``polyline=True``; ``closed`` adds the last-to-first segment), counted
    in C++ on grids anchored at ``origin`` (default: the points' minimum). A point set
    occupies the cells holding a point; a polyline the cells its segments pass through over a
    positive length. ``sizes`` default: extent / 2^k for k = 3, 4, ... down to four times the
    median segment length (polyline) or to where boxes outnumber a quarter of the points."""
    pts = np.ascontiguousarray(np.asarray(points, dtype=float))
    if pts.ndim != 2 or pts.shape[1] not in (2, 3) or len(pts) == 0:
        raise ValueError(f"points must have shape (n, 2) or (n, 3) with n >= 1, got {pts.shape}")
    bad = np.argwhere(~np.isfinite(pts))
    if len(bad):
        raise ValueError(f"point {bad[0, 0]} is not finite: {pts[bad[0, 0]].tolist()}")
    o = pts.min(axis=0) if origin is None else np.ascontiguousarray(np.asarray(origin, dtype=float).reshape(-1))
    extent = float((pts.max(axis=0) - pts.min(axis=0)).max())
    if sizes is None:
        if extent == 0:
            raise ValueError("the points all coincide: there is no extent to count boxes over")
        if polyline and len(pts) > 1:
            seg = np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]) if closed else pts, axis=0), axis=1)
            smallest = 4 * float(np.median(seg))
        else:
            smallest = extent / max(2.0, np.sqrt(len(pts) / 4) if pts.shape[1] == 2 else np.cbrt(len(pts) / 4))
        k_max = max(4, min(20, int(np.floor(np.log2(extent / max(smallest, extent * 2.0**-20))))))
        s = extent / 2.0 ** np.arange(3, k_max + 1)
    else:
        s = np.ascontiguousarray(np.asarray(sizes, dtype=float).reshape(-1))
    counts = _core.fractals.box_count(pts, o, s, bool(polyline), bool(closed))
    counts = _checks.fractals.box_counting(counts, pts, o, s, polyline, closed)
    if len(s) >= 2:
        slope = float(np.polyfit(np.log(1.0 / s), np.log(counts.astype(float)), 1)[0])
    else:
        slope = float("nan")
    return BoxCounting(slope, s, counts)


def _triangle_arrays(
    mesh: Optional[Mesh], default_points: np.ndarray, default_triangles: np.ndarray, what: str
) -> Tuple[np.ndarray, np.ndarray]:
    if mesh is None:
        return default_points, default_triangles
    mesh = as_mesh(mesh)
    sizes = np.diff(mesh.face_offsets)
    if len(sizes) and (sizes != 3).any():
        bad = int(np.argmax(sizes != 3))
        raise ValueError(f"{what} needs triangles; face {bad} has {int(sizes[bad])} corners")
    return (
        np.ascontiguousarray(mesh.vertices, dtype=float),
        np.ascontiguousarray(np.asarray(mesh.face_indices, dtype=np.int32).reshape(-1, 3)),
    )


_FLAT_TRIANGLE = np.array([[0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0]], dtype=float)


def pyramid_fractal(
    depth: int,
    mesh: Optional[Mesh] = None,
    *,
    height: float = 1.0,
    roughness: float = 0.0,
    position: float = 0.0,
    seed: int = 0,
    max_bytes: float = DEFAULT_MAX_BYTES,
) -> Mesh:
    """The 3D pyramid fractal: ``depth`` times, every triangle gets one new point and is replaced
    by the three triangles joining its sides to that point (V + F vertices, 3F faces per step).
    The point stands over the triangle's centroid (``position`` > 0: over a random interior
    point, barycentric weights ~ exp(position * N(0, 1))) at ``height + roughness * N(0, 1)``
    times sqrt(2/3) * the mean edge along the unit normal (1: the apex of a regular
    tetrahedron on an equilateral face). ``roughness = position = 0`` gives the regular
    mountain; otherwise a natural one, reproducible for ``seed``. ``mesh``: a triangle Mesh,
    default the unit equilateral triangle in the z = 0 plane, facing +z."""
    d = _depth(depth)
    points, triangles = _triangle_arrays(
        mesh, _FLAT_TRIANGLE, np.array([[0, 1, 2]], dtype=np.int32), "the pyramid fractal"
    )
    for name, value in (("height", height), ("roughness", roughness), ("position", position)):
        if not np.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value!r}")
    args = (d, float(height), float(roughness), float(position), _seed(seed))
    out_points, out_triangles = _core.fractals.pyramid_fractal(points, triangles, *args, float(max_bytes))
    _checks.fractals.pyramid_fractal((out_points, out_triangles), points, triangles, args)
    return Mesh._from_triangles(out_points, out_triangles)


def mountain(
    depth: int,
    mesh: Optional[Mesh] = None,
    *,
    height: float = 0.6,
    roughness: float = 0.35,
    position: float = 0.4,
    seed: int = 0,
    **kwargs: Any,
) -> Mesh:
    """A natural fractal mountain: :func:`pyramid_fractal` with every inserted point at a random
    height and a random position inside its triangle (defaults chosen for a rugged but
    mostly upward relief)."""
    return pyramid_fractal(depth, mesh, height=height, roughness=roughness, position=position, seed=seed, **kwargs)


KOCH_GENERATOR = np.array([[0, 0], [1 / 3, 0], [0.5, np.sqrt(3) / 6], [2 / 3, 0], [1, 0]])
"""The Koch generator: four segments of a third, the middle two forming a bump to the left."""


def _polyline2(points: Any, name: str) -> np.ndarray:
    pts = np.ascontiguousarray(np.asarray(points, dtype=float))
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"{name} must have shape (n, 2), got {pts.shape}")
    return pts


def generator_curve(
    initiator: Any, generator: Any, depth: int, *, closed: bool = False, max_bytes: float = DEFAULT_MAX_BYTES
) -> np.ndarray:
    """A geometric fractal from an initiator and a generator: ``depth`` times, every segment
    p -> q of the (n, 2) ``initiator`` (``closed`` adds the segment back to the first point) is
    replaced by the (m, 2) ``generator`` polyline, drawn from (0, 0) to (1, 0), carried onto the
    segment by the similarity taking (0, 0) to p and (1, 0) to q (positive y: left of travel).
    :data:`KOCH_GENERATOR` gives the Koch curve. Returns (segments * (m - 1)^depth [+ 1], 2)
    points; a closed result does not repeat its first point."""
    d = _depth(depth)
    init, gen = _polyline2(initiator, "initiator"), _polyline2(generator, "generator")
    result = _core.fractals.generator_curve(init, bool(closed), gen, d, float(max_bytes))
    return _checks.fractals.generator_curve(result, init, bool(closed), gen, d)


def self_similar_dimension(ratios: Any) -> float:
    """The similarity dimension D of a set made of copies of itself scaled by ``ratios`` (each in
    (0, 1)): the root of sum r_i^D = 1 (Moran's equation; N equal ratios s give ln N / ln(1/s))."""
    r = np.asarray(ratios, dtype=float).reshape(-1)
    if len(r) == 0 or not ((r > 0) & (r < 1)).all():
        raise ValueError(f"ratios must be a non-empty list of values in (0, 1), got {r.tolist()}")
    if np.allclose(r, r[0], rtol=1e-14, atol=0):
        return similarity_dimension(len(r), float(r[0]))
    lo, hi = 0.0, 1.0
    while (r**hi).sum() > 1:
        hi *= 2
    for _ in range(200):  # sum r^D decreases in D: bisect
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if (r**mid).sum() > 1 else (lo, mid)
    return 0.5 * (lo + hi)


def generator_dimension(generator: Any) -> float:
    """The similarity dimension of the curve a generator makes: the generator's segments are
    copies scaled by their length over the base (0, 0) -> (1, 0); the Koch generator gives
    ln 4 / ln 3 ~ 1.2619."""
    gen = _polyline2(generator, "generator")
    return self_similar_dimension(np.linalg.norm(np.diff(gen, axis=0), axis=1))


def affine_map(matrix: Any = None, offset: Any = None, *, scale: float = 1.0, angle: float = 0.0) -> np.ndarray:
    """One affine map as the (dim, dim + 1) array [A | b] used by :func:`ifs` and
    :func:`chaos_game`: ``matrix`` A (default: ``scale`` times the rotation by ``angle``
    radians in 2D) and ``offset`` b (default 0)."""
    if matrix is None:
        c, s = np.cos(angle), np.sin(angle)
        matrix = scale * np.array([[c, -s], [s, c]])
    a = np.asarray(matrix, dtype=float)
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] not in (2, 3):
        raise ValueError(f"matrix must be 2x2 or 3x3, got shape {a.shape}")
    b = np.zeros(len(a)) if offset is None else np.asarray(offset, dtype=float).reshape(-1)
    if b.shape != (len(a),):
        raise ValueError(f"offset must have {len(a)} values, got {b.tolist()}")
    return np.hstack([a, b[:, None]])


SIERPINSKI_IFS = np.stack([affine_map(scale=0.5, offset=o) for o in ([0, 0], [0.5, 0], [0.25, np.sqrt(3) / 4])])
"""The three half-size maps whose attractor is the Sierpinski triangle on the unit triangle."""

BARNSLEY_FERN = np.array(
    [
        [[0, 0, 0], [0, 0.16, 0]],
        [[0.85, 0.04, 0], [-0.04, 0.85, 1.6]],
        [[0.2, -0.26, 0], [0.23, 0.22, 1.6]],
        [[-0.15, 0.28, 0], [0.26, 0.24, 0.44]],
    ]
)
"""Barnsley's fern: four affine maps, best drawn by :func:`chaos_game` with probabilities
(0.01, 0.85, 0.07, 0.07)."""


def _maps(maps: Any) -> np.ndarray:
    m = np.ascontiguousarray(np.asarray(maps, dtype=float))
    if m.ndim == 2:
        m = m[None]
    if m.ndim != 3 or m.shape[1] not in (2, 3) or m.shape[2] != m.shape[1] + 1 or len(m) == 0:
        raise ValueError(f"maps must have shape (k, 2, 3) or (k, 3, 4) (rows [A | b]), got {m.shape}")
    bad = np.argwhere(~np.isfinite(m))
    if len(bad):
        raise ValueError(f"map {bad[0, 0]} has a value that is not finite")
    return m


def ifs(maps: Any, depth: int, start: Any = None, *, max_bytes: float = DEFAULT_MAX_BYTES) -> np.ndarray:
    """Recursion of a user transformation, deterministically: the (n, dim) point set ``start``
    (default: the origin) replaced ``depth`` times by the union of its images under every map of
    the iterated function system ``maps`` ((k, dim, dim + 1) rows [A | b], x -> A x + b).
    Returns (k^depth * n, dim) points, those from map 0 first at every level."""
    m = _maps(maps)
    d, dim = _depth(depth), m.shape[1]
    pts = np.zeros((1, dim)) if start is None else np.ascontiguousarray(np.asarray(start, dtype=float).reshape(-1, dim))
    result = _core.fractals.ifs_points(pts, m, d, float(max_bytes))
    return _checks.fractals.ifs(result, pts, m, d)


def chaos_game(
    maps: Any,
    n_points: int,
    *,
    probabilities: Any = None,
    start: Any = None,
    skip: int = 20,
    seed: int = 0,
    max_bytes: float = DEFAULT_MAX_BYTES,
) -> np.ndarray:
    """The attractor of an iterated function system by the chaos game: from ``start`` (default
    the origin), ``skip + n_points`` steps each apply one map chosen at random with the given
    ``probabilities`` (default proportional to |det A|, with a floor so that no map is never
    chosen); the first ``skip`` points are dropped. Returns (n_points, dim), reproducible for
    ``seed``."""
    m = _maps(maps)
    dim = m.shape[1]
    if isinstance(n_points, bool) or int(n_points) != n_points or n_points < 0:
        raise ValueError(f"n_points must be a non-negative integer, got {n_points!r}")
    if isinstance(skip, bool) or int(skip) != skip or skip < 0:
        raise ValueError(f"skip must be a non-negative integer, got {skip!r}")
    if probabilities is None:
        det = np.abs(np.linalg.det(m[:, :, :dim]))
        p = np.maximum(det, 0.01 * max(det.max(), 1e-12))
    else:
        p = np.asarray(probabilities, dtype=float).reshape(-1)
    p = np.ascontiguousarray(p / p.sum() if p.sum() > 0 else p)
    x0 = np.zeros(dim) if start is None else np.ascontiguousarray(np.asarray(start, dtype=float).reshape(-1))
    args = (int(n_points), int(skip), _seed(seed))
    result = _core.fractals.chaos_game(m, p, x0, *args, float(max_bytes))
    return _checks.fractals.chaos_game(result, m, p, x0, args)


def ifs_dimension(maps: Any) -> float:
    """The similarity dimension of the attractor of an IFS of similarities (each A a scaled
    rotation or reflection), from the ratios |det A|^(1/dim) by Moran's equation; the
    :data:`SIERPINSKI_IFS` gives ln 3 / ln 2. Refuses maps that are not similarities."""
    m = _maps(maps)
    dim = m.shape[1]
    a = m[:, :, :dim]
    ratios = np.abs(np.linalg.det(a)) ** (1.0 / dim)
    gram = np.einsum("kji,kjl->kil", a, a)
    for j, (g, r) in enumerate(zip(gram, ratios)):
        if not np.allclose(g, r * r * np.eye(dim), atol=1e-9 * max(r * r, 1e-300)):
            raise ValueError(f"map {j} is not a similarity (A^T A is not a multiple of the identity)")
    return self_similar_dimension(ratios)


def _escape(resolution: Any, bounds: Any, max_iter: int, radius: float, c: Optional[complex]) -> np.ndarray:
    rows, cols = (
        (int(resolution), int(resolution)) if np.ndim(resolution) == 0 else (int(resolution[0]), int(resolution[1]))
    )
    if rows < 1 or cols < 1:
        raise ValueError(f"resolution must be positive, got {resolution!r}")
    x0, x1, y0, y1 = (float(v) for v in bounds)
    args = (x0, x1, y0, y1, rows, cols, int(max_iter), float(radius))
    counts = _core.fractals.escape_time(
        *args, c is not None, 0.0 if c is None else c.real, 0.0 if c is None else c.imag
    )
    return _checks.fractals.escape_time(counts, args, c)


def mandelbrot(
    resolution: Any = 512, bounds: Sequence[float] = (-2.0, 1.0, -1.5, 1.5), *, max_iter: int = 100, radius: float = 2.0
) -> np.ndarray:
    """Escape-time counts of the Mandelbrot set, z -> z^2 + c from z = 0 for every grid point c,
    in C++ over threads: an int32 array (rows, cols) (``resolution``: one number for a square
    grid, or (rows, cols)) over ``bounds`` = (x0, x1, y0, y1), row 0 at the top (y1), samples at
    cell centres. A count is the first n with |z_n| > ``radius``; ``max_iter`` marks points
    taken to be in the set."""
    return _escape(resolution, bounds, max_iter, radius, None)


def julia(
    c: complex,
    resolution: Any = 512,
    bounds: Sequence[float] = (-1.6, 1.6, -1.6, 1.6),
    *,
    max_iter: int = 100,
    radius: float = 2.0,
) -> np.ndarray:
    """Escape-time counts of the filled Julia set of z -> z^2 + ``c``, iterated from every grid
    point z; array layout and counts as :func:`mandelbrot`."""
    return _escape(resolution, bounds, max_iter, radius, complex(c))
