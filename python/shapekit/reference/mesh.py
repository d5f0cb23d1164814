"""Plain-numpy references for the half-edge mesh's geometry and adjacency.

Independent of OpenMesh: everything is computed from (vertices, CSR faces). Used by the tests
and by checked mode (see shapekit.checked). Rings are compared as sets, since their order is
the half-edge structure's choice.
"""

from __future__ import annotations

from typing import List, Set, Tuple

import numpy as np

Faces = Tuple[np.ndarray, np.ndarray]  # (offsets (m+1,), indices)


def _corner_arrays(offsets: np.ndarray, indices: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For every corner: its face, the next corner and the previous corner (wrapping)."""
    sizes = np.diff(offsets)
    face = np.repeat(np.arange(len(sizes)), sizes)
    corner = np.arange(len(indices))
    is_last = corner == offsets[1:][face] - 1
    is_first = corner == offsets[:-1][face]
    nxt = np.where(is_last, offsets[:-1][face], corner + 1)
    prv = np.where(is_first, offsets[1:][face] - 1, corner - 1)
    return face, nxt, prv


def face_area_vectors(vertices: np.ndarray, faces: Faces) -> np.ndarray:
    """(m, 3) Newell vectors: twice the vector area of each polygon."""
    offsets, indices = faces
    face, nxt, _ = _corner_arrays(offsets, indices)
    return _newell_sums(vertices[indices], vertices[indices[nxt]], face, len(offsets) - 1)


def _newell_sums(corners: np.ndarray, following: np.ndarray, face: np.ndarray, n_faces: int) -> np.ndarray:
    """(n_faces, 3) sums of corner x following-corner cross products, per face."""
    out = np.zeros((n_faces, 3))
    np.add.at(out, face, np.cross(corners, following))
    return out


def normalized(v: np.ndarray) -> np.ndarray:
    """Unit rows (zero rows stay zero), each scaled by a power of two first so that its length
    neither underflows nor overflows."""
    largest = np.abs(v).max(axis=1, keepdims=True) if len(v) else np.zeros((0, 1))
    usable = (largest > 0) & np.isfinite(largest)
    v = np.ldexp(v, -np.frexp(np.where(usable, largest, 1.0))[1])
    length = np.linalg.norm(v, axis=1, keepdims=True)
    return np.asarray(np.divide(v, length, out=np.zeros_like(v), where=usable & (length > 0)))


def _power_of_two_scaled(vertices: np.ndarray) -> np.ndarray:
    """The vertices scaled exactly (by a power of two) to magnitude about 1: directions do not
    change, and products of coordinates at 1e300 or 1e-300 neither overflow nor underflow."""
    v = np.asarray(vertices, dtype=np.float64)
    largest = float(np.abs(v[np.isfinite(v)]).max(initial=0.0))
    return v if largest == 0 else np.ldexp(v, -np.frexp(largest)[1])


def _face_scaled_corners(vertices: np.ndarray, faces: Faces) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Each face's corners relative to its first corner, scaled by a power of two to the face's
    own extent (exact, so directions and angles do not change): a face near 1 keeps its normal
    beside one at 1e300, and so does a unit face translated to 1e300. Returns the face, next and
    previous corner arrays of ``_corner_arrays`` and the (k, 3) scaled corners."""
    offsets, indices = faces
    face, nxt, prv = _corner_arrays(offsets, indices)
    v = np.asarray(vertices, dtype=np.float64)
    relative = v[indices] - v[indices[offsets[:-1]]][face]
    extent = np.zeros(len(offsets) - 1)
    np.maximum.at(extent, face, np.where(np.isfinite(relative), np.abs(relative), 0.0).max(axis=1, initial=0.0))
    return face, nxt, prv, np.ldexp(relative, -np.frexp(extent)[1][face, None])


def face_normals(vertices: np.ndarray, faces: Faces) -> np.ndarray:
    """(m, 3) unit face normals by Newell's method (zero for degenerate faces), each face scaled
    by its own power of two first."""
    face, nxt, _, corners = _face_scaled_corners(vertices, faces)
    return normalized(_newell_sums(corners, corners[nxt], face, len(faces[0]) - 1))


def vertex_normals(vertices: np.ndarray, faces: Faces, weighting: str = "area") -> np.ndarray:
    """(n, 3) unit vertex normals: 'unweighted' average of unit face normals, 'area' sum of
    area vectors, 'angle' sum of unit face normals weighted by the corner angle."""
    return normalized(vertex_normal_sums(vertices, faces, weighting)[0])


def corner_normal_sums(vertices: np.ndarray, faces: Faces, feature_angle: float) -> Tuple[np.ndarray, np.ndarray]:
    """Per face corner (CSR order), (k, 3) the sum of the area vectors of the faces around the
    corner's vertex (one term for each of their corners there) whose unit normal is within
    ``feature_angle`` degrees of the corner's face's, and (k,) the sums of the terms' sizes. Area
    vectors are taken on each face's corners relative to its first one, the mesh scaled by one
    power of two. All pairs of corners at a vertex: sum of squared valences in memory."""
    offsets, indices = (np.asarray(a, dtype=np.int64) for a in faces)
    face, nxt, _ = _corner_arrays(offsets, indices)
    points = _power_of_two_scaled(vertices)
    local = points[indices] - points[indices[offsets[:-1]]][face]
    area = _newell_sums(local, local[nxt], face, len(offsets) - 1)
    unit = face_normals(vertices, (offsets, indices))
    order = np.argsort(indices, kind="stable")
    counts = np.bincount(indices, minlength=len(vertices))
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    valence = counts[indices]
    a = np.repeat(np.arange(len(indices)), valence)
    within = np.arange(len(a)) - np.repeat(np.cumsum(valence) - valence, valence)
    b = order[np.repeat(starts[indices], valence) + within]
    cos_limit = np.cos(np.radians(feature_angle)) - 1e-12
    keep = np.einsum("ij,ij->i", unit[face[a]], unit[face[b]]) >= cos_limit
    a, terms = a[keep], area[face[b[keep]]]
    sums, sizes = np.zeros((len(indices), 3)), np.zeros(len(indices))
    np.add.at(sums, a, terms)
    np.add.at(sizes, a, np.abs(terms).max(axis=1, initial=0.0))
    return sums, sizes


def corner_normals(vertices: np.ndarray, faces: Faces, feature_angle: float) -> np.ndarray:
    """(k, 3) unit normals per face corner split at creases sharper than ``feature_angle``
    degrees (the directions of :func:`corner_normal_sums`), each corner's face normal where its
    sum is zero."""
    sums, _ = corner_normal_sums(vertices, faces, feature_angle)
    face = _corner_arrays(*(np.asarray(a, dtype=np.int64) for a in faces))[0]
    normals = normalized(sums)
    zero = ~normals.any(axis=1)
    normals[zero] = face_normals(vertices, faces)[face[zero]]
    return normals


def vertex_normal_sums(vertices: np.ndarray, faces: Faces, weighting: str = "area") -> Tuple[np.ndarray, np.ndarray]:
    """The (n, 3) weighted sums whose directions are the vertex normals, and (n,) the sums of
    their terms' sizes (largest component). Where a sum is far shorter than its terms, the faces
    around the vertex cancel and the normal's direction is rounding noise. Area vectors come
    from the whole mesh scaled by one power of two, which keeps their ratios; unit normals and
    corner angles from each face scaled by its own."""
    offsets, indices = faces
    if weighting == "area":
        face = _corner_arrays(offsets, indices)[0]
        contribution = face_area_vectors(_power_of_two_scaled(vertices), faces)[face]
    elif weighting in ("unweighted", "angle"):
        # The scaled corners serve the face normals (as face_normals takes them) and the angles.
        face, nxt, prv, corners = _face_scaled_corners(vertices, faces)
        contribution = normalized(_newell_sums(corners, corners[nxt], face, len(offsets) - 1))[face]
        if weighting == "angle":
            a, b = corners[nxt] - corners, corners[prv] - corners
            angle = np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b))
            contribution = contribution * angle[:, None]
    else:
        raise ValueError(f"weighting must be 'unweighted', 'area' or 'angle', got {weighting!r}")
    sums, magnitude = np.zeros((len(vertices), 3)), np.zeros(len(vertices))
    np.add.at(sums, indices, contribution)
    np.add.at(magnitude, indices, np.abs(contribution).max(axis=1))
    return sums, magnitude


