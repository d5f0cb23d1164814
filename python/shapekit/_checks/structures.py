"""Checks of :mod:`shapekit.structures` against :mod:`shapekit.reference.structures`: each
table built from the mesh's face arrays in numpy, compared in canonical numbering where the
structure's own numbering is free, and the strip and fan covers decoded back to the mesh's
triangles."""

from __future__ import annotations

from typing import TYPE_CHECKING, Dict, List, Tuple, TypeVar, Union

import numpy as np

from ..checked import array_differences, verify
from ..reference import structures as _reference

if TYPE_CHECKING:
    from ..mesh import Mesh
    from ..structures import (
        CornerTable,
        ExtendedSharedVertex,
        QuadEdge,
        QuadStrips,
        TriangleFans,
        TriangleSoup,
        TriangleStrips,
        WingedEdge,
    )

C = TypeVar("C", bound="Union[TriangleStrips, TriangleFans]")


def _faces(mesh: Mesh) -> Tuple[np.ndarray, np.ndarray]:
    return mesh.face_offsets, mesh.face_indices


def _count_differences(name: str, got: np.ndarray, expected: np.ndarray) -> List[str]:
    got, expected = _reference.canonical_triangles(got), _reference.canonical_triangles(expected)
    if got.shape != expected.shape:
        return [f"{name}: decodes to {len(got)} triangles, the mesh has {len(expected)}"]
    bad = np.flatnonzero(np.any(got != expected, axis=1))
    return [f"{name}: decoded triangle {got[i].tolist()} != mesh triangle {expected[i].tolist()}" for i in bad[:10]]


def triangle_soup(result: TriangleSoup, mesh: Mesh) -> TriangleSoup:
    """The soup's corners (and, for polygon meshes, each triangle's face) against the reference's."""

    def differences(got: TriangleSoup, ref: Tuple[np.ndarray, np.ndarray]) -> List[str]:
        out = array_differences("triangle_soup.corners", got.corners, ref[0], rtol=0, atol=0)
        if not mesh.is_triangle_mesh:
            out += array_differences("triangle_soup.face_of_triangle", got.face_of_triangle, ref[1])
        return out

    return verify(
        "structures.triangle_soup", result, lambda: _reference.triangle_soup(mesh.vertices, _faces(mesh)), differences
    )


def extended_shared_vertex(result: ExtendedSharedVertex, mesh: Mesh) -> ExtendedSharedVertex:
    """The per-face neighbours and each vertex's first face against the reference's."""
    from ..structures import _as_csr

    return verify(
        "structures.extended_shared_vertex",
        result,
        lambda: (
            _reference.face_neighbors(mesh.n_vertices, _faces(mesh)),
            _reference.vertex_first_faces(mesh.n_vertices, _faces(mesh)),
        ),
        lambda got, ref: (
            array_differences("extended_shared_vertex.neighbors", _as_csr(got.neighbors).indices, ref[0])
            + array_differences("extended_shared_vertex.vertex_face", got.vertex_face, ref[1])
        ),
    )


def winged_edge_differences(got: WingedEdge, ref: Dict[str, np.ndarray]) -> List[str]:
    """Differences between a winged edge and the reference's, compared in canonical edge
    numbering; ``vertex_edge`` (whose choice is free) must be an edge at the vertex, a
    boundary one for boundary vertices."""
    if got.edges.shape != ref["edges"].shape:
        return [f"winged_edge.edges: shape {got.edges.shape} != reference {ref['edges'].shape}"]
    edges, vertex_edge, face_edge = _reference.canonical_winged_edge(got.edges, got.vertex_edge, got.face_edge)
    out = array_differences("winged_edge.edges", edges, ref["edges"])
    out += array_differences("winged_edge.face_edge", face_edge, ref["face_edge"])
    if out:
        return out
    ends = ref["edges"][:, :2]
    boundary = (ref["edges"][:, 2] < 0) | (ref["edges"][:, 3] < 0)
    v = np.arange(len(vertex_edge))
    e = np.maximum(vertex_edge, 0)
    has = vertex_edge >= 0
    touches = has & ((ends[e, 0] == v) | (ends[e, 1] == v)) if len(ends) else has & False
    for i in np.flatnonzero(~has & (ref["vertex_edge"] >= 0))[:10]:
        out.append(f"winged_edge.vertex_edge[{i}] = -1 but the vertex has edges")
    for i in np.flatnonzero(has & ~touches)[:10]:
        out.append(
            f"winged_edge.vertex_edge[{i}] = edge {vertex_edge[i]} {ends[e[i]].tolist()} does not touch the vertex"
        )
    for i in np.flatnonzero(touches & ref["boundary_vertex"] & ~boundary[e])[:10]:
        out.append(f"winged_edge.vertex_edge[{i}]: boundary vertex given the interior edge {vertex_edge[i]}")
    return out


