"""Plain-numpy reference for the Boolean operations (:mod:`shapekit.csg`): point membership.

A Boolean result is right where, at sample points, "inside the result" equals the operation
applied to "inside A" and "inside B". Inside is decided by the generalized winding number of
the triangles (reference.volume.winding_number: an integer, 0 or 1, away from the surface of
a closed mesh), so no C++ code takes part. Samples lie in the operands' joint bounding box,
from a fixed seed; a sample within ``margin`` of any of the three surfaces is skipped, since
rounding the exact result to double moves its surface by about one ulp.
"""

from __future__ import annotations

from typing import Callable, Dict, List, Tuple

import numpy as np

from .volume import point_triangle_distance, winding_number

OPERATIONS: Dict[str, Callable[[np.ndarray, np.ndarray], np.ndarray]] = {
    "union": np.logical_or,
    "intersection": np.logical_and,
    "difference": lambda a, b: a & ~b,
    "symmetric_difference": np.logical_xor,
}


def _inside(points: np.ndarray, vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    if len(triangles) == 0:
        return np.zeros(len(points), bool)
    inside: np.ndarray = winding_number(points, vertices, triangles) > 0.5
    return inside


def _near(points: np.ndarray, vertices: np.ndarray, triangles: np.ndarray, margin: float) -> np.ndarray:
    if len(triangles) == 0:
        return np.zeros(len(points), bool)
    near: np.ndarray = point_triangle_distance(points, vertices, triangles) < margin
    return near


def membership_differences(
    op: str,
    a: Tuple[np.ndarray, np.ndarray],
    b: Tuple[np.ndarray, np.ndarray],
    result: Tuple[np.ndarray, np.ndarray],
    n_samples: int = 200,
    seed: int = 0,
) -> List[str]:
    """Lines naming each sample point whose membership in ``result`` (vertices, triangles)
    disagrees with ``op`` applied to its membership in ``a`` and ``b``; empty when all agree."""
    meshes = [(np.asarray(v, float), np.asarray(t, np.int64).reshape(-1, 3)) for v, t in (a, b, result)]
    lo = np.minimum(meshes[0][0].min(axis=0), meshes[1][0].min(axis=0))
    hi = np.maximum(meshes[0][0].max(axis=0), meshes[1][0].max(axis=0))
    points = np.random.default_rng(seed).uniform(lo, hi, size=(n_samples, 3))
    margin = 1e-9 * float(np.max(hi - lo))
    near = np.zeros(n_samples, bool)
    for v, t in meshes:
        near |= _near(points, v, t, margin)
    inside_a, inside_b, inside_result = (_inside(points, v, t) for v, t in meshes)
    expected = OPERATIONS[op](inside_a, inside_b)
    bad = np.flatnonzero((inside_result != expected) & ~near)
    return [
        f"point {points[i].tolist()}: inside result {bool(inside_result[i])}, expected {bool(expected[i])} "
        f"(in a {bool(inside_a[i])}, in b {bool(inside_b[i])})"
        for i in bad[:10]
    ]