def face_planes(vertices: np.ndarray, faces: Faces) -> np.ndarray:
    """(m, 4) plane equations (a, b, c, d): unit normal, plane through the face centroid."""
    offsets, indices = faces
    sizes = np.diff(offsets)
    face = np.repeat(np.arange(len(sizes)), sizes)
    centroid = np.zeros((len(sizes), 3))
    np.add.at(centroid, face, vertices[indices])
    centroid /= sizes[:, None]
    n = face_normals(vertices, faces)
    return np.hstack([n, -np.einsum("ij,ij->i", n, centroid)[:, None]])


def undirected_edges(faces: Faces) -> np.ndarray:
    """(e, 2) sorted unique vertex pairs of the faces' sides (degenerate sides skipped)."""
    offsets, indices = faces
    _, nxt, _ = _corner_arrays(offsets, indices)
    pairs = np.sort(np.stack([indices, indices[nxt]], axis=1), axis=1)
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    return np.unique(pairs, axis=0) if len(pairs) else pairs.reshape(0, 2)


def vertex_neighbor_sets(n_vertices: int, faces: Faces) -> List[Set[int]]:
    """For every vertex, the set of vertices sharing an edge with it."""
    rings: List[Set[int]] = [set() for _ in range(n_vertices)]
    for u, v in undirected_edges(faces):
        rings[u].add(int(v))
        rings[v].add(int(u))
    return rings


def vertex_face_sets(n_vertices: int, faces: Faces) -> List[Set[int]]:
    """For every vertex, the set of faces that use it."""
    offsets, indices = faces
    face = np.repeat(np.arange(len(offsets) - 1), np.diff(offsets))
    out: List[Set[int]] = [set() for _ in range(n_vertices)]
    for v, f in zip(indices.tolist(), face.tolist()):
        out[v].add(f)
    return out