def winged_edge(result: WingedEdge, mesh: Mesh) -> WingedEdge:
    """The winged-edge table against the reference's (:func:`winged_edge_differences`)."""
    return verify(
        "structures.winged_edge",
        result,
        lambda: _reference.winged_edge(mesh.n_vertices, _faces(mesh)),
        winged_edge_differences,
    )


def quad_edge(result: QuadEdge, mesh: Mesh) -> QuadEdge:
    """The quad-edge's onext table, data and face edges against the reference's; each vertex
    edge must leave its vertex."""

    def differences(got: QuadEdge, ref: Dict[str, np.ndarray]) -> List[str]:
        out = array_differences("quad_edge.onext", got.onext_table, ref["onext"])
        out += array_differences("quad_edge.data", got.data, ref["data"])
        out += array_differences("quad_edge.face_edge", got.face_edge, ref["face_edge"])
        has = got.vertex_edge >= 0
        wrong = has & (got.data[np.maximum(got.vertex_edge, 0)] != np.arange(len(has)))
        out += [
            f"quad_edge.vertex_edge[{v}] = {got.vertex_edge[v]} does not leave vertex {v}"
            for v in np.flatnonzero(wrong)[:10]
        ]
        return out

    return verify(
        "structures.quad_edge",
        result,
        lambda: _reference.quad_edge(mesh.n_vertices, _faces(mesh), mesh.edges),
        differences,
    )


def quad_strips(result: QuadStrips, mesh: Mesh) -> QuadStrips:
    """The strips' decoded quads against the mesh's quads, as sets of canonical quads."""

    def differences(got: QuadStrips, ref: np.ndarray) -> List[str]:
        got_q, ref_q = _reference.canonical_polygons(got.quads()), _reference.canonical_polygons(ref)
        if got_q.shape != ref_q.shape:
            return [f"quad_strips: decodes to {len(got_q)} quads, the mesh has {len(ref_q)}"]
        bad = np.flatnonzero(np.any(got_q != ref_q, axis=1))
        return [f"quad_strips: decoded quad {got_q[i].tolist()} != mesh quad {ref_q[i].tolist()}" for i in bad[:10]]

    return verify("structures.quad_strips", result, lambda: mesh.face_indices.reshape(-1, 4), differences)


def corner_table(result: CornerTable, mesh: Mesh) -> CornerTable:
    """The corner table's V and O against the reference's."""

    def differences(got: CornerTable, ref: Tuple[np.ndarray, np.ndarray]) -> List[str]:
        return array_differences("corner_table.V", got.V, ref[0]) + array_differences("corner_table.O", got.O, ref[1])

    return verify(
        "structures.corner_table", result, lambda: _reference.corner_table(mesh.n_vertices, _faces(mesh)), differences
    )


def _triangle_cover(name: str, result: C, mesh: Mesh) -> C:
    return verify(
        f"structures.{name}",
        result,
        lambda: _reference.fan_triangles(_faces(mesh)),
        lambda got, ref: _count_differences(name, got.triangles(), ref),
    )


def triangle_strips(result: TriangleStrips, mesh: Mesh) -> TriangleStrips:
    """The strips decoded against the mesh's fan triangulation, as sets of triangles."""
    return _triangle_cover("triangle_strips", result, mesh)


def triangle_fans(result: TriangleFans, mesh: Mesh) -> TriangleFans:
    """The fans decoded against the mesh's fan triangulation, as sets of triangles."""
    return _triangle_cover("triangle_fans", result, mesh)
