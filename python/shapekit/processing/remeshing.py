"""Isotropic remeshing by CGAL PMP (GPL-3.0-or-later, in ``shapekit._cgal``)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional, Tuple

import numpy as np

from .._args import memory_limit, whole_number
from .._progress import operation
from .._types import ProgressCallback
from ..mesh import Mesh, mesh_arguments
from .common import _as_triangles, _cgal
from .distance import HausdorffDistance, _measured


@dataclass(frozen=True)
class RemeshReport:
    """What :func:`remesh_isotropic` did: the target edge length, the mean, minimum and maximum
    edge lengths after, face counts and the Hausdorff distance to the input."""

    target_edge_length: float
    mean_edge_length: float
    min_edge_length: float
    max_edge_length: float
    n_faces_before: int
    n_faces_after: int
    hausdorff: Optional[HausdorffDistance]

    def __str__(self) -> str:
        error = f"; {self.hausdorff}" if self.hausdorff else ""
        return (
            f"remesh_isotropic: {self.n_faces_before} -> {self.n_faces_after} faces, edges "
            f"{self.mean_edge_length:.4g} on average (target {self.target_edge_length:.4g}){error}"
        )


# CGAL's Surface_mesh with the remesher's properties, per face (~half a vertex, 3 half-edges).
_BYTES_PER_REMESHED_FACE = 400


def _edge_lengths(mesh: Mesh) -> np.ndarray:
    e = mesh.edges
    return np.asarray(np.linalg.norm(mesh.vertices[e[:, 0]] - mesh.vertices[e[:, 1]], axis=1))


@mesh_arguments("mesh")
def remesh_isotropic(
    mesh: Mesh,
    target_edge_length: float,
    iterations: int = 3,
    *,
    protect_boundary: bool = True,
    measure: Any = True,
    max_memory: Optional[float] = None,
    progress: Optional[ProgressCallback] = None,
) -> Tuple[Mesh, RemeshReport]:
    """Isotropic remeshing towards edges of ``target_edge_length`` (units of length) by CGAL
    PMP's ``isotropic_remeshing`` (Botsch-Kobbelt: split, collapse, flip to valence 6,
    tangential relaxation, projection onto the input), ``iterations`` rounds. Boundary edges are
    split to the target and then kept unless ``protect_boundary=False``. Polygons are
    triangulated first. A result estimated (area / equilateral triangles of the target) beyond
    ``max_memory`` bytes (default half the physical memory) raises MemoryError before any work.
    ``progress``: a callback taking the fraction done, as for :func:`decimate` (the remesher's
    fraction is estimated from its work so far). GPL-3.0-or-later (runs in ``shapekit._cgal``)."""
    if not (math.isfinite(target_edge_length) and target_edge_length > 0):
        raise ValueError(f"target_edge_length must be a positive length, got {target_edge_length}")
    source, _ = _as_triangles(mesh)
    with np.errstate(over="ignore", invalid="ignore"):  # in units of the target: no overflow at 1e300
        corners = source.vertices[source.face_indices.reshape(-1, 3)] / float(target_edge_length)
        area = 0.5 * float(
            np.sum(np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1))
        )
        faces = area / (0.25 * math.sqrt(3))
    limit = memory_limit(max_memory)
    if faces * _BYTES_PER_REMESHED_FACE > limit:
        raise MemoryError(
            f"remesh_isotropic: about {faces:.3g} faces of edge {target_edge_length:g} would take "
            f"{faces * _BYTES_PER_REMESHED_FACE / 2**30:.3g} GiB, beyond the limit of {limit / 2**30:.3g} "
            "GiB; use a longer target_edge_length or pass a larger max_memory"
        )
    remesher = _cgal("remesh_isotropic")
    with operation(progress) as stages:
        stages.stage(0.0, 0.9)  # then the result's half-edge mesh
        points, (offsets, indices) = remesher.isotropic_remesh(
            source.vertices,
            source.face_offsets,
            source.face_indices,
            float(target_edge_length),
            whole_number(iterations, "iterations", 1),
            bool(protect_boundary),
        )
        stages.stage(0.9, 1.0)
        out = Mesh._from_arrays(points, offsets, indices)
    lengths = _edge_lengths(out)
    return out, RemeshReport(
        float(target_edge_length),
        float(lengths.mean()),
        float(lengths.min()),
        float(lengths.max()),
        mesh.n_faces,
        out.n_faces,
        _measured(source, out, measure),
    )
