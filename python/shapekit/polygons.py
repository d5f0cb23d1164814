"""Polygons and the geometric side of manifold meshes.

A polygon is given by its corners P = (p1, ..., pn), (n, 2) or (n, 3) float64, closed by the
edge (pn, p1). The predicates follow the usual definitions: *simple* when its edges meet only
where consecutive edges share a corner (no crossing, touching or folding back; in 3D it must also
be planar), *planar* when every corner lies in one plane, *convex* when it is simple and turns
the same way at every corner (collinear corners allowed unless ``strict``), *concave* when it is
simple and not convex. :func:`regular_polygon` makes the regular n-gon.

Quadrilaterals are shaded by bilinear interpolation: a quad face (a, b, c, d) in winding
order is the patch p(u, v) = (1 - v)((1 - u) p0 + u p1) + v((1 - u) p2 + u p3) with p0 = a,
p1 = b, p3 = c, p2 = d (so (u, v) = (0, 0), (1, 0), (1, 1), (0, 1) at a, b, c, d), and an
attribute f takes the same weights. :func:`bilinear_coordinates` solves the nonlinear 2 x 2
system for (u, v) of a point, :func:`bilinear_interpolate` applies the weights.

On polygon meshes, two faces of a manifold mesh meet in nothing, a common vertex or a common
edge. :func:`t_vertices` finds vertices lying inside another face's edge (a T-junction) and
:func:`overlapping_faces` coplanar faces that share area, both in C++ over a uniform grid;
:func:`manifold_check` reports them beside the topological checks. Lengths (tolerances) are in
the units of the points. In checked mode results are compared with
``shapekit.reference.polygons`` (brute force over all pairs).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Sequence

import numpy as np

from . import _checks, _core
from .mesh import as_mesh

__all__ = [
    "regular_polygon",
    "signed_area",
    "normal",
    "is_planar",
    "self_intersections",
    "is_simple",
    "is_convex",
    "is_concave",
    "t_vertices",
    "overlapping_faces",
    "ManifoldCheck",
    "manifold_check",
    "bilinear_point",
    "bilinear_coordinates",
    "bilinear_interpolate",
]


def _polygon(points: Any) -> np.ndarray:
    p = np.ascontiguousarray(np.asarray(points, dtype=float))
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise ValueError(f"a polygon must have shape (n, 2) or (n, 3), got {p.shape}")
    if len(p) < 3:
        raise ValueError(f"a polygon needs at least 3 corners, got {len(p)}")
    bad = np.flatnonzero(~np.isfinite(p).all(axis=1))
    if len(bad):
        raise ValueError(f"polygon corner {bad[0]} is not finite")
    return p


def regular_polygon(
    n: int, radius: float = 1.0, center: Sequence[float] = (0.0, 0.0), angle: float = 0.0
) -> np.ndarray:
    """The regular n-gon: (n, 2) corners counter-clockwise on the circle of ``radius`` around
    ``center``, the first at ``angle`` radians. Its edges are 2 r sin(pi / n) long and its
    inscribed circle has radius r cos(pi / n), so it stays within r (1 - cos(pi / n)) of the
    circle, an error falling as 1/n^2."""
    if isinstance(n, bool) or int(n) != n or n < 3:
        raise ValueError(f"a regular polygon needs an integer n >= 3, got {n!r}")
    if not radius > 0:
        raise ValueError(f"radius must be > 0, got {radius!r}")
    a = float(angle) + 2 * np.pi * np.arange(int(n)) / int(n)
    corners: np.ndarray = np.asarray(center, dtype=float) + float(radius) * np.stack([np.cos(a), np.sin(a)], 1)
    return corners


def signed_area(points: Any) -> float:
    """Signed area of a plane polygon (n, 2) by the shoelace formula: positive counter-clockwise."""
    p = _polygon(points)
    if p.shape[1] != 2:
        raise ValueError("signed_area needs a plane polygon (n, 2); use normal() for 3D polygons")
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def normal(points: Any) -> np.ndarray:
    """Newell's normal of a polygon (3,): its length is the area of a planar polygon, its
    direction the one from which the corners run counter-clockwise (2D input: (0, 0, area))."""
    p = _polygon(points)
    if p.shape[1] == 2:
        p = np.hstack([p, np.zeros((len(p), 1))])
    q = np.roll(p, -1, axis=0)
    newell: np.ndarray = 0.5 * np.array(
        [
            np.sum((p[:, 1] - q[:, 1]) * (p[:, 2] + q[:, 2])),
            np.sum((p[:, 2] - q[:, 2]) * (p[:, 0] + q[:, 0])),
            np.sum((p[:, 0] - q[:, 0]) * (p[:, 1] + q[:, 1])),
        ]
    )
    return newell


def _tolerance(tolerance: Optional[float], points: np.ndarray) -> float:
    if tolerance is None:
        return 1e-9 * max(float(np.ptp(points, axis=0).max()) if len(points) else 0.0, 1e-300)
    tolerance = float(tolerance)
    if not (tolerance >= 0 and np.isfinite(tolerance)):
        raise ValueError(f"tolerance must be finite and >= 0, got {tolerance!r}")
    return tolerance


def is_planar(points: Any, tolerance: Optional[float] = None) -> bool:
    """True when every corner lies within ``tolerance`` (default 1e-9 of the polygon's extent) of
    the plane through the corners' centroid normal to :func:`normal` (always for 2D input; a
    polygon with zero Newell normal, such as a figure eight, is planar when its corners are
    collinear or it lies in the plane of its best-fitting normal)."""
    p = _polygon(points)
    if p.shape[1] == 2:
        return True
    tol = _tolerance(tolerance, p)
    n = normal(p)
    centred = p - p.mean(axis=0)
    if np.linalg.norm(n) == 0:
        n = np.linalg.svd(centred)[2][-1]  # the least-squares plane
    n = n / np.linalg.norm(n)
    return bool(np.abs(centred @ n).max() <= tol)


def _plane_2d(p: np.ndarray, tolerance: Optional[float]) -> Optional[np.ndarray]:
    """The polygon in 2D: as given, or a planar 3D polygon in the coordinates of its plane
    (oriented so that its Newell normal points out of the page); None when not planar."""
    if p.shape[1] == 2:
        return p
    if not is_planar(p, tolerance):
        return None
    n = normal(p)
    centred = p - p.mean(axis=0)
    basis = np.linalg.svd(centred)[2]
    if np.linalg.norm(n) > 0:
        w = n / np.linalg.norm(n)
        u = basis[0] - (basis[0] @ w) * w
        u /= np.linalg.norm(u)
        basis = np.stack([u, np.cross(w, u)])
    return np.ascontiguousarray(centred @ basis[:2].T)


def self_intersections(points: Any, *, limit: int = 0) -> np.ndarray:
    """(k, 2) int32 pairs (i, j), i < j, of edges of the polygon that meet where they should not
    (edge i runs from corner i to corner i + 1): non-consecutive edges that cross or touch, and
    consecutive edges that fold back along one line or have no length. C++ sweep over x;
    ``limit`` > 0 stops after that many pairs. A 3D polygon must be planar (ValueError otherwise)."""
    p = _polygon(points)
    flat = _plane_2d(p, None)
    if flat is None:
        raise ValueError("the polygon is not planar: self-intersections are defined in its plane")
    result = _core.polygons.self_intersections(flat, int(limit))
    return _checks.polygons.self_intersections(result, flat, int(limit))


def is_simple(points: Any, tolerance: Optional[float] = None) -> bool:
    """True for a simple polygon: planar (3D input, within ``tolerance``) and with edges that meet
    only at the corners consecutive edges share (see :func:`self_intersections`)."""
    p = _polygon(points)
    flat = _plane_2d(p, tolerance)
    return flat is not None and len(_core.polygons.self_intersections(flat, 1)) == 0


def _turns(flat: np.ndarray) -> np.ndarray:
    e = np.roll(flat, -1, axis=0) - flat
    prev = np.roll(e, 1, axis=0)
    turns: np.ndarray = prev[:, 0] * e[:, 1] - prev[:, 1] * e[:, 0]
    return turns


def is_convex(points: Any, *, strict: bool = False, tolerance: Optional[float] = None) -> bool:
    """True for a convex polygon: simple, and turning the same way at every corner (every
    interior angle at most 180 degrees; ``strict``: below 180, so no collinear corners)."""
    p = _polygon(points)
    flat = _plane_2d(p, tolerance)
    if flat is None or len(_core.polygons.self_intersections(flat, 1)):
        return False
    turns = _turns(flat)
    scale = np.abs(turns).max()
    if scale == 0:
        return False
    sign = np.sign(np.where(np.abs(turns) <= 1e-12 * scale, 0.0, turns))
    if strict and (sign == 0).any():
        return False
    return bool((sign >= 0).all() or (sign <= 0).all())


def is_concave(points: Any, tolerance: Optional[float] = None) -> bool:
    """True for a simple polygon that is not convex (some interior angle above 180 degrees)."""
    return is_simple(points, tolerance) and not is_convex(points, tolerance=tolerance)


def t_vertices(mesh: Any, tolerance: Optional[float] = None) -> np.ndarray:
    """T-vertices of a polygon mesh: (k, 3) int32 rows (vertex, u, v), the vertex lying within
    ``tolerance`` (default 1e-9 of the mesh's extent) of the inside of edge {u, v} (u < v) and
    farther than that from both ends. A T-vertex makes two faces meet in part of an edge, which
    a manifold mesh does not allow; splitting the long edge at the vertex removes it."""
    mesh = as_mesh(mesh)
    points = np.ascontiguousarray(mesh.vertices, dtype=float)
    tol = _tolerance(tolerance, points)
    edges = _core.graph.mesh_edges(len(points), mesh.face_offsets, mesh.face_indices)
    result = _core.polygons.t_vertices(points, edges, tol)
    return _checks.polygons.t_vertices(result, points, edges, tol)


def overlapping_faces(mesh: Any, tolerance: Optional[float] = None) -> np.ndarray:
    """Pairs of faces that overlap: (k, 2) int32 rows (f, g), f < g, of faces lying in one plane
    (within ``tolerance``, default 1e-9 of the mesh's extent) whose interiors share area
    (overlapping by more than the tolerance in every direction). Faces are fan-triangulated
    from their first corner; faces side by side across an edge do not overlap, faces folded
    onto each other do. Crossing faces in different planes are :func:`shapekit.csg.self_intersections`."""
    mesh = as_mesh(mesh)
    points = np.ascontiguousarray(mesh.vertices, dtype=float)
    tol = _tolerance(tolerance, points)
    result = _core.polygons.overlapping_faces(points, mesh.face_offsets, mesh.face_indices, tol)
    return _checks.polygons.overlapping_faces(result, mesh, points, tol)


@dataclass(frozen=True)
class ManifoldCheck:
    """Where a mesh breaks the rule that two faces meet in nothing, a vertex or an edge:
    ``t_vertices`` (k, 3) and ``overlapping_faces`` (k, 2) (geometric), ``nonmanifold_edges``
    (edges on three or more faces) and ``nonmanifold_vertices`` (pinches) from the topology."""

    t_vertices: np.ndarray
    overlapping_faces: np.ndarray
    nonmanifold_edges: np.ndarray
    nonmanifold_vertices: np.ndarray

    @property
    def is_manifold(self) -> bool:
        return not (
            len(self.t_vertices)
            or len(self.overlapping_faces)
            or len(self.nonmanifold_edges)
            or len(self.nonmanifold_vertices)
        )

    def __bool__(self) -> bool:
        return self.is_manifold


def manifold_check(mesh: Any, tolerance: Optional[float] = None) -> ManifoldCheck:
    """The geometric and topological manifold checks of a polygon mesh in one report (see
    :class:`ManifoldCheck`); ``bool(report)`` is True for a manifold mesh."""
    mesh = as_mesh(mesh)
    report = mesh.topology()
    return ManifoldCheck(
        t_vertices(mesh, tolerance),
        overlapping_faces(mesh, tolerance),
        report.nonmanifold_edges,
        report.nonmanifold_vertices,
    )


# ---------------------------------------------------------------------------- bilinear quads
def _quads(quads: Any) -> np.ndarray:
    q = np.asarray(quads, dtype=np.float64)
    if q.ndim == 2:
        q = q[None]
    if q.ndim != 3 or q.shape[1] != 4 or q.shape[2] not in (2, 3):
        raise ValueError(f"quads must have shape (4, dim) or (n, 4, dim) with dim 2 or 3, got {np.shape(quads)}")
    bad = np.flatnonzero(~np.isfinite(q).all(axis=(1, 2)))
    if len(bad):
        raise ValueError(f"quad {bad[0]} has a non-finite corner")
    return q


def bilinear_point(quads: Any, uv: Any) -> np.ndarray:
    """The points p(u, v) of quads (n, 4, dim), corners in winding order, at parameters uv
    (n, 2): (n, dim). See the module docstring for the corner convention."""
    q = _quads(quads)
    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    return bilinear_interpolate(q, uv)


def bilinear_interpolate(values: Any, uv: Any) -> np.ndarray:
    """Per-corner values (n, 4, ...) of quads (corners in winding order a, b, c, d) interpolated
    at parameters uv (n, 2): (1 - u)(1 - v) f(a) + u (1 - v) f(b) + u v f(c) + (1 - u) v f(d)."""
    f = np.asarray(values, dtype=np.float64)
    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    if f.ndim < 2 or f.shape[1] != 4 or len(f) != len(uv):
        raise ValueError(f"values must have shape (n, 4, ...) with n = {len(uv)} parameters, got {f.shape}")
    u, v = (c.reshape((-1,) + (1,) * (f.ndim - 2)) for c in (uv[:, 0], uv[:, 1]))
    mixed: np.ndarray = (1 - u) * (1 - v) * f[:, 0] + u * (1 - v) * f[:, 1] + u * v * f[:, 2] + (1 - u) * v * f[:, 3]
    return mixed


def bilinear_coordinates(quads: Any, points: Any, iterations: int = 8) -> np.ndarray:
    """(n, 2) parameters (u, v) of points (n, dim) on quads (n, 4, dim), corners in winding
    order: the solution of p = p(u, v), by Newton's method on the 2 x 2 system (least squares
    in 3D, where a point off a nonplanar quad gets the parameters of its nearest patch point),
    ``iterations`` steps from (1/2, 1/2), in C++ (threaded, GIL released). Points outside the
    quad get parameters outside [0, 1]. Degenerate quads (zero area) give NaN."""
    q = np.ascontiguousarray(_quads(quads))
    p = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, q.shape[2]))
    if len(p) != len(q):
        raise ValueError(f"need one point per quad, got {len(p)} points for {len(q)} quads")
    steps = int(iterations)
    if steps < 0:
        raise ValueError(f"iterations must be >= 0, got {iterations!r}")
    return _checks.polygons.bilinear_coordinates(_core.polygons.bilinear_coordinates(q, p, steps), q, p, steps)
