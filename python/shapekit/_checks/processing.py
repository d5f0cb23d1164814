"""Checks of :mod:`shapekit.processing` against :mod:`shapekit.reference.processing` and
:mod:`shapekit.reference.topology`: Hausdorff distances by projecting every point on every
triangle, smoothing step by step, decimation's topology (and kept positions), and the quadric
decimator's first collapses replayed by the brute-force quadric reference."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Dict, List, Tuple

import numpy as np

from ..checked import array_differences, is_checked, verify, within
from ..reference import processing as _reference
from ..reference import topology as _topology

if TYPE_CHECKING:
    from ..mesh import Mesh

# Collapses replayed on meshes up to the limit processing.collapse_faces of checked.LIMITS (the
# reference evaluates every edge at every step): far below the region phase's 32768 faces, so
# what it replays is the exact greedy order decimate follows there.
_COLLAPSES = 6


def distances(result: np.ndarray, points: np.ndarray, target: Mesh) -> np.ndarray:
    """The distances of ``points`` to the surface of ``target`` (Hausdorff's measure) against
    the reference's projection on every triangle."""
    return verify(
        "hausdorff distances",
        result,
        lambda: _reference.point_surface_distances(points, target.vertices, (target.face_offsets, target.face_indices)),
        lambda got, ref: array_differences("distance", got, ref, rtol=1e-7, atol=1e-9),
        "processing.pairs",
        len(points) * max(1, target.n_faces),
    )


def decimation(out: Mesh, source: Mesh, source_vertex: np.ndarray, moves: bool) -> Mesh:
    """Topology kept and the result manifold; the OpenMesh methods (``moves=False``) also keep
    every position."""
    if not is_checked():
        return out

    def expected() -> Tuple[_topology.Report, np.ndarray]:
        before = _topology.topology(source.vertices, (source.face_offsets, source.face_indices))
        return before, source.vertices[source_vertex]

    def differences(got: Mesh, ref: Tuple[_topology.Report, np.ndarray]) -> List[str]:
        before, positions = ref
        after = _topology.topology(out.vertices, (out.face_offsets, out.face_indices))
        found = [] if moves else array_differences("vertex positions", out.vertices, positions, rtol=0, atol=0)
        if len(source_vertex) != out.n_vertices or not (after.is_edge_manifold and after.is_vertex_manifold):
            found.append("the result is not manifold")
        for name in ("genus", "is_closed", "n_boundary_loops", "n_components"):
            if getattr(after, name) != getattr(before, name):
                found.append(f"{name}: {getattr(before, name)} before, {getattr(after, name)} after")
        return found

    return verify("decimate", out, expected, differences)


def quadric_trace_differences(
    trace: Tuple[np.ndarray, np.ndarray, np.ndarray], ref: Dict[str, np.ndarray], cost_atol: float = 1e-300
) -> List[str]:
    """What differs between a quadric collapse trace and the reference replaying it: each
    collapse's cost and position, and whether each was the cheapest legal one (to 1e-6, the heap's
    float keys; costs below ``cost_atol`` count as equal)."""
    _pairs, costs, positions = trace
    found = array_differences("collapse costs", costs, ref["costs"], rtol=1e-9, atol=max(cost_atol, 1e-300))
    found += array_differences("collapse positions", positions, ref["positions"], rtol=1e-9, atol=1e-12)
    late = np.flatnonzero(costs > ref["cheapest"] * (1 + 1e-6) + max(cost_atol, 1e-300))
    if len(late):
        found.append(
            f"collapse {late[0]} cost {costs[late[0]]:.9g} but a legal one cost {ref['cheapest'][late[0]]:.9g}"
        )
    return found


def quadric_collapses(source: Mesh, options: Dict[str, Any]) -> None:
    """The quadric decimator's first collapses on ``source`` (closed or with its boundary
    locked, no feature angle) replayed by the reference, within ``processing.collapse_faces``."""
    if not is_checked():
        return
    closed_or_locked = options["lock_boundary"] or not (source.halfedges.face < 0).any()
    if (
        options["feature_angle"] >= 0
        or not closed_or_locked
        or not within("quadric collapses", "processing.collapse_faces", source.n_faces)
    ):
        return
    from ..processing import quadric_collapse_trace

    deviation = options["max_normal_deviation"] or None
    pairs, costs, positions = quadric_collapse_trace(
        source,
        _COLLAPSES,
        boundary="lock" if options["lock_boundary"] else "free",
        max_normal_deviation=deviation,
    )

    def expected() -> Dict[str, np.ndarray]:
        return _reference.quadric_collapses(
            source.vertices,
            source.faces,
            len(pairs),
            follow=pairs,
            lock_boundary=options["lock_boundary"],
            max_normal_deviation=deviation,
        )

    # Costs are areas times squared lengths: a cost that rounds to 0 on one side and to 1e-17
    # on the other agrees to the rounding of the mesh's size to the fourth power.
    size = float(np.linalg.norm(np.ptp(source.vertices, axis=0))) if source.n_vertices else 0.0
    cost_atol = 1e-12 * size**4 if size < 1e75 else 1e300  # size^4 overflows past 1e77

    def differences(got: np.ndarray, ref: Dict[str, np.ndarray]) -> List[str]:
        return quadric_trace_differences((pairs, costs, positions), ref, cost_atol)

    verify("quadric collapses", costs, expected, differences)


def smooth(
    points: np.ndarray,
    mesh: Mesh,
    method: str,
    iterations: int,
    lam: float,
    mu: float,
    weights: str,
    fix_boundary: bool,
) -> np.ndarray:
    """The smoothed positions against the reference's steps, to 1e-9 of the mesh's extent."""

    def differences(got: np.ndarray, ref: np.ndarray) -> List[str]:
        with np.errstate(over="ignore", invalid="ignore"):  # the tolerance scales with the mesh (1e150 or 1e-20 wide)
            extent = (
                float(np.nan_to_num(np.ptp(mesh.vertices, axis=0), posinf=np.inf).max()) if mesh.n_vertices else 1.0
            )
        return array_differences("positions", got, ref, rtol=1e-9, atol=1e-9 * extent)

    faces = (mesh.face_offsets, mesh.face_indices)
    return verify(
        f"{method} smoothing",
        points,
        lambda: _reference.smooth(mesh.vertices, faces, iterations, lam, mu, weights, fix_boundary),
        differences,
    )
