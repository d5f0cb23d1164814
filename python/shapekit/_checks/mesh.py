"""Checks of :class:`shapekit.Mesh` against :mod:`shapekit.reference.mesh` (normals, planes,
adjacency as sets) and :mod:`shapekit.reference.topology` (the topology report)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable, List, Set, Tuple

import numpy as np

from ..checked import array_differences, is_checked, verify
from ..reference import mesh as _reference
from ..reference import topology as _topology
from ..topology import Topology, topology_differences

if TYPE_CHECKING:
    from ..mesh import Csr, Mesh


def _ring_differences(name: str, got: Csr, expected: List[Set[int]]) -> List[str]:
    if len(got.offsets) - 1 != len(expected):
        return [f"{name}: {len(got.offsets) - 1} rows != reference {len(expected)}"]
    out = []
    for r, ref in enumerate(expected):
        row = got.row(r).tolist()
        if len(row) != len(set(row)) or set(row) != ref:
            out.append(f"{name} row {r}: {sorted(row)} != reference {sorted(ref)}")
    return out


def vertex_neighbors(result: Csr, mesh: Mesh) -> Csr:
    """Each vertex's one-ring against the set of its edges' other ends."""
    return verify(
        "Mesh.vertex_neighbors",
        result,
        lambda: _reference.vertex_neighbor_sets(mesh.n_vertices, (mesh._offsets, mesh._indices)),
        lambda got, ref: _ring_differences("vertex_neighbors", got, ref),
    )


def vertex_faces(result: Csr, mesh: Mesh) -> Csr:
    """Each vertex's faces against the set of faces using it."""
    return verify(
        "Mesh.vertex_faces",
        result,
        lambda: _reference.vertex_face_sets(mesh.n_vertices, (mesh._offsets, mesh._indices)),
        lambda got, ref: _ring_differences("vertex_faces", got, ref),
    )


def _per_element(operation: str, name: str, result: np.ndarray, reference: Callable[[], np.ndarray]) -> np.ndarray:
    return verify(operation, result, reference, lambda got, ref: array_differences(name, got, ref, atol=1e-9))


def face_normals(result: np.ndarray, mesh: Mesh) -> np.ndarray:
    """Unit face normals against Newell's sums."""
    return _per_element(
        "Mesh.face_normals",
        "face_normals",
        result,
        lambda: _reference.face_normals(mesh.vertices, (mesh._offsets, mesh._indices)),
    )


def corner_normals(result: np.ndarray, mesh: Mesh, feature_angle: float) -> np.ndarray:
    """Corner normals against the reference's sums, skipping the corners whose terms cancel (a
    sum a millionth of its terms' size) as vertex_normals does."""

    def differences(got: np.ndarray, reference: Tuple[np.ndarray, np.ndarray, np.ndarray]) -> List[str]:
        expected, sums, sizes = reference
        settled = (sizes == 0) | (np.abs(sums).max(axis=1, initial=0.0) > 1e-6 * sizes)
        return array_differences("corner_normals", got, expected, atol=1e-9, compared=settled)

    def reference() -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        faces = (mesh._offsets, mesh._indices)
        sums, sizes = _reference.corner_normal_sums(mesh.vertices, faces, feature_angle)
        return _reference.corner_normals(mesh.vertices, faces, feature_angle), sums, sizes

    return verify("rendering.corner_normals", result, reference, differences)


def vertex_normals(result: np.ndarray, mesh: Mesh, weighting: str) -> np.ndarray:
    """Vertex normals against the reference's weighted sums, skipping the vertices whose faces
    cancel (a sum a millionth of its terms' size): their direction is rounding noise."""

    def differences(got: np.ndarray, reference_sums: Tuple[np.ndarray, np.ndarray]) -> List[str]:
        sums, sizes = reference_sums
        settled = (sizes == 0) | (np.abs(sums).max(axis=1, initial=0.0) > 1e-6 * sizes)
        return array_differences("vertex_normals", got, _reference.normalized(sums), atol=1e-9, compared=settled)

    return verify(
        "Mesh.vertex_normals",
        result,
        lambda: _reference.vertex_normal_sums(mesh.vertices, (mesh._offsets, mesh._indices), weighting),
        differences,
    )


def face_planes(result: np.ndarray, mesh: Mesh) -> np.ndarray:
    """Plane equations against the reference's normals through the centroids."""
    return _per_element(
        "Mesh.face_planes",
        "face_planes",
        result,
        lambda: _reference.face_planes(mesh.vertices, (mesh._offsets, mesh._indices)),
    )


def topology(report: Topology, points: np.ndarray, offsets: np.ndarray, indices: np.ndarray) -> Topology:
    """The topology report of the stored arrays against the reference's, field by field."""
    if not is_checked():
        return report
    return verify("Mesh.topology", report, lambda: _topology.topology(points, (offsets, indices)), topology_differences)
