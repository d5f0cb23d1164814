"""Plain-numpy references for the repair helpers (:mod:`shapekit.repair`).

Independent of the C++ core and of OpenMesh: numpy, plus scipy (``cKDTree`` for welding with a
tolerance, ``connected_components`` for clusters and components). Used by the tests and by
checked mode. Definitions (the contract the C++ core follows):

* An *edge* is an unordered pair ``{u, v}``, ``u != v``, of consecutive corners of a face
  (cyclically); its *face count* is the number of corners whose outgoing half-edge runs along
  it. A *two-face edge* has face count exactly 2 (both corners may belong to one face).
* Orientation components: faces joined (transitively) across two-face edges. They are numbered
  in order of their lowest face. A component is *orientable* when faces can be flipped so that
  every two-face edge is traversed in opposite directions; the lowest face keeps its winding,
  which fixes every other face's flip uniquely. A component is *closed* when every edge of
  its faces is a two-face edge. Flipping ``[v0, v1, ..., vk-1]`` gives ``[v0, vk-1, ..., v1]``.
* Welding: vertices at Euclidean distance ``<= tolerance`` are joined, clusters by single
  linkage (transitively); the lowest index of a cluster survives, survivors keep their order.
"""

from __future__ import annotations

from typing import Any, Dict, List, Tuple

import numpy as np

Faces = Tuple[np.ndarray, np.ndarray]  # (offsets (m+1,), indices)


