"""Checks of :mod:`shapekit.polygons` against :mod:`shapekit.reference.polygons`, which tests
every pair of edges, of vertex and edge, or of faces."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..checked import array_differences, is_checked, verify
from ..reference import polygons as _reference

if TYPE_CHECKING:
    from ..mesh import Mesh


def self_intersections(result: np.ndarray, flat: np.ndarray, limit: int) -> np.ndarray:
    """The crossing edge pairs of the polygon (in its plane, ``flat``) against every pair; a call
    stopped after ``limit`` pairs is not compared."""
    if limit:
        return result
    return verify(
        "polygons.self_intersections",
        result,
        lambda: _reference.self_intersections(flat),
        lambda got, exp: array_differences("pairs", got, exp),
        "polygons.corners",
        len(flat),
    )


def t_vertices(result: np.ndarray, points: np.ndarray, edges: np.ndarray, tolerance: float) -> np.ndarray:
    """T-vertices against every vertex tested on every edge."""
    return verify(
        "polygons.t_vertices",
        result,
        lambda: _reference.t_vertices(points, edges, tolerance),
        lambda got, exp: array_differences("rows", got, exp),
        "polygons.vertex_edge_pairs",
        len(points) * len(edges),
    )


def overlapping_faces(result: np.ndarray, mesh: Mesh, points: np.ndarray, tolerance: float) -> np.ndarray:
    """Overlapping face pairs against every pair of faces."""
    return verify(
        "polygons.overlapping_faces",
        result,
        lambda: _reference.overlapping_faces(points, mesh.face_offsets, mesh.face_indices, tolerance),
        lambda got, exp: array_differences("pairs", got, exp),
        "polygons.faces",
        is_checked() and mesh.n_faces,
    )


def bilinear_coordinates(result: np.ndarray, quads: np.ndarray, points: np.ndarray, iterations: int) -> np.ndarray:
    """Bilinear parameters against the reference's Newton steps, quad by quad."""
    return verify(
        "polygons.bilinear_coordinates",
        result,
        lambda: _reference.bilinear_coordinates(quads, points, iterations),
        lambda got, exp: array_differences("uv", got, exp, rtol=1e-9, atol=1e-9),
        "polygons.quads",
        len(quads),
    )
