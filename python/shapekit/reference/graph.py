"""Plain-numpy (and heapq) reference of shapekit.graph: the edge set, Dijkstra with the same
tie rule (smaller vertex first), connected components."""

import heapq
from typing import List, Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike


def mesh_edges(offsets: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Distinct undirected pairs of consecutive corners (closing corner included), u < v, sorted."""
    offsets, indices = np.asarray(offsets, dtype=np.int64), np.asarray(indices, dtype=np.int64)
    if len(indices) == 0:
        return np.zeros((0, 2), dtype=np.int32)
    face = np.repeat(np.arange(len(offsets) - 1), np.diff(offsets))
    position = np.arange(len(indices))
    following = np.where(position + 1 == offsets[face + 1], offsets[face], position + 1)
    u, v = indices, indices[following]
    keep = u != v
    pairs = np.stack([np.minimum(u, v), np.maximum(u, v)], axis=1)[keep]
    return np.unique(pairs, axis=0).astype(np.int32).reshape(-1, 2)


def dijkstra(
    points: Optional[ArrayLike], n: int, edges: ArrayLike, sources: ArrayLike, target: int = -1
) -> Tuple[np.ndarray, np.ndarray]:
    """(distance, previous); weights are edge lengths, or 1 when points is None."""
    edges = np.asarray(edges, dtype=np.int64)
    if points is None:
        weights = np.ones(len(edges))
    else:
        p = np.asarray(points, dtype=float)
        weights = np.sqrt(((p[edges[:, 0]] - p[edges[:, 1]]) ** 2).sum(axis=1))
    adjacent: List[List[Tuple[int, float]]] = [[] for _ in range(n)]
    for (u, v), w in zip(edges.tolist(), weights.tolist()):
        adjacent[u].append((v, w))
        adjacent[v].append((u, w))
    distance, previous, settled = np.full(n, np.inf), np.full(n, -1, dtype=np.int32), np.zeros(n, dtype=bool)
    heap: List[Tuple[float, int]] = []
    for s in np.atleast_1d(sources).tolist():
        distance[s] = 0.0
        heapq.heappush(heap, (0.0, s))
    while heap:
        d, u = heapq.heappop(heap)
        if settled[u]:
            continue
        settled[u] = True
        if u == target:
            break
        for v, w in adjacent[u]:
            c = d + w
            if c < distance[v] or (c == distance[v] and not settled[v] and u < previous[v]):
                distance[v], previous[v] = c, u
                heapq.heappush(heap, (c, v))
    return distance, previous


def shortest_path(
    points: Optional[ArrayLike], n: int, edges: ArrayLike, source: int, target: int
) -> Tuple[np.ndarray, float]:
    distance, previous = dijkstra(points, n, edges, [source], target)
    path = [target]
    while previous[path[-1]] >= 0:
        path.append(int(previous[path[-1]]))
    return np.array(path[::-1], dtype=np.int64), float(distance[target])


def components(n: int, edges: np.ndarray) -> np.ndarray:
    """Component labels numbered by smallest vertex, by repeated label propagation."""
    label = np.arange(n, dtype=np.int64)
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    while True:
        low = np.minimum(label[edges[:, 0]], label[edges[:, 1]]) if len(edges) else np.zeros(0, dtype=np.int64)
        new = label.copy()
        np.minimum.at(new, edges[:, 0], low)
        np.minimum.at(new, edges[:, 1], low)
        new = new[new]
        if np.array_equal(new, label):
            break
        label = new
    _, numbered = np.unique(label, return_inverse=True)
    return numbered.astype(np.int32)
