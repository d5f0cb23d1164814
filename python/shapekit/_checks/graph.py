"""Checks of :mod:`shapekit.graph` against :mod:`shapekit.reference.graph`: the edge set,
Dijkstra's distances and paths, and the connected components."""

from __future__ import annotations

from typing import TYPE_CHECKING, List, Optional, Tuple

import numpy as np

from ..checked import array_differences, verify
from ..reference import graph as _reference

if TYPE_CHECKING:
    from ..graph import ShortestPath


def edges(result: np.ndarray, offsets: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """The edge set against the reference's distinct pairs of consecutive corners."""
    return verify(
        "graph.edges",
        result,
        lambda: _reference.mesh_edges(offsets, indices),
        lambda got, exp: array_differences("edges", got, exp),
    )


def shortest_path(result: ShortestPath, w: Optional[np.ndarray], n: int, e: np.ndarray, s: int, t: int) -> ShortestPath:
    """The path and its length against the reference's Dijkstra (``w`` the points, or None for hop counts)."""

    def differences(got: ShortestPath, exp: Tuple[np.ndarray, float]) -> List[str]:
        exp_path = exp[0]
        found = array_differences("path", got.vertices, exp_path) if np.isfinite(exp[1]) else []
        return found + array_differences("length", np.array([got.length]), np.array([exp[1]]))

    return verify("graph.shortest_path", result, lambda: _reference.shortest_path(w, n, e, s, t), differences)


def distances(result: np.ndarray, w: Optional[np.ndarray], n: int, e: np.ndarray, src: np.ndarray) -> np.ndarray:
    """The distances from the sources against the reference's Dijkstra."""
    return verify(
        "graph.distances",
        result,
        lambda: _reference.dijkstra(w, n, e, src)[0],
        lambda got, exp: array_differences("distances", got, exp),
    )


def components(result: np.ndarray, n: int, e: np.ndarray) -> np.ndarray:
    """The component labels against the reference's."""
    return verify(
        "graph.components",
        result,
        lambda: _reference.components(n, e),
        lambda got, exp: array_differences("components", got, exp),
    )
