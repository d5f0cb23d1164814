"""Exact tests and repair of one surface: self-intersections, :func:`check` and
:func:`repair`."""

from __future__ import annotations

from typing import Callable, TypeVar

import numpy as np

from ..errors import NonManifoldError
from ..mesh import Mesh, mesh_arguments
from .operands import _cgal_csg, _triangle_mesh
from .reports import SLIVER_TOLERANCE, SurfaceReport
from .solid import ExactSolid

_Result = TypeVar("_Result")


def _on_surface_mesh(mesh: Mesh, call: Callable[[np.ndarray, np.ndarray, np.ndarray], _Result]) -> _Result:
    """``call(vertices, face_offsets, face_indices)`` of ``mesh`` as stored, or, where CGAL's
    surface mesh cannot hold the stored faces (two closed fans at one vertex, as welding a file
    of touching solids gives), of the faces as the half-edge build splits them."""
    try:
        return call(mesh.vertices, mesh.face_offsets, mesh.face_indices)
    except NonManifoldError:
        if not mesh.split:
            raise
        return call(mesh.vertices, mesh.face_offsets, mesh.face_indices)  # the split arrays now


@mesh_arguments("mesh")
def self_intersections(mesh: Mesh) -> np.ndarray:
    """Pairs of triangles that intersect other than along a shared edge or vertex.

    The pairs CGAL PMP's self_intersections finds, decided with exact predicates: candidates
    from a grid of the triangles' boxes, and none inside patches of the surface (edge-connected
    disks) whose projection onto a coordinate plane is proven one-to-one, where no two triangles
    can meet. Returns a (k, 2) int32 array of face indices, each row ascending, rows sorted;
    empty for a mesh free of self-intersections.
    Triangle meshes only (ValueError naming the first polygon otherwise); faces are those of
    ``mesh`` (a non-manifold input's split faces touch their neighbours only at split vertices,
    which counts as an intersection where they meet at a single point)."""
    pairs = _on_surface_mesh(mesh, _cgal_csg("shapekit.csg.self_intersections").self_intersecting_face_pairs)
    return np.asarray(pairs)


@mesh_arguments("mesh")
def check(mesh: Mesh, name: str = "mesh", *, strict: bool = True, tolerance: float = SLIVER_TOLERANCE) -> SurfaceReport:
    """Check ``mesh`` and report its degenerate and sliver faces and self-intersections.

    With ``strict`` (the default) the Boolean operations' input checks run first and the first
    that fails raises ValueError naming it and its faces (see :func:`union`); ``strict=False``
    only reports. Returns a :class:`SurfaceReport`; the sliver tolerance is ``tolerance`` times
    the bounding-box diagonal. Triangle meshes only (ValueError naming the first polygon).
    Exact predicates on float64 and on the float32-rounded coordinates, O(n log n)."""
    mesh = _triangle_mesh(mesh, name)
    if strict:
        ExactSolid(mesh, name=name)
    inspect = _cgal_csg("shapekit.csg.check").inspect_surface
    size, as_double, as_float = _on_surface_mesh(mesh, lambda *arrays: inspect(*arrays, float(tolerance)))
    return SurfaceReport(size, *as_double, *as_float)


@mesh_arguments("mesh")
def repair(mesh: Mesh, *, stitch: bool = True, orient: bool = True, remove_self_intersections: bool = True) -> Mesh:
    """The opt-in repair before a Boolean, through CGAL PMP: ``stitch`` merges boundary edges
    that coincide (a mesh whose faces do not share vertices), ``remove_self_intersections``
    remeshes locally and fills holes around crossing faces (CGAL's experimental repair),
    ``orient`` winds every shell so the mesh bounds a volume (outward, nested shells
    alternating). Returns a new triangle Mesh; ValueError names a step that fails."""
    mesh = _triangle_mesh(mesh, "mesh")
    points, (offsets, indices) = _cgal_csg("shapekit.csg.repair").repair_for_boolean(
        mesh.vertices, mesh.face_offsets, mesh.face_indices, stitch, orient, remove_self_intersections
    )
    return Mesh._from_arrays(points, offsets, indices)


def cgal_version() -> str:
    """The CGAL version the extension was built with."""
    return str(_cgal_csg("shapekit.csg.cgal_version").cgal_version())
