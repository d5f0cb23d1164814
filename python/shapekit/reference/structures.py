"""Plain-numpy references for the textbook mesh data structures (shapekit.structures).

Independent of OpenMesh and of the C++ core: everything is computed from ``vertices`` and CSR
``faces = (offsets, indices)`` by matching directed sides. The inputs are expected to be what
the half-edge structure holds (``Mesh.vertices`` and ``(Mesh.face_offsets, Mesh.face_indices)``),
where every directed side occurs at most once; a ValueError says so otherwise.

Numbering that the half-edge structure chooses freely is fixed here canonically: the
reference winged edge numbers its edges by sorted vertex pair (lo, hi) and runs each from lo to
hi. :func:`canonical_winged_edge` brings a winged-edge table in any numbering to that form.
"""

from __future__ import annotations

from typing import Any, Dict, Tuple

import numpy as np

from . import rays as _rays
from .mesh import _corner_arrays

Faces = Tuple[np.ndarray, np.ndarray]  # (offsets (m+1,), indices)

# Winged-edge columns (see shapekit.structures.WingedEdge).
START, END, FACE_LEFT, FACE_RIGHT, LEFT_PREV, LEFT_NEXT, RIGHT_PREV, RIGHT_NEXT = range(8)


def _faces(faces: Faces) -> Tuple[np.ndarray, np.ndarray]:
    offsets, indices = faces
    return np.asarray(offsets, dtype=np.int64), np.asarray(indices, dtype=np.int64)