def _components(n_nodes: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Connected-component labels of the undirected graph on n_nodes with edges (a[i], b[i])."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    if n_nodes == 0:
        return np.zeros(0, dtype=np.int64)
    graph = sp.coo_matrix(
        (np.ones(len(a), dtype=np.int8), (np.asarray(a), np.asarray(b))), shape=(n_nodes, n_nodes)
    ).tocsr()
    labels: np.ndarray = connected_components(graph, directed=False)[1]
    return labels.astype(np.int64)


def _by_first_occurrence(labels: np.ndarray) -> Tuple[np.ndarray, int]:
    """Relabel so that labels are numbered in order of their first (lowest-index) element."""
    if len(labels) == 0:
        return labels.astype(np.int64), 0
    _, first = np.unique(labels, return_index=True)
    rank = np.empty(labels.max() + 1, dtype=np.int64)
    order = np.argsort(first)
    rank[np.unique(labels)[order]] = np.arange(len(first))
    return rank[labels], len(first)


def _cluster_map(n: int, labels: np.ndarray) -> Dict[str, np.ndarray]:
    """vertex_map (old -> new) and source_vertex (new -> old) for clusters given by labels."""
    survivor = np.full(labels.max() + 1 if n else 0, n, dtype=np.int64)
    np.minimum.at(survivor, labels, np.arange(n))
    representative = survivor[labels]
    keep = representative == np.arange(n)
    new_index = np.cumsum(keep) - 1
    return {"vertex_map": new_index[representative], "source_vertex": np.flatnonzero(keep)}


def _corner_tables(faces: Faces) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    offsets, indices = (np.asarray(a, dtype=np.int64) for a in faces)
    sizes = np.diff(offsets)
    face = np.repeat(np.arange(len(sizes)), sizes)
    nxt = np.arange(1, len(indices) + 1)
    if len(sizes):
        nxt[offsets[1:] - 1] = offsets[:-1]
    return offsets, indices, face, nxt


def flip_faces(faces: Faces, flip: np.ndarray) -> Faces:
    """The faces with face f reversed (first corner kept first) wherever flip[f]."""
    offsets, indices = (np.asarray(a, dtype=np.int64) for a in faces)
    out = indices.copy()
    for f in np.flatnonzero(flip):
        row = indices[offsets[f] : offsets[f + 1]]
        out[offsets[f] : offsets[f + 1]] = np.concatenate([row[:1], row[:0:-1]])
    return offsets, out


def distinct_vertex_counts(faces: Faces) -> np.ndarray:
    """(m,) number of distinct vertex indices of each face."""
    offsets, indices, face, _ = _corner_tables(faces)
    n = int(indices.max()) + 1 if len(indices) else 1
    pairs = np.unique(face * n + indices)
    return np.bincount(pairs // n, minlength=len(offsets) - 1)


# --------------------------------------------------------------------------- welding


def weld_vertices(vertices: np.ndarray, faces: Faces, tolerance: float = 0.0) -> Dict[str, Any]:
    """vertex_map, source_vertex, n_merged, the renumbered faces and the degenerate faces
    (fewer than 3 distinct vertices after renumbering) of welding within ``tolerance``."""
    points = np.asarray(vertices, dtype=np.float64) + 0.0  # -0.0 -> 0.0
    n = len(points)
    if n == 0:
        labels = np.zeros(0, dtype=np.int64)
    elif tolerance == 0:
        labels = np.unique(points, axis=0, return_inverse=True)[1].reshape(-1)
    else:
        from scipy.spatial import cKDTree

        pairs = cKDTree(points).query_pairs(float(tolerance), output_type="ndarray")
        labels = _components(n, pairs[:, 0], pairs[:, 1])
    out: Dict[str, Any] = _cluster_map(n, labels) if n else {"vertex_map": labels, "source_vertex": labels}
    offsets, indices = (np.asarray(a, dtype=np.int64) for a in faces)
    out["offsets"], out["indices"] = offsets, out["vertex_map"][indices]
    out["n_merged"] = n - len(out["source_vertex"])
    out["degenerate_faces"] = np.flatnonzero(distinct_vertex_counts((offsets, out["indices"])) < 3)
    return out


def remove_unreferenced_vertices(n_vertices: int, faces: Faces) -> Dict[str, np.ndarray]:
    """vertex_map (-1 for removed), source_vertex, removed_vertices and the renumbered faces."""
    offsets, indices = (np.asarray(a, dtype=np.int64) for a in faces)
    referenced = np.zeros(int(n_vertices), dtype=bool)
    referenced[indices] = True
    vertex_map = np.where(referenced, np.cumsum(referenced) - 1, -1)
    return {
        "vertex_map": vertex_map,
        "source_vertex": np.flatnonzero(referenced),
        "removed_vertices": np.flatnonzero(~referenced),
        "offsets": offsets,
        "indices": vertex_map[indices],
    }


def remove_degenerate_faces(vertices: np.ndarray, faces: Faces, area_tolerance: float = 0.0) -> Dict[str, np.ndarray]:
    """Consecutive repeats collapsed (cyclically; of a run the corners but its last are dropped,
    which keeps the face's first vertex first); faces left with < 3 distinct vertices or with
    area (half the Newell norm) <= area_tolerance removed; removed_faces, repaired_faces,
    face_source and the new offsets / indices."""
    offsets, indices, face, nxt = _corner_tables(faces)
    keep_corner = indices != indices[nxt]
    sizes = np.bincount(face[keep_corner], minlength=len(offsets) - 1)
    distinct = distinct_vertex_counts(faces)
    # consecutive repeats add exact zeros to the Newell sum: the area is the original face's
    area = 0.5 * np.linalg.norm(area_vectors(vertices, faces), axis=1)
    keep_face = (distinct >= 3) & (area > area_tolerance)
    collapsed = sizes < np.diff(offsets)
    corner_kept = keep_corner & keep_face[face]
    new_offsets = np.concatenate([[0], np.cumsum(np.where(keep_face, sizes, 0)[keep_face])])
    return {
        "removed_faces": np.flatnonzero(~keep_face),
        "repaired_faces": np.flatnonzero(keep_face & collapsed),
        "face_source": np.flatnonzero(keep_face),
        "offsets": new_offsets,
        "indices": indices[corner_kept],
    }


# --------------------------------------------------------------------------- orientation


def two_face_edges(faces: Faces, n_vertices: int) -> Dict[str, np.ndarray]:
    """For every two-face edge: its two corners (c1 < c2), their faces, whether the two
    half-edges run the same way, and the edge (lo, hi). Also the face count of every corner's
    edge (0 for degenerate half-edges u -> u)."""
    _offsets, indices, face, nxt = _corner_tables(faces)
    n = max(int(n_vertices), 1)
    tail, head = indices, indices[nxt]
    proper = np.flatnonzero(tail != head)
    key = np.minimum(tail[proper], head[proper]) * n + np.maximum(tail[proper], head[proper])
    _, edge_of, counts = np.unique(key, return_inverse=True, return_counts=True)
    edge_of = edge_of.reshape(-1)
    corner_count = np.zeros(len(indices), dtype=np.int64)
    corner_count[proper] = counts[edge_of]
    order = np.argsort(edge_of, kind="stable")
    two = counts[edge_of[order]] == 2
    sorted_corners = proper[order][two].reshape(-1, 2)
    c1, c2 = sorted_corners[:, 0], sorted_corners[:, 1]
    same = tail[c1] == tail[c2]
    edges = np.stack([np.minimum(tail[c1], head[c1]), np.maximum(tail[c1], head[c1])], axis=1)
    return {
        "c1": c1,
        "c2": c2,
        "f1": face[c1],
        "f2": face[c2],
        "same": same,
        "edges": edges,
        "corner_count": corner_count,
        "corner_face": face,
    }


def count_same_direction_edges(faces: Faces, n_vertices: int) -> int:
    """Number of two-face edges whose half-edges run the same way."""
    return int(np.count_nonzero(two_face_edges(faces, n_vertices)["same"]))


def orient_consistently(faces: Faces, n_vertices: int) -> Dict[str, Any]:
    """face_component, n_components, nonorientable_components, and flip (m,) bool: the unique
    flip of every face of an orientable component (faces of non-orientable components False).

    The orientation double cover: node 2f is face f as stored, 2f+1 face f flipped; a two-face
    edge joins (f1, s) with (f2, s ^ same). A component is orientable iff 2f and 2f+1 land in
    different double-cover components, and then face f is flipped iff 2f is not in the
    double-cover component of 2 * (lowest face)."""
    offsets = np.asarray(faces[0])
    m = len(offsets) - 1
    t = two_face_edges(faces, n_vertices)
    f1, f2, same = t["f1"], t["f2"], t["same"].astype(np.int64)
    labels, k = _by_first_occurrence(_components(m, f1, f2))
    a = np.concatenate([2 * f1, 2 * f1 + 1])
    b = np.concatenate([2 * f2 + same, 2 * f2 + (1 - same)])
    cover = _components(2 * m, a, b)
    root = np.full(k, m, dtype=np.int64)
    np.minimum.at(root, labels, np.arange(m))
    bad_face = cover[0::2] == cover[1::2]
    nonorientable = np.unique(labels[bad_face])
    orientable = ~np.isin(labels, nonorientable)
    flip = orientable & (cover[0::2] != cover[2 * root[labels]])
    closed = np.ones(k, dtype=bool)
    open_corner = (t["corner_count"] != 0) & (t["corner_count"] != 2)
    closed[np.unique(labels[t["corner_face"][open_corner]])] = False
    return {
        "face_component": labels,
        "n_components": k,
        "nonorientable_components": nonorientable,
        "flip": flip,
        "orientable_faces": orientable,
        "closed_components": closed,
    }


def component_volumes(vertices: np.ndarray, faces: Faces, face_component: np.ndarray, n_components: int) -> np.ndarray:
    """Signed volume of each component: sum over its faces' fan triangles (p0, pj, pj+1) of
    det / 6 (positive for outward winding on closed surfaces)."""
    offsets, indices, face, _ = _corner_tables(faces)
    points = np.asarray(vertices, dtype=np.float64)
    exponent = 0
    if len(points):
        # Relative to the bounding box's centre: a closed surface's volume does not depend on
        # the origin, and far from it the determinants would cancel (a unit box at 1e15). Scaled
        # by a power of two to a size near 1 (exact), the products neither overflow (1e300) nor
        # underflow (1e-300); the volumes are scaled back once summed.
        lo, hi = points.min(axis=0), points.max(axis=0)
        half = float(np.max(0.5 * (hi - lo)))
        if half > 0 and np.isfinite(half):
            exponent = int(np.frexp(half)[1])
        points = np.ldexp(points - (lo + 0.5 * (hi - lo)), -exponent)
    first = offsets[:-1][face]
    pos = np.arange(len(indices)) - first  # corner position within its face
    fan = np.flatnonzero((pos >= 1) & (pos < np.diff(offsets)[face] - 1))
    p0, p1, p2 = points[indices[first[fan]]], points[indices[fan]], points[indices[fan + 1]]
    six = np.einsum("ij,ij->i", p0, np.cross(p1, p2))
    out = np.zeros(n_components)
    np.add.at(out, face_component[face[fan]], six / 6.0)
    with np.errstate(over="ignore"):
        return np.ldexp(out, 3 * exponent)


def orient_outward(vertices: np.ndarray, faces: Faces) -> Dict[str, np.ndarray]:
    """orient_consistently plus component_volumes (after the operation; NaN unless the component
    is closed and orientable, where the volume depends on the origin), reversed_components
    (closed orientable components with negative volume) and the final flip of the orientable
    components' faces."""
    out = orient_consistently(faces, len(vertices))
    consistent = flip_faces(faces, out["flip"])
    volumes = component_volumes(vertices, consistent, out["face_component"], out["n_components"])
    orientable = np.ones(out["n_components"], dtype=bool)
    orientable[out["nonorientable_components"]] = False
    reverse = out["closed_components"] & orientable & (volumes < 0)
    out["reversed_components"] = np.flatnonzero(reverse)
    volumes = np.where(reverse, -volumes, volumes)
    out["component_volumes"] = np.where(out["closed_components"] & orientable, volumes, np.nan)
    out["flip"] = out["flip"] ^ reverse[out["face_component"]]
    return out


# --------------------------------------------------------------------------- triangulation


def area_vectors(vertices: np.ndarray, faces: Faces) -> np.ndarray:
    """(m, 3) Newell vectors (twice the vector area) of the faces, about each face's first corner."""
    offsets, indices, face, nxt = _corner_tables(faces)
    points = np.asarray(vertices, dtype=np.float64)
    origin = points[indices[offsets[:-1][face]]] if len(indices) else np.zeros((0, 3))
    cross = np.cross(points[indices] - origin, points[indices[nxt]] - origin)
    out = np.zeros((len(offsets) - 1, 3))
    np.add.at(out, face, cross)
    return out


def fan_triangulation(faces: Faces) -> Tuple[np.ndarray, np.ndarray]:
    """(t, 3) triangles [v0, vj, vj+1] and the (t,) source face of each."""
    offsets, indices, face, _ = _corner_tables(faces)
    first = offsets[:-1][face]
    pos = np.arange(len(indices)) - first
    fan = np.flatnonzero((pos >= 1) & (pos < np.diff(offsets)[face] - 1))
    triangles = np.stack([indices[first[fan]], indices[fan], indices[fan + 1]], axis=1)
    return triangles.reshape(-1, 3), face[fan]


def triangulation_differences(
    vertices: np.ndarray,
    faces: Faces,
    triangles: np.ndarray,
    face_map: np.ndarray,
    method: str,
    fallback_faces: Any = (),
) -> List[str]:
    """Checks a triangulation of ``faces``: k - 2 triangles per k-gon, in face order, made of
    the polygon's own vertices; triangles kept as they are; per polygon the triangles' vector
    areas sum to the polygon's (so the total area of planar polygons is preserved); with
    ``method == "fan"`` exactly the fan; with ``"ear"`` every triangle's normal agrees with its
    polygon's (dot >= 0) except in the reported ``fallback_faces``."""
    offsets, indices = (np.asarray(a, dtype=np.int64) for a in faces)
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    face_map = np.asarray(face_map, dtype=np.int64)
    sizes = np.diff(offsets)
    out: List[str] = []
    expected_map = np.repeat(np.arange(len(sizes)), sizes - 2)
    if len(face_map) != len(triangles) or not np.array_equal(face_map, expected_map):
        return [
            f"triangulate: face map of {len(face_map)} triangles != the expected {len(expected_map)} "
            f"(k - 2 per k-gon, in face order)"
        ]
    if method == "fan":
        fan, _ = fan_triangulation(faces)
        bad = np.flatnonzero(np.any(fan != triangles, axis=1))
        return [f"triangulate: triangle {t} = {triangles[t].tolist()} != fan {fan[t].tolist()}" for t in bad[:10]]
    tri_faces = (np.arange(len(triangles) + 1) * 3, triangles.reshape(-1))
    is_triangle = sizes == 3
    kept = np.flatnonzero(is_triangle[face_map])
    src = offsets[face_map[kept]]
    original = np.stack([indices[src], indices[src + 1], indices[src + 2]], axis=1)
    for t in kept[np.any(triangles[kept] != original, axis=1)][:10]:
        out.append(f"triangulate: triangle {t} of triangle face {face_map[t]} changed")
    n = max(int(indices.max()) + 1 if len(indices) else 1, int(triangles.max()) + 1 if len(triangles) else 1)
    own = np.isin(face_map[:, None] * n + triangles, np.repeat(np.arange(len(sizes)), sizes) * n + indices)
    for t in np.flatnonzero(~own.all(axis=1))[:10]:
        out.append(f"triangulate: triangle {t} {triangles[t].tolist()} uses a vertex not in face {face_map[t]}")
    # Areas in units of a power of two near the mesh's size (exact): at 1e300 (or 1e-300) the
    # products would overflow (underflow) and compare nothing.
    points = np.asarray(vertices, dtype=np.float64)
    half = float(np.ptp(points, axis=0).max()) / 2 if len(points) else 0.0
    exponent = int(np.frexp(half)[1]) if half > 0 and np.isfinite(half) else 0
    units = np.ldexp(points, -exponent)
    polygon = area_vectors(units, faces)
    tri = area_vectors(units, tri_faces)
    summed = np.zeros_like(polygon)
    np.add.at(summed, face_map, tri)
    atol = 1e-9
    for f in np.flatnonzero(~np.all(np.isclose(summed, polygon, rtol=1e-9, atol=atol), axis=1))[:10]:
        out.append(
            f"triangulate: face {f}: triangles' vector area {summed[f].tolist()} != polygon's {polygon[f].tolist()}"
        )
    if method == "ear":
        dots = np.einsum("ij,ij->i", tri, polygon[face_map])
        limit = -1e-9 * np.linalg.norm(tri, axis=1) * np.linalg.norm(polygon[face_map], axis=1)
        exempt = np.isin(face_map, np.asarray(fallback_faces, dtype=np.int64))
        for t in np.flatnonzero((dots < limit) & ~exempt)[:10]:
            out.append(f"triangulate: triangle {t} {triangles[t].tolist()} is wound against face {face_map[t]}")
    return out
