"""Checks of :mod:`shapekit.subdivision` against :mod:`shapekit.reference.subdivision`: the
refined mesh of the rules the reference covers, up to a renumbering of its vertices, on meshes
whose half-edge form is their arrays (manifold and consistently wound)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Dict

import numpy as np

from ..checked import is_checked, verify
from ..reference import subdivision as _reference

if TYPE_CHECKING:
    from ..mesh import Mesh


def reference_args(args: Dict[str, Any]) -> Dict[str, Any]:
    """The resolved arguments of :func:`shapekit.subdivide` as the reference's
    ``subdivide_arrays`` takes them (creases of positive sharpness only)."""
    sharp = args["crease_sharpness"] > 0
    return dict(
        vertices=args["points"],
        faces=(args["offsets"], args["indices"]),
        scheme=args["scheme"],
        levels=args["levels"],
        boundary=args["boundary"],
        creases=args["crease_vertices"].reshape(-1, 2)[sharp],
        crease_sharpness=args["crease_sharpness"][sharp],
        corners=args["corner_vertices"],
        corner_sharpness=args["corner_sharpness"],
        holes=args["holes"],
    )


def _nothing_to_split(mesh: Mesh) -> bool:
    """Whether the mesh is manifold and consistently wound, so that its half-edge form (which
    the references do not model) is its arrays: asked of the half-edge structure where it exists, else of the topology
    report, which does not build it."""
    if mesh.has_halfedge_structure:
        return not mesh.split
    # A face that repeats a vertex (collapsed to a segment or a point) would be detached.
    offsets, indices = np.asarray(mesh.face_offsets), np.asarray(mesh.face_indices)
    face = np.repeat(np.arange(len(offsets) - 1), np.diff(offsets))
    order = np.lexsort((indices, face))
    if np.any((face[order][1:] == face[order][:-1]) & (indices[order][1:] == indices[order][:-1])):
        return False
    report = mesh.topology()
    return bool(report.is_edge_manifold and report.is_vertex_manifold and report.is_consistently_oriented)


def subdivide(refined: Mesh, mesh: Mesh, args: Dict[str, Any], limit: bool) -> Mesh:
    """OpenSubdiv's refinement (not its limit surface) against the reference rules, where they
    cover the arguments."""
    if is_checked() and not limit and _nothing_to_split(mesh) and _reference.covers(args):
        # OpenSubdiv weighs fractional sharpness in single precision.
        sharpness = np.concatenate([args["crease_sharpness"], args["corner_sharpness"]])
        rtol = 1e-6 if np.any(sharpness != np.round(sharpness)) else 1e-9
        verify(
            f"subdivide({args['scheme']!r})",
            refined,
            lambda: _reference.subdivide_arrays(**reference_args(args)),
            lambda got, ref: _reference.mesh_differences(
                got.vertices[: got.n_stored_vertices], got.stored_faces(), *ref, rtol=rtol
            ),
        )
    return refined


def subdivide_extra(
    refined: Mesh, points: np.ndarray, offsets: np.ndarray, indices: np.ndarray, scheme: str, levels: int
) -> Mesh:
    """Midpoint and Doo-Sabin refinement against the reference's (sqrt3 and butterfly have none)."""
    if scheme in ("midpoint", "doo-sabin"):
        verify(
            f"subdivide({scheme!r})",
            refined,
            lambda: _reference.subdivide_arrays(points, (offsets, indices), scheme, levels),
            lambda got, ref: _reference.mesh_differences(got.vertices, got.stored_faces(), *ref),
        )
    return refined
