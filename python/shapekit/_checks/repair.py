"""Checks of :mod:`shapekit.repair` against :mod:`shapekit.reference.repair`: the C++ result
dictionaries (index maps, flipped faces, welded clusters, removed faces, triangulations) against
the reference's, before the repaired mesh is built from them. The core's results are typed
(``_core.repair.Orientation``, ``VertexRemap``, ``FaceRepair``), the reference's dicts with the
same names."""

from __future__ import annotations

from typing import Any, Dict, Iterable, List, Tuple

import numpy as np

from .._core.repair import FaceRepair, Orientation, VertexRemap
from ..checked import array_differences, verify
from ..reference import repair as _reference

Expected = Dict[str, Any]


def _index_differences(
    result: Orientation | VertexRemap | FaceRepair, expected: Expected, keys: Iterable[str]
) -> List[str]:
    out: List[str] = []
    for key in keys:
        out += array_differences(key, np.asarray(getattr(result, key)), np.asarray(expected[key]))
    return out


def _orient_differences(
    result: Orientation, expected: Expected, faces: Tuple[np.ndarray, np.ndarray], n_vertices: int
) -> List[str]:
    out = _index_differences(result, expected, ["face_component", "nonorientable_components"])
    if out:
        return out
    m = len(faces[0]) - 1
    flipped = np.zeros(m, dtype=bool)
    flipped[result.flipped_faces] = True
    orientable = expected["orientable_faces"]
    wrong = np.flatnonzero(orientable & (flipped != expected["flip"]))
    out += [f"face {f}: flipped {bool(flipped[f])} != reference {bool(expected['flip'][f])}" for f in wrong[:10]]
    _, want = _reference.flip_faces(faces, flipped)
    if not np.array_equal(result.indices, want):
        out.append("faces: the result is not the input with exactly flipped_faces reversed")
    same = _reference.count_same_direction_edges((result.offsets, result.indices), n_vertices)
    if same != len(result.inconsistent_edges):
        out.append(f"{same} same-direction two-face edges remain, {len(result.inconsistent_edges)} reported")
    if len(expected["nonorientable_components"]) == 0 and same:
        out.append(f"{same} same-direction two-face edges remain on an orientable mesh")
    return out


def orient_consistently(result: Orientation, offsets: np.ndarray, indices: np.ndarray, n_vertices: int) -> Orientation:
    """Components and flipped faces against the reference's BFS; the faces left consistent."""
    return verify(
        "repair.orient_consistently",
        result,
        lambda: _reference.orient_consistently((offsets, indices), n_vertices),
        lambda got, ref: _orient_differences(got, ref, (offsets, indices), n_vertices),
    )


def orient_outward(result: Orientation, points: np.ndarray, offsets: np.ndarray, indices: np.ndarray) -> Orientation:
    """As :func:`orient_consistently`, and the closed components' volumes and reversals."""

    def differences(got: Orientation, ref: Expected) -> List[str]:
        out = _orient_differences(got, ref, (offsets, indices), len(points))
        out += _index_differences(got, ref, ["reversed_components", "closed_components"])
        scale = float(np.ptp(points, axis=0).max()) if len(points) else 1.0
        out += array_differences(
            "component_volumes",
            got.component_volumes,
            ref["component_volumes"],
            rtol=1e-9,
            atol=1e-12 * scale * scale * scale,
        )  # inf, not OverflowError, at 1e150
        return out

    return verify(
        "repair.orient_outward", result, lambda: _reference.orient_outward(points, (offsets, indices)), differences
    )


def weld_vertices(
    result: VertexRemap,
    points: np.ndarray,
    offsets: np.ndarray,
    indices: np.ndarray,
    tolerance: float,
    remove_degenerate: bool,
) -> VertexRemap:
    """The welded clusters, the degenerate faces and (then) the faces against the reference's."""

    def differences(got: VertexRemap, ref: Expected) -> List[str]:
        out = _index_differences(got, ref, ["vertex_map", "source_vertex", "degenerate_faces"])
        if not out and remove_degenerate:
            keep = np.ones(len(ref["offsets"]) - 1, dtype=bool)
            keep[ref["degenerate_faces"]] = False
            ref = dict(
                ref,
                face_source=np.flatnonzero(keep),
                indices=ref["indices"][np.repeat(keep, np.diff(ref["offsets"]))],
                offsets=np.concatenate([[0], np.cumsum(np.diff(ref["offsets"])[keep])]),
            )
        if not out:
            out += _index_differences(got, ref, ["offsets", "indices"] + (["face_source"] if remove_degenerate else []))
        return out

    return verify(
        "repair.weld_vertices",
        result,
        lambda: _reference.weld_vertices(points, (offsets, indices), tolerance),
        differences,
    )


def remove_unreferenced_vertices(
    result: VertexRemap, n_vertices: int, offsets: np.ndarray, indices: np.ndarray
) -> VertexRemap:
    """The vertex maps and renumbered faces against the reference's."""
    return verify(
        "repair.remove_unreferenced_vertices",
        result,
        lambda: _reference.remove_unreferenced_vertices(n_vertices, (offsets, indices)),
        lambda got, ref: _index_differences(got, ref, ["vertex_map", "source_vertex", "indices"]),
    )


def remove_degenerate_faces(
    result: FaceRepair, points: np.ndarray, offsets: np.ndarray, indices: np.ndarray, area_tolerance: float
) -> FaceRepair:
    """Removed and repaired faces and the faces left against the reference's."""
    return verify(
        "repair.remove_degenerate_faces",
        result,
        lambda: _reference.remove_degenerate_faces(points, (offsets, indices), area_tolerance),
        lambda got, ref: _index_differences(
            got, ref, ["removed_faces", "repaired_faces", "face_source", "offsets", "indices"]
        ),
    )


def triangulate(
    result: FaceRepair, points: np.ndarray, offsets: np.ndarray, indices: np.ndarray, method: str
) -> FaceRepair:
    """The triangles, as the reference judges them: each polygon covered, wound like it."""
    return verify(
        "repair.triangulate",
        result,
        lambda: None,
        lambda got, _: _reference.triangulation_differences(
            points, (offsets, indices), got.indices, got.face_source, method, got.fallback_faces
        ),
    )