def _sides(
    n_vertices: int, offsets: np.ndarray, indices: np.ndarray
) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per corner: face, next corner, previous corner, and the corner across its side (the
    corner whose side runs the other way; -1 if none)."""
    face, nxt, prv = _corner_arrays(offsets, indices)
    n = max(int(n_vertices), 1)
    key = indices * n + indices[nxt]
    order = np.argsort(key, kind="stable")
    sorted_key = key[order]
    if len(sorted_key) > 1 and np.any(sorted_key[1:] == sorted_key[:-1]):
        c = int(order[1:][sorted_key[1:] == sorted_key[:-1]][0])
        raise ValueError(
            f"the side {int(indices[c])} -> {int(indices[nxt[c]])} occurs in more than one face "
            f"(face {int(face[c])}): not a half-edge mesh's faces"
        )
    twin_key = indices[nxt] * n + indices
    twin = np.full(len(indices), -1, dtype=np.int64)
    if len(sorted_key):
        pos = np.minimum(np.searchsorted(sorted_key, twin_key), len(sorted_key) - 1)
        found = sorted_key[pos] == twin_key
        twin[found] = order[pos[found]]
    return face, nxt, prv, twin


def triangle_soup(vertices: np.ndarray, faces: Faces) -> Tuple[np.ndarray, np.ndarray]:
    """(t, 3, 3) corner positions of the faces' fan triangulation (see :func:`fan_triangles`),
    and the (t,) face of each triangle."""
    offsets, _ = _faces(faces)
    counts = np.maximum(np.diff(offsets) - 2, 0)
    return np.asarray(vertices, dtype=float)[fan_triangles(faces)], np.repeat(np.arange(len(counts)), counts)


def fan_triangles(faces: Faces) -> np.ndarray:
    """(t, 3) vertex indices of the faces' fan triangulation: face f with corners c0 .. c(k-1)
    gives (c0, ci, ci+1) for i = 1 .. k-2, faces in order."""
    return np.asarray(_rays.fan_triangles(*_faces(faces))[0])


def face_neighbors(n_vertices: int, faces: Faces) -> np.ndarray:
    """Extended shared vertex: per corner c, the face across the side from the next corner to
    the one after it (in a triangle, the side opposite c; -1 on the boundary), in the faces'
    CSR layout."""
    offsets, indices = _faces(faces)
    face, nxt, _, twin = _sides(n_vertices, offsets, indices)
    # Side s runs from corner s to the next corner, so the side opposite c is side next(c).
    across = twin[nxt]
    return np.where(across >= 0, face[np.maximum(across, 0)], -1)


def vertex_first_faces(n_vertices: int, faces: Faces) -> np.ndarray:
    """Extended shared vertex: per vertex the smallest-numbered face using it (-1 if none)."""
    offsets, indices = _faces(faces)
    face_of_corner = np.repeat(np.arange(len(offsets) - 1), np.diff(offsets))
    out = np.full(n_vertices, np.iinfo(np.int64).max, dtype=np.int64)
    np.minimum.at(out, indices.astype(np.int64), face_of_corner)
    return np.where(out == np.iinfo(np.int64).max, -1, out)


def quad_edge(n_vertices: int, faces: Faces, edges: np.ndarray) -> Dict[str, np.ndarray]:
    """Guibas and Stolfi's quad-edge in the numbering of ``edges`` (e, 2) (quarter-edge 4e runs
    edges[e, 0] -> edges[e, 1], 4e + 2 back, 4e + 1 and 4e + 3 the dual edges from the right
    face to the left and back). Returns ``onext`` (4e,), ``data`` (4e,) (origin vertex, or face,
    -1 for a hole) and ``face_edge`` (m,). Around a vertex, onext follows the faces
    counter-clockwise (the edge leaving it after corner c's side is the reverse of the side
    ending at c); a boundary vertex's last side, which has no face, turns to its first."""
    offsets, indices = _faces(faces)
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    face, nxt, prv, _ = _sides(n_vertices, offsets, indices)
    n = max(int(n_vertices), 1)
    n_q = 4 * len(edges)
    keys = np.minimum(edges[:, 0], edges[:, 1]) * n + np.maximum(edges[:, 0], edges[:, 1])
    order = np.argsort(keys)
    u, v = indices, indices[nxt]
    e = order[np.searchsorted(keys[order], np.minimum(u, v) * n + np.maximum(u, v))] if len(u) else u
    q_of_corner = 4 * e + np.where(edges[e, 0] == u, 0, 2) if len(u) else u
    onext = np.full(n_q, -1, dtype=np.int64)

    # The quad-edge's four directed edges of edge q // 4: q % 4 counts quarter turns.
    def turned(q: np.ndarray, quarters: int) -> np.ndarray:
        return np.asarray(4 * (q // 4) + (q % 4 + quarters) % 4)

    def sym(q: np.ndarray) -> np.ndarray:
        return turned(q, 2)

    onext[q_of_corner] = sym(q_of_corner[prv])
    primal = np.r_[4 * np.arange(len(edges)), 4 * np.arange(len(edges)) + 2].astype(np.int64)
    origin = np.where(primal % 4 == 0, edges[primal // 4, 0], edges[primal // 4, 1])
    origin_of = np.full(n_q, -1, dtype=np.int64)
    origin_of[primal] = origin
    # Pair each vertex's side without a face with the one side leaving it that no face's
    # corner reaches (one of each per boundary vertex: the half-edge mesh has one fan there).
    free = primal[onext[primal] < 0]
    unreached = np.setdiff1d(primal, onext[q_of_corner])
    free = free[np.argsort(origin_of[free], kind="stable")]
    unreached = unreached[np.argsort(origin_of[unreached], kind="stable")]
    if len(free) != len(unreached) or np.any(origin_of[free] != origin_of[unreached]):
        raise ValueError("boundary sides do not pair up: a vertex with more than one boundary fan")
    onext[free] = unreached
    oprev = np.empty(n_q, dtype=np.int64)
    oprev[onext[primal]] = primal
    onext[turned(primal, 1)] = turned(oprev[primal], 3)
    face_of_q = np.full(n_q, -1, dtype=np.int64)
    face_of_q[q_of_corner] = face
    data = np.empty(n_q, dtype=np.int64)
    data[primal] = origin
    data[turned(primal, 1)] = face_of_q[sym(primal)]  # the face on q's right
    face_edge = q_of_corner[offsets[:-1]] if len(offsets) > 1 else np.zeros(0, dtype=np.int64)
    return {"onext": onext.astype(np.int32), "data": data.astype(np.int32), "face_edge": face_edge.astype(np.int32)}


def quad_strip_quads(offsets: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """(q, 4) quads of quad strips (CSR of rungs): (s[2i], s[2i+1], s[2i+3], s[2i+2])."""
    offsets, indices = np.asarray(offsets, dtype=np.int64), np.asarray(indices, dtype=np.int64)
    counts = np.maximum(np.diff(offsets) // 2 - 1, 0)
    start = np.repeat(offsets[:-1], counts)
    i = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
    at = start + 2 * i
    return np.stack([indices[at], indices[at + 1], indices[at + 3], indices[at + 2]], axis=1)


def corner_table(n_vertices: int, faces: Faces) -> Tuple[np.ndarray, np.ndarray]:
    """Rossignac's corner table (V, O) of a triangle mesh; ValueError naming the first
    non-triangle face."""
    offsets, indices = _faces(faces)
    sizes = np.diff(offsets)
    bad = np.flatnonzero(sizes != 3)
    if len(bad):
        raise ValueError(
            f"the corner table needs a triangle mesh, but face {int(bad[0])} has {int(sizes[bad[0]])} corners"
        )
    c = np.arange(len(indices))
    nxt = 3 * (c // 3) + (c + 1) % 3
    _, _, _, twin = _sides(n_vertices, offsets, indices)
    # The side facing c is next(c) -> prev(c): the side leaving next(c). Across it, the twin
    # leaves the corner at prev(c); its prev is the opposite corner.
    t = twin[nxt]
    O = np.where(t >= 0, 3 * (t // 3) + (t + 2) % 3, -1)
    return indices.astype(np.int32), O.astype(np.int32)


def winged_edge(n_vertices: int, faces: Faces) -> Dict[str, np.ndarray]:
    """The winged-edge table in canonical numbering: edges are the sorted unique vertex
    pairs (lo, hi), each running lo -> hi; face_left traverses it lo -> hi, face_right hi -> lo;
    the wings are the edges before/after it in each face's counter-clockwise traversal.

    Returns ``edges`` (e, 8), ``vertex_edge`` (n,) (a boundary edge where the vertex has one,
    else its smallest edge; -1 if isolated), ``face_edge`` (m,) (the edge from corner 0 to
    corner 1), and ``boundary_vertex`` (n,) bool."""
    offsets, indices = _faces(faces)
    face, nxt, prv, _twin = _sides(n_vertices, offsets, indices)
    u, v = indices, indices[nxt]
    n = max(int(n_vertices), 1)
    pair_key, corner_edge = np.unique(np.minimum(u, v) * n + np.maximum(u, v), return_inverse=True)
    corner_edge = corner_edge.reshape(-1)
    keys = np.stack([pair_key // n, pair_key % n], axis=1)
    n_edges = len(keys)
    table = np.full((n_edges, 8), -1, dtype=np.int64)
    table[:, START], table[:, END] = keys[:, 0], keys[:, 1]
    forward = u < v
    for side, mask in ((0, forward), (1, ~forward)):
        e = corner_edge[mask]
        table[e, FACE_LEFT + side] = face[mask]
        table[e, LEFT_PREV + 2 * side] = corner_edge[prv[mask]]
        table[e, LEFT_NEXT + 2 * side] = corner_edge[nxt[mask]]

    boundary_edge = (table[:, FACE_LEFT] < 0) | (table[:, FACE_RIGHT] < 0)
    n_v, big = int(n_vertices), np.iinfo(np.int64).max

    def smallest_edge(edge_ids: np.ndarray) -> np.ndarray:
        best = np.full(n_v, big)
        np.minimum.at(best, keys[edge_ids, 0], edge_ids)
        np.minimum.at(best, keys[edge_ids, 1], edge_ids)
        return best

    smallest = smallest_edge(np.arange(n_edges))
    smallest_boundary = smallest_edge(np.flatnonzero(boundary_edge))
    boundary_vertex = smallest_boundary < big
    vertex_edge = np.where(boundary_vertex, smallest_boundary, np.where(smallest < big, smallest, -1))

    face_edge = corner_edge[offsets[:-1]] if len(offsets) > 1 else np.zeros(0, dtype=np.int64)
    return {
        "edges": table.astype(np.int32),
        "vertex_edge": vertex_edge.astype(np.int32),
        "face_edge": face_edge.astype(np.int32),
        "boundary_vertex": boundary_vertex,
    }


def canonical_winged_edge(
    edges: np.ndarray, vertex_edge: np.ndarray, face_edge: np.ndarray
) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A winged-edge table in any edge numbering and orientation, renumbered the reference's
    way (edges by sorted vertex pair, each running lo -> hi). Returns (edges, vertex_edge,
    face_edge) with edge indices translated; -1 stays -1."""
    edges = np.asarray(edges, dtype=np.int64)
    flip = edges[:, START] > edges[:, END]
    oriented = edges.copy()
    oriented[flip] = edges[flip][:, [END, START, FACE_RIGHT, FACE_LEFT, RIGHT_PREV, RIGHT_NEXT, LEFT_PREV, LEFT_NEXT]]
    order = np.lexsort((oriented[:, END], oriented[:, START]))
    new_index = np.empty(len(edges), dtype=np.int64)
    new_index[order] = np.arange(len(edges))

    def translate(a: Any) -> np.ndarray:
        a = np.asarray(a, dtype=np.int64)
        return np.where(a >= 0, new_index[np.maximum(a, 0)] if len(new_index) else a, -1)

    out = oriented[order]
    for col in (LEFT_PREV, LEFT_NEXT, RIGHT_PREV, RIGHT_NEXT):
        out[:, col] = translate(out[:, col])
    return out.astype(np.int32), translate(vertex_edge).astype(np.int32), translate(face_edge).astype(np.int32)


def strip_triangles(offsets: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """(t, 3) triangles of triangle strips (CSR): (s[i], s[i+1], s[i+2]) for even i and
    (s[i+1], s[i], s[i+2]) for odd i within each strip; degenerate triangles dropped."""
    offsets, indices = np.asarray(offsets, dtype=np.int64), np.asarray(indices, dtype=np.int64)
    lengths = np.diff(offsets)
    counts = np.maximum(lengths - 2, 0)
    start = np.repeat(offsets[:-1], counts)
    i = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
    a, b, c = indices[start + i], indices[start + i + 1], indices[start + i + 2]
    odd = (i % 2) == 1
    tri = np.stack([np.where(odd, b, a), np.where(odd, a, b), c], axis=1)
    return np.asarray(tri[(tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])])


def fan_decoded_triangles(offsets: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """(t, 3) triangles of triangle fans (CSR, centre first): (centre, r[i], r[i+1])."""
    offsets, indices = np.asarray(offsets, dtype=np.int64), np.asarray(indices, dtype=np.int64)
    lengths = np.diff(offsets)
    counts = np.maximum(lengths - 2, 0)
    start = np.repeat(offsets[:-1], counts)
    i = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
    return np.stack([indices[start], indices[start + 1 + i], indices[start + 2 + i]], axis=1)


def canonical_polygons(polygons: np.ndarray) -> np.ndarray:
    """(m, k) polygons rotated (orientation kept) to start at their smallest vertex, then sorted
    lexicographically: equal exactly when two lists hold the same oriented polygons."""
    t = np.asarray(polygons, dtype=np.int64)
    t = t.reshape(-1, t.shape[-1] if t.ndim == 2 else 1)
    shift = np.argmin(t, axis=1)
    rows = np.arange(len(t))[:, None]
    rotated = t[rows, (shift[:, None] + np.arange(t.shape[1])) % t.shape[1]]
    return np.asarray(rotated[np.lexsort(rotated.T[::-1])] if len(rotated) else rotated)


def canonical_triangles(triangles: np.ndarray) -> np.ndarray:
    """Triangles rotated (orientation kept) so that the smallest vertex comes first, then sorted
    lexicographically: two lists cover the same oriented triangles, each as often, exactly when
    their canonical forms are equal."""
    return canonical_polygons(np.asarray(triangles, dtype=np.int64).reshape(-1, 3))
