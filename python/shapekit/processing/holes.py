"""Hole filling by CGAL PMP (GPL-3.0-or-later, in ``shapekit._cgal``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Tuple

import numpy as np

from ..mesh import Mesh, mesh_arguments
from .common import _as_triangles, _cgal
from .distance import HausdorffDistance, _measured


@dataclass(frozen=True)
class HoleFillReport:
    """What :func:`fill_holes` did: per boundary loop of the input, its number of edges
    (``hole_edges``) and whether it was closed (``filled``); counts of loops before and after,
    of added vertices and faces, and the Hausdorff distance to the input (its backward side
    measures how far the patches reach from the input; the forward side is 0)."""

    hole_edges: np.ndarray
    filled: np.ndarray
    n_holes: int
    n_filled: int
    boundary_loops_after: int
    n_vertices_added: int
    n_faces_added: int
    hausdorff: Optional[HausdorffDistance]

    def __str__(self) -> str:
        return (
            f"fill_holes: {self.n_filled} of {self.n_holes} holes closed ({self.n_faces_added} faces, "
            f"{self.n_vertices_added} vertices added), {self.boundary_loops_after} boundary loops left"
        )


@mesh_arguments("mesh")
def fill_holes(
    mesh: Mesh, max_hole_edges: Optional[int] = None, *, refine: bool = True, fair: bool = True, measure: Any = True
) -> Tuple[Mesh, HoleFillReport]:
    """Close the boundary loops with at most ``max_hole_edges`` edges (None: all) by CGAL PMP:
    a minimum-area triangulation of each hole (``triangulate_hole``), refined to the density
    around it (``refine``) and faired to join its surroundings smoothly (``fair``, an Eigen
    sparse solve; ``triangulate_refine_and_fair_hole``). The input's vertices and faces come
    first in the result, the patches after. Polygons are triangulated first. GPL-3.0-or-later
    (runs in ``shapekit._cgal``)."""
    if max_hole_edges is not None and max_hole_edges < 3:
        raise ValueError(f"max_hole_edges must be at least 3 (or None for every hole), got {max_hole_edges}")
    source, _ = _as_triangles(mesh)
    points, (offsets, indices), hole_edges, filled = _cgal("fill_holes").fill_holes(
        source.vertices, source.face_offsets, source.face_indices, int(max_hole_edges or 0), bool(refine), bool(fair)
    )
    out = Mesh._from_arrays(points, offsets, indices)
    filled = filled.astype(bool)
    return out, HoleFillReport(
        hole_edges,
        filled,
        len(hole_edges),
        int(filled.sum()),
        out.topology().n_boundary_loops,
        out.n_vertices - source.n_vertices,
        out.n_faces - source.n_faces,
        _measured(source, out, measure),
    )
