"""Plain-numpy references for volumes: brute-force signed distance to a small triangle mesh,
trilinear sampling of a dense array, classic marching cubes in numpy (the same face rule as
the C++ one, its table built here independently), and scikit-image's marching cubes (a peer,
used only where installed).

Dense arrays are x-major: ``dense[i, j, k]`` is the voxel centred at ``origin + voxel_size *
(i, j, k)``, as in :class:`shapekit.Volume`.
"""

from __future__ import annotations

from typing import Any, Dict, List, Set, Tuple

import numpy as np

__all__ = [
    "point_triangle_distance",
    "winding_number",
    "signed_distance",
    "trilinear",
    "marching_cubes",
    "marching_cubes_table",
    "canonical_triangles",
    "skimage_marching_cubes",
    "surface_voxels",
    "triangulate",
]


def triangulate(offsets: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """(m, 3) fan triangles (corners 0, k, k + 1) of CSR polygons."""
    offsets, indices = np.asarray(offsets), np.asarray(indices)
    tris = []
    sizes = np.diff(offsets)
    for k in np.unique(sizes):
        starts = offsets[:-1][sizes == k]
        for j in range(1, k - 1):
            tris.append(np.stack([indices[starts], indices[starts + j], indices[starts + j + 1]], axis=1))
    return np.concatenate(tris) if tris else np.zeros((0, 3), dtype=np.int64)


def _triangles(faces: Any) -> np.ndarray:
    """(m, 3) triangles of ``faces``: the mesh's CSR faces ``(offsets, indices)`` (fanned) or
    triangles already."""
    if isinstance(faces, tuple):
        return triangulate(*faces)
    return np.asarray(faces).reshape(-1, 3)


def _point_triangle_sq(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Squared distance from points p (n, 1, 3) to triangles (1, m, 3): Ericson's region test."""
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = np.sum(ab * ap, -1), np.sum(ac * ap, -1)
    bp = p - b
    d3, d4 = np.sum(ab * bp, -1), np.sum(ac * bp, -1)
    cp = p - c
    d5, d6 = np.sum(ab * cp, -1), np.sum(ac * cp, -1)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    shape = np.broadcast(d1, d2).shape
    v = np.zeros(shape)
    w = np.zeros(shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = 1.0 / (va + vb + vc)
        v_in, w_in = vb * denom, vc * denom
        # edges
        v_ab = d1 / (d1 - d3)
        w_ac = d2 / (d2 - d6)
        w_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
    done = np.zeros(shape, bool)

    def put(mask: np.ndarray, vv: Any, ww: Any) -> None:
        nonlocal done
        m = mask & ~done
        v[m] = np.broadcast_to(vv, shape)[m]
        w[m] = np.broadcast_to(ww, shape)[m]
        done |= m

    put((d1 <= 0) & (d2 <= 0), 0.0, 0.0)  # vertex a
    put((d3 >= 0) & (d4 <= d3), 1.0, 0.0)  # vertex b
    put((vc <= 0) & (d1 >= 0) & (d3 <= 0), v_ab, 0.0)  # edge ab
    put((d6 >= 0) & (d5 <= d6), 0.0, 1.0)  # vertex c
    put((vb <= 0) & (d2 >= 0) & (d6 <= 0), 0.0, w_ac)  # edge ac
    put((va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0), 1.0 - w_bc, w_bc)  # edge bc
    put(np.ones(shape, bool), v_in, w_in)  # face interior
    closest = a + v[..., None] * ab + w[..., None] * ac
    return np.asarray(np.sum((p - closest) ** 2, -1))


def point_triangle_distance(points: Any, vertices: Any, faces: Any, batch: int = 2_000_000) -> np.ndarray:
    """(n,) unsigned distance from each point to the nearest of the faces (brute force);
    ``faces`` (offsets, indices) as the mesh stores them, or (m, 3) triangles."""
    p = np.asarray(points, float).reshape(-1, 3)
    v = np.asarray(vertices, float)
    t = _triangles(faces)
    a, b, c = v[t[:, 0]][None], v[t[:, 1]][None], v[t[:, 2]][None]
    out = np.empty(len(p))
    step = max(1, batch // max(1, len(t)))
    for s in range(0, len(p), step):
        out[s : s + step] = np.sqrt(np.min(_point_triangle_sq(p[s : s + step, None, :], a, b, c), axis=1))
    return out


def winding_number(points: Any, vertices: Any, faces: Any, batch: int = 2_000_000) -> np.ndarray:
    """(n,) generalized winding number (Jacobson et al.): ~1 inside a closed outward mesh, ~0
    outside; ``faces`` (offsets, indices) or (m, 3) triangles."""
    p = np.asarray(points, float).reshape(-1, 3)
    v = np.asarray(vertices, float)
    t = _triangles(faces)
    out = np.empty(len(p))
    step = max(1, batch // max(1, len(t)))
    for s in range(0, len(p), step):
        q = p[s : s + step, None, :]
        a, b, c = v[t[:, 0]][None] - q, v[t[:, 1]][None] - q, v[t[:, 2]][None] - q
        la, lb, lc = (np.linalg.norm(x, axis=-1) for x in (a, b, c))
        det = np.einsum("...i,...i->...", a, np.cross(b, c))
        div = (
            la * lb * lc
            + np.einsum("...i,...i->...", a, b) * lc
            + np.einsum("...i,...i->...", b, c) * la
            + np.einsum("...i,...i->...", c, a) * lb
        )
        out[s : s + step] = np.sum(2 * np.arctan2(det, div), axis=1) / (4 * np.pi)
    return out


def signed_distance(points: Any, vertices: Any, faces: Any) -> np.ndarray:
    """(n,) signed distance to a closed outward mesh: negative inside (winding > 1/2);
    ``faces`` (offsets, indices) or (m, 3) triangles."""
    t = _triangles(faces)
    d = point_triangle_distance(points, vertices, t)
    return np.where(winding_number(points, vertices, t) > 0.5, -d, d)


def trilinear(dense: Any, origin: Any, voxel_size: float, points: Any, background: float) -> np.ndarray:
    """(n,) trilinear interpolation of an x-major dense array at world points; voxels outside
    the array read as ``background``."""
    dense = np.asarray(dense, float)
    g = (np.asarray(points, float).reshape(-1, 3) - np.asarray(origin, float)) / voxel_size
    i0 = np.floor(g).astype(np.int64)
    f = g - i0
    out = np.zeros(len(g))
    shape = np.array(dense.shape)
    for dx in (0, 1):
        for dy in (0, 1):
            for dz in (0, 1):
                idx = i0 + (dx, dy, dz)
                inside = np.all((idx >= 0) & (idx < shape), axis=1)
                val = np.full(len(g), float(background))
                val[inside] = dense[idx[inside, 0], idx[inside, 1], idx[inside, 2]]
                wgt = (
                    (f[:, 0] if dx else 1 - f[:, 0])
                    * (f[:, 1] if dy else 1 - f[:, 1])
                    * (f[:, 2] if dz else 1 - f[:, 2])
                )
                out += wgt * val
    return out


def _triangulate_loop(loop: List[int], edges: List[Tuple[int, int]]) -> List[Tuple[int, int, int]]:
    """Triangles of a loop whose diagonals never join two edges of one cube face (a diagonal
    the neighbouring cube could draw too): interval dynamic programming, ties to the smallest
    split vertex."""

    def faces(e: int) -> Set[Tuple[int, int]]:
        c, a = edges[e]
        return {(f, c >> f & 1) for f in range(3) if f != a}

    n = len(loop)

    def bad(i: int, j: int) -> int:
        return int(j - i > 1 and bool(faces(loop[i]) & faces(loop[j])))

    cost: Dict[Tuple[int, int], int] = {}
    split: Dict[Tuple[int, int], int] = {}
    for i in range(n - 1):
        cost[i, i + 1] = 0
    for length in range(2, n):
        for i in range(n - length):
            j = i + length
            options = [(cost[i, k] + cost[k, j] + bad(i, k) + bad(k, j), k) for k in range(i + 1, j)]
            cost[i, j], split[i, j] = min(options)
    out: List[Tuple[int, int, int]] = []

    def emit(i: int, j: int) -> None:
        if j - i < 2:
            return
        k = split[i, j]
        emit(i, k)
        out.append((loop[i], loop[k], loop[j]))
        emit(k, j)

    emit(0, n - 1)
    return out


def marching_cubes_table() -> Tuple[List[List[Tuple[int, int, int]]], List[Tuple[int, int]]]:
    """The 256 cases of classic marching cubes as lists of triangles of cube edges, and the
    edges as (corner, axis). Corner c sits at (c & 1, c >> 1 & 1, c >> 2 & 1); bit c of a case
    is set when corner c is below the isovalue. On each face, walked counter-clockwise seen
    from outside the cube, every crossing into the inside corners is joined to the next
    crossing out, so inside corners on an ambiguous face stay separate; the joined segments
    form loops, triangulated without a diagonal across a cube face (see _triangulate_loop)."""
    edges: List[Tuple[int, int]] = []
    for axis in range(3):
        u, w = (axis + 1) % 3, (axis + 2) % 3
        for b in range(4):
            edges.append(((b & 1) << u | (b >> 1) << w, axis))
    edge_of = {(c, a): e for e, (c, a) in enumerate(edges)}

    def edge_between(c0: int, c1: int) -> int:
        axis = (c0 ^ c1).bit_length() - 1
        return edge_of[(c0 & c1, axis)]

    faces = []
    for axis in range(3):
        u, w = (axis + 1) % 3, (axis + 2) % 3
        for side in (0, 1):
            f = [side << axis | bu << u | bw << w for bu, bw in ((0, 0), (1, 0), (1, 1), (0, 1))]
            faces.append(f if side else f[::-1])
    cases: List[List[Tuple[int, int, int]]] = []
    for config in range(256):
        inside = [bool(config >> c & 1) for c in range(8)]
        nxt: Dict[int, int] = {}
        for f in faces:
            ring = [(edge_between(f[q], f[(q + 1) % 4]), inside[f[(q + 1) % 4]] - inside[f[q]]) for q in range(4)]
            for q, (e, kind) in enumerate(ring):
                if kind == 1:
                    nxt[e] = next(ring[(q + s) % 4][0] for s in range(1, 4) if ring[(q + s) % 4][1] == -1)
        tris: List[Tuple[int, int, int]] = []
        used: Set[int] = set()
        for start in sorted(nxt):
            if start in used:
                continue
            loop: List[int] = []
            e = start
            while e not in used:
                used.add(e)
                loop.append(e)
                e = nxt[e]
            tris += _triangulate_loop(loop, edges)
        cases.append(tris)
    return cases, edges


def marching_cubes(
    dense: Any, isovalue: float = 0.0, voxel_size: float = 1.0, origin: Any = (0, 0, 0)
) -> Tuple[np.ndarray, np.ndarray]:
    """(vertices (n, 3) float64, triangles (m, 3) int64) of classic marching cubes on an
    x-major dense array, vertices sorted by their grid edge ((x * ny + y) * nz + z) * 3 + axis
    as in the C++ version, triangles wound counter-clockwise seen from above the isovalue."""
    d = np.asarray(dense, np.float32).astype(np.float64)
    iso = float(np.float32(isovalue))
    nx, ny, nz = d.shape
    if min(d.shape) < 2:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64)
    inside = d < iso
    config = np.zeros((nx - 1, ny - 1, nz - 1), np.int64)
    for c in range(8):
        config |= (
            inside[
                c & 1 : nx - 1 + (c & 1), c >> 1 & 1 : ny - 1 + (c >> 1 & 1), c >> 2 & 1 : nz - 1 + (c >> 2 & 1)
            ].astype(np.int64)
            << c
        )
    cases, edges = marching_cubes_table()
    keys = []
    for case in np.unique(config):
        if case in (0, 255):
            continue
        cells = np.argwhere(config == case)
        for tri in cases[case]:
            corner_keys = []
            for e in tri:
                c, axis = edges[e]
                p = cells + (c & 1, c >> 1 & 1, c >> 2 & 1)
                corner_keys.append(((p[:, 0] * ny + p[:, 1]) * nz + p[:, 2]) * 3 + axis)
            keys.append(np.stack(corner_keys, axis=1))
    if not keys:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64)
    unique, triangles = np.unique(np.concatenate(keys), return_inverse=True)
    axis = unique % 3
    lower = np.stack([unique // 3 // (ny * nz), unique // 3 // nz % ny, unique // 3 % nz], axis=1)
    upper = lower + np.eye(3, dtype=np.int64)[axis]
    v0, v1 = d[tuple(lower.T)], d[tuple(upper.T)]
    t = (iso - v0) / (v1 - v0)
    points = lower.astype(float)
    points[np.arange(len(points)), axis] += t
    return np.asarray(origin, float) + voxel_size * points, triangles.reshape(-1, 3).astype(np.int64)


def canonical_triangles(vertices: Any, triangles: Any, decimals: int = 6) -> np.ndarray:
    """(m, 9) triangle corner coordinates, each triangle rotated (keeping its winding) to start
    at its lexicographically smallest corner, rows sorted: equal for two meshes with the same
    oriented triangles whatever their vertex and triangle order."""
    corners = np.round(np.asarray(vertices, float)[np.asarray(triangles)], decimals)  # (m, 3, 3)
    rows = np.arange(len(corners))
    first = np.zeros(len(corners), np.int64)
    for k in (1, 2):
        a, b = corners[:, k], corners[rows, first]
        less = (a[:, 0] < b[:, 0]) | (
            (a[:, 0] == b[:, 0]) & ((a[:, 1] < b[:, 1]) | ((a[:, 1] == b[:, 1]) & (a[:, 2] < b[:, 2])))
        )
        first = np.where(less, k, first)
    rolled = np.stack([corners[np.arange(len(corners)), (first + k) % 3] for k in range(3)], axis=1)
    flat = rolled.reshape(len(corners), 9)
    return flat[np.lexsort(flat.T[::-1])] if len(flat) else flat


def skimage_marching_cubes(
    dense: Any, isovalue: float = 0.0, voxel_size: float = 1.0, origin: Any = (0, 0, 0)
) -> Tuple[np.ndarray, np.ndarray]:
    """(vertices, triangles) of scikit-image's marching cubes in world space, wound outward
    (counter-clockwise seen from the side with values above the isovalue). Needs scikit-image."""
    from skimage import measure

    verts, faces, _normals, _values = measure.marching_cubes(
        np.asarray(dense, np.float32), level=isovalue, spacing=(voxel_size,) * 3
    )
    # skimage's default winding (gradient_direction="descent") already faces the high side.
    return verts + np.asarray(origin, float), faces.astype(np.int64)


def _clip_polygon(polygon: np.ndarray, axis: int, bound: float, keep_below: bool) -> np.ndarray:
    """Sutherland-Hodgman: the part of a convex polygon (k, 3) with coordinate ``axis`` <= bound
    (or >= bound), the boundary included."""
    out = []
    k = len(polygon)
    for n in range(k):
        p, q = polygon[n], polygon[(n + 1) % k]
        sp, sq = (bound - p[axis], bound - q[axis]) if keep_below else (p[axis] - bound, q[axis] - bound)
        if sp >= 0:
            out.append(p)
        if (sp >= 0) != (sq >= 0) and sp != sq:
            out.append(p + (q - p) * (sp / (sp - sq)))
    return np.array(out).reshape(-1, 3)


def surface_voxels(points: Any, faces: Any, voxel_size: float = 1.0, origin: Any = (0, 0, 0)) -> np.ndarray:
    """int64 (n, 3) sorted unique indices of the voxels whose closed cube (centre ``origin +
    voxel_size * (i, j, k)``, side ``voxel_size``) meets a triangle: each triangle of the box's
    candidates is clipped against the cube's six faces, and the voxel counts where anything is
    left (``faces`` (offsets, indices) or (m, 3) triangles). One Python loop per triangle and
    candidate voxel: small meshes only."""
    q = (np.asarray(points, float) - np.asarray(origin, float)) / float(voxel_size)
    found = set()
    for tri in _triangles(faces):
        corners = q[tri]
        lo = np.ceil(corners.min(axis=0) - 0.5).astype(int)
        hi = np.floor(corners.max(axis=0) + 0.5).astype(int)
        for i in range(lo[0], hi[0] + 1):
            for j in range(lo[1], hi[1] + 1):
                for k in range(lo[2], hi[2] + 1):
                    if (i, j, k) in found:
                        continue
                    polygon = corners - np.array([i, j, k], float)
                    for axis in range(3):
                        polygon = _clip_polygon(polygon, axis, 0.5, True)
                        if len(polygon):
                            polygon = _clip_polygon(polygon, axis, -0.5, False)
                        if not len(polygon):
                            break
                    if len(polygon):
                        found.add((i, j, k))
    return np.array(sorted(found), dtype=np.int64).reshape(-1, 3)
