"""Plain-numpy references for point clouds: brute-force k nearest neighbours and PCA normals.

O(n m) memory-chunked distance matrices, meant for checked mode and tests on small clouds."""
from __future__ import annotations

from typing import List, Tuple

import numpy as np


def knn(points: np.ndarray, queries: np.ndarray, k: int, chunk: int = 512) -> Tuple[np.ndarray, np.ndarray]:
    """(m, k) indices and Euclidean distances of each query's k nearest points, ascending
    (ties broken by index)."""
    points = np.asarray(points, dtype=float)
    queries = np.asarray(queries, dtype=float)
    indices = np.empty((len(queries), k), np.int64)
    distances = np.empty((len(queries), k))
    for start in range(0, len(queries), chunk):
        q = queries[start:start + chunk]
        d2 = ((q[:, None, :] - points[None, :, :]) ** 2).sum(axis=2)
        order = np.lexsort((np.broadcast_to(np.arange(len(points)), d2.shape), d2), axis=1)[:, :k]
        indices[start:start + chunk] = order
        distances[start:start + chunk] = np.sqrt(np.take_along_axis(d2, order, axis=1))
    return indices, distances


def radius_neighbors(points: np.ndarray, queries: np.ndarray, radius: float) -> List[np.ndarray]:
    """For each query the indices (ascending) of the points within ``radius``."""
    points, queries = np.asarray(points, dtype=float), np.asarray(queries, dtype=float)
    return [np.flatnonzero(((points - q) ** 2).sum(axis=1) <= radius * radius) for q in queries]


def neighbor_set_differences(got_rows: List[np.ndarray], expected_rows: List[np.ndarray]) -> List[str]:
    """Queries whose neighbour sets differ."""
    out = []
    for i, (got, expected) in enumerate(zip(got_rows, expected_rows)):
        if not np.array_equal(np.sort(got), expected):
            out.append(f"query {i}: neighbours {sorted(got.tolist())[:8]} != reference {expected.tolist()[:8]}")
    return out


def pca_normals(points: np.ndarray, k: int) -> np.ndarray:
    """(n, 3) unit normals: the eigenvector of the smallest eigenvalue of the covariance of
    each point's k nearest neighbours (itself included). Sign arbitrary."""
    points = np.asarray(points, dtype=float)
    idx, _ = knn(points, points, k)
    nb = points[idx]
    centred = nb - nb.mean(axis=1, keepdims=True)
    cov = np.einsum("nki,nkj->nij", centred, centred)
    _, vectors = np.linalg.eigh(cov)
    return vectors[:, :, 0]


def jet_normals(points: np.ndarray, k: int, degree: int) -> np.ndarray:
    """(n, 3) unit normals of a least-squares height polynomial of ``degree`` over each point's
    k nearest neighbours, in the PCA frame through the point, coordinates divided by the
    farthest neighbour's distance (as the C++ code; solved here by numpy's least squares)."""
    points = np.asarray(points, dtype=float)
    idx, dist = knn(points, points, k)
    nb = points[idx]
    centred = nb - nb.mean(axis=1, keepdims=True)
    _, frame = np.linalg.eigh(np.einsum("nki,nkj->nij", centred, centred))
    local = np.einsum("nkd,nde->nke", nb - points[:, None, :], frame) / np.maximum(dist[:, -1], 1e-300)[:, None, None]
    x, y, h = local[..., 2], local[..., 1], local[..., 0]
    columns = [x ** (total - p) * y ** p for total in range(degree + 1) for p in range(total + 1)]
    normals = np.empty_like(points)
    for i in range(len(points)):
        coeffs = np.linalg.lstsq(np.stack([c[i] for c in columns], axis=1), h[i], rcond=None)[0]
        normals[i] = frame[i] @ np.array([1.0, -coeffs[2], -coeffs[1]])
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)


def normal_differences(got: np.ndarray, expected: np.ndarray, tolerance: float = 1e-6) -> List[str]:
    """Rows where two normal fields disagree as unoriented lines (|cos| below 1 - tolerance)."""
    got, expected = np.asarray(got), np.asarray(expected)
    if got.shape != expected.shape:
        return [f"normals: shape {got.shape} != reference {expected.shape}"]
    cosine = np.abs((got * expected).sum(axis=1))
    bad = np.flatnonzero(cosine < 1 - tolerance)
    return [f"normal {i}: {got[i].tolist()} is not parallel to reference {expected[i].tolist()} (|cos| {cosine[i]:.9f})"
            for i in bad[:10]] + ([f"{len(bad)} normals differ"] if len(bad) > 10 else [])


def orient_normals_mst(points: np.ndarray, normals: np.ndarray, k: int) -> np.ndarray:
    """Normals flipped along the minimum spanning forest of the symmetric k-NN graph (scipy's
    MST), each tree rooted at its highest point turned up (+z), each other normal turned to
    agree with its parent's. Edge weight 1 - |n_v . n_w| + |n . e| / |e| (n the two normals
    made to agree and averaged, e the edge), as the C++ code; both flips leave it unchanged."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import breadth_first_order, connected_components, minimum_spanning_tree

    points, normals = np.asarray(points, dtype=float), np.array(normals, dtype=float)
    n = len(points)
    idx, _ = knn(points, points, min(k + 1, n))
    rows, cols = np.repeat(np.arange(n), idx.shape[1]), idx.reshape(-1)
    pairs = np.unique(np.sort(np.stack([rows, cols], axis=1)[rows != cols], axis=1), axis=0)
    a, b = pairs[:, 0], pairs[:, 1]
    cosine = (normals[a] * normals[b]).sum(axis=1)
    edge = points[b] - points[a]
    length = np.linalg.norm(edge, axis=1)
    agreeing = normals[b] * np.where(cosine < 0, -1.0, 1.0)[:, None]
    across = np.abs((0.5 * (normals[a] + agreeing) * edge).sum(axis=1)) / np.where(length > 0, length, 1.0)
    # +1 on every edge: the same forest (all trees have n - 1 edges), and no zero weights,
    # which scipy would read as missing edges.
    weight = 2.0 - np.abs(cosine) + np.where(length > 0, across, 0.0)
    forest = minimum_spanning_tree(coo_matrix((weight, (a, b)), shape=(n, n)).tocsr())
    _, part = connected_components(forest, directed=False)
    by_height = np.argsort(-points[:, 2], kind="stable")
    for root in by_height[np.unique(part[by_height], return_index=True)[1]]:
        if normals[root, 2] < 0:
            normals[root] = -normals[root]
        order, parent = breadth_first_order(forest, root, directed=False, return_predecessors=True)
        for v in order[1:]:
            if normals[v] @ normals[parent[v]] < 0:
                normals[v] = -normals[v]
    return normals


def orientation_differences(got: np.ndarray, expected: np.ndarray) -> List[str]:
    """Rows whose normals point opposite ways (the fields are the same lines, flipped or not)."""
    flipped = np.flatnonzero((np.asarray(got) * np.asarray(expected)).sum(axis=1) < 0)
    return [f"{len(flipped)} normals point the other way than the reference's, first {flipped[:8].tolist()}"] if len(flipped) else []
