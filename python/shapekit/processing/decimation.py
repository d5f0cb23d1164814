"""Quadric-error decimation by edge collapses (our own, or OpenMesh's Decimater) and its trace."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple, cast

import numpy as np

from .. import _checks, _core
from .._progress import operation
from .._types import DecimationMethod, ProgressCallback
from ..mesh import Mesh, mesh_arguments
from .common import _as_triangles, _Deferred, _value
from .distance import HausdorffDistance, _measured


@dataclass(frozen=True)
class DecimateReport:
    """What :func:`decimate` did: face counts before and after, the target asked for, the
    smallest count the topology allows (``minimum_faces``), whether the target was reached
    (False when no legal collapse was left: normal-flip, aspect or feature constraints, or the
    error bound), the input vertex of every output vertex (``source_vertex``: with the OpenMesh
    methods the vertex itself, unmoved; with ``"quadric"`` the surviving representative of the
    input vertices merged into it, whose index outlived every collapse, at a new position),
    the genus and boundary-loop counts before and after (counted when first read), and the
    Hausdorff distance to the input (:attr:`hausdorff`, measured when first read)."""

    n_faces_before: int
    n_faces_after: int
    target_faces: Optional[int]
    minimum_faces: int
    reached_target: bool
    source_vertex: np.ndarray
    distance: Any = field(default=None, repr=False, compare=False)  # a _Deferred, a HausdorffDistance or None
    triangulated: bool = False
    # (genus before, boundary loops before, genus after, boundary loops after): a _Deferred or a tuple
    counts: Any = field(default=None, repr=False, compare=False)

    @property
    def genus_before(self) -> Optional[int]:
        """The input's genus (None where it is not a closed orientable manifold's)."""
        return cast(Optional[int], _value(self.counts)[0])

    @property
    def boundary_loops_before(self) -> int:
        """The input's number of boundary loops."""
        return cast(int, _value(self.counts)[1])

    @property
    def genus_after(self) -> Optional[int]:
        """The result's genus: equal to :attr:`genus_before` (collapses keep the topology)."""
        return cast(Optional[int], _value(self.counts)[2])

    @property
    def boundary_loops_after(self) -> int:
        """The result's number of boundary loops: equal to :attr:`boundary_loops_before`."""
        return cast(int, _value(self.counts)[3])

    @property
    def hausdorff(self) -> Optional[HausdorffDistance]:
        """The :class:`HausdorffDistance` between the input and the result (None with
        ``measure=False``): measured on first read, in the checked mode that was current when
        :func:`decimate` ran, then kept. Measuring takes about as long as the decimation itself,
        so results whose distance is never read do not pay for it."""
        return cast(Optional[HausdorffDistance], _value(self.distance))

    def __str__(self) -> str:
        target = f" (target {self.target_faces})" if self.target_faces is not None else ""
        error = f"; {self.hausdorff}" if self.hausdorff else ""
        return (
            f"decimate: {self.n_faces_before} -> {self.n_faces_after} faces{target}, genus "
            f"{self.genus_before} -> {self.genus_after}, boundary loops {self.boundary_loops_before} -> "
            f"{self.boundary_loops_after}{error}"
        )


# "heap" is the former name of "openmesh" (OpenMesh's DecimaterT), kept as an alias.
_METHODS = ("quadric", "openmesh", "heap", "multiple-choice")


def _decimation_options(
    max_error: Optional[float],
    boundary: str,
    feature_angle: Optional[float],
    max_normal_deviation: Optional[float],
    min_aspect_ratio: Optional[float],
    method: str,
    samples: int,
) -> Dict[str, Any]:
    if boundary not in ("lock", "free"):
        raise ValueError(f"boundary must be 'lock' or 'free', got {boundary!r}")
    if method not in _METHODS:
        raise ValueError(f"method must be 'quadric', 'openmesh' or 'multiple-choice', got {method!r}")
    if method == "quadric" and min_aspect_ratio is not None:
        raise ValueError("min_aspect_ratio is an option of the OpenMesh methods only (method='openmesh')")
    if max_error is not None and not (math.isfinite(max_error) and max_error >= 0):
        raise ValueError(f"max_error must be a finite distance >= 0, got {max_error}")
    return dict(
        max_error=-1.0 if max_error is None else float(max_error),
        lock_boundary=boundary == "lock",
        feature_angle=-1.0 if feature_angle is None else float(feature_angle),
        max_normal_deviation=0.0 if max_normal_deviation is None else float(max_normal_deviation),
        min_aspect_ratio=0.0 if min_aspect_ratio is None else float(min_aspect_ratio),
        method=method,
        random_samples=int(samples),
    )


def _reachable(mesh: Mesh, wanted: float, lock_boundary: bool) -> int:
    """The face count nearest ``wanted`` that collapses can reach (parity where each removes two)."""
    n = mesh.n_faces
    t = max(1, min(n, round(wanted)))
    two_per_collapse = lock_boundary or not (mesh.halfedges.face < 0).any()
    if two_per_collapse and (n - t) % 2:
        t = t + 1 if t < n else t - 1
    return t


def _face_target(mesh: Mesh, target: Any, lock_boundary: bool) -> int:
    """A face count from an int (kept as asked) or a ratio in (0, 1] (made reachable)."""
    if isinstance(target, (int, np.integer)) and not isinstance(target, bool):
        if target < 0:
            raise ValueError(f"face targets must be >= 0, got {target}")
        return int(target)
    ratio = float(target)
    if not 0.0 < ratio <= 1.0:
        raise ValueError(f"ratios must be in (0, 1], got {ratio}")
    return _reachable(mesh, ratio * mesh.n_faces, lock_boundary)


def _topology_counts(before: Mesh, after: Mesh) -> Tuple[Optional[int], int, Optional[int], int]:
    """Genus and boundary loops of a mesh and of its decimated copy, for the report."""
    t, u = before.topology(), after.topology()
    return t.genus, t.n_boundary_loops, u.genus, u.n_boundary_loops


@mesh_arguments("mesh")
def decimate(
    mesh: Mesh,
    target_faces: Any = None,
    *,
    max_error: Optional[float] = None,
    boundary: str = "lock",
    feature_angle: Optional[float] = None,
    max_normal_deviation: Optional[float] = 90.0,
    min_aspect_ratio: Optional[float] = None,
    method: DecimationMethod = "quadric",
    random_samples: int = 8,
    parallel: bool = True,
    measure: Any = True,
    progress: Optional[ProgressCallback] = None,
) -> Tuple[Mesh, DecimateReport]:
    """Quadric-error decimation (Garland-Heckbert) by edge collapses, cheapest first.

    ``target_faces``: a face count (met exactly when reachable) or a ratio in (0, 1] of the
    input's faces; ``max_error``: a bound in units of length, alone (decimate as far as it allows)
    or with a target (stop at whichever comes first). ``method="quadric"`` (the default): our
    own C++ collapses on flat arrays, each merged vertex placed at its quadric's minimum (vertices
    move: better quality than keeping them), ``max_error`` bounding each collapse's quadric RMS
    distance sqrt(error / area), the area-weighted root-mean-square distance of the new vertex
    from the planes of the input faces merged into it; quadrics and costs are taken relative to the
    bounding box's lowest corner, so a mesh far from the origin decimates as it would there.
    ``"openmesh"`` (alias ``"heap"``):
    OpenMesh's Decimater by half-edge collapses (no vertex moves; ``max_error`` is OpenMesh's
    Hausdorff bound that no input vertex may end up farther from the result, area samples may
    exceed it slightly); ``"multiple-choice"``: OpenMesh's best of ``random_samples`` random
    candidates per step (faster, worse). Collapses never change a component's genus, closedness
    or boundary loops (the link condition), and the result stays manifold; ``boundary="lock"``
    also keeps every boundary vertex in place, ``"free"`` lets boundary edges collapse along the
    boundary. ``feature_angle`` (degrees) makes edges with a sharper dihedral angle features that
    only collapse along themselves (quadric: feature corners and ends never move);
    ``max_normal_deviation`` (degrees, None: off) refuses collapses turning a face normal more;
    ``min_aspect_ratio`` (OpenMesh methods only) refuses collapses making triangles thinner.
    Polygons are triangulated first. Raises ValueError for a target below the minimum the
    topology allows (naming it) or, on closed meshes and locked boundaries where each collapse
    removes two faces, a count of the wrong parity. ``parallel`` (quadric, meshes of 32768 faces
    and more, a target at most 1/8 of them): compact regions of the mesh (a Morton-order split, up
    to 32) are decimated concurrently first, region borders frozen and a shared cost limit
    rising by rounds, down to 2x the target plus the borders (4x where the mesh is only cut in
    two, below 131072 faces), then again with neighbouring
    regions merged in pairs (down to two), then the rest goes cheapest first
    as usual; every guarantee above holds, the order is greedy only within each region (measured
    at the exact greedy's Hausdorff distance), and the result depends on the mesh alone, not on
    the thread count. ``parallel=False``: one exact greedy order throughout, the order checked
    mode replays against the reference (:func:`quadric_collapse_trace`). ``measure``: True, a
    sample count, or False (no Hausdorff distance), measured when ``report.hausdorff`` is first
    read. ``progress``: a callable taking the fraction done (0 to 1), called from this thread
    at most every 0.1 s during the work; returning False cancels with
    :class:`shapekit.errors.Cancelled`, leaving the input as it was. O(F log F), the region phase on all cores."""
    _, levels, report = _decimate_levels(
        mesh,
        [target_faces],
        max_error,
        boundary,
        feature_angle,
        max_normal_deviation,
        min_aspect_ratio,
        method,
        random_samples,
        measure,
        parallel,
        progress,
    )
    return levels[0], report[0]


def _decimate_levels(
    mesh: Mesh,
    targets: List[Any],
    max_error: Optional[float],
    boundary: str,
    feature_angle: Optional[float],
    max_normal_deviation: Optional[float],
    min_aspect_ratio: Optional[float],
    method: str,
    random_samples: int,
    measure: Any,
    parallel: bool = True,
    progress: Optional[ProgressCallback] = None,
) -> Tuple[Mesh, List[Mesh], List[DecimateReport]]:
    """The triangulated input and its decimated levels with their reports."""
    with operation(progress) as stages:
        stages.stage(0.0, 0.9)  # then the meshes of the levels
        options = _decimation_options(
            max_error, boundary, feature_angle, max_normal_deviation, min_aspect_ratio, method, random_samples
        )
        source, triangulated = _as_triangles(mesh)
        counts = []
        for target in targets:
            if target is None:
                if max_error is None:
                    raise ValueError("decimate needs target_faces, max_error or both")
                counts.append(0)
            else:
                counts.append(_face_target(source, target, options["lock_boundary"]))
        minimum, raw = _core.processing.decimate_levels(source._he, counts, **options, parallel=bool(parallel))
        stages.stage(0.9, 1.0)
        meshes, reports = [], []
        for count, (points, triangles, source_vertex, reached) in zip(counts, raw):
            out = _checks.processing.decimation(
                Mesh._from_triangles(points, triangles), source, source_vertex, moves=method == "quadric"
            )
            reports.append(
                DecimateReport(
                    n_faces_before=source.n_faces,
                    n_faces_after=out.n_faces,
                    target_faces=count or None,
                    minimum_faces=int(minimum),
                    reached_target=bool(reached),
                    source_vertex=source_vertex,
                    distance=_Deferred(_measured, source, out, measure),
                    triangulated=triangulated,
                    counts=_Deferred(_topology_counts, source, out),
                )
            )
            meshes.append(out)
        if method == "quadric":
            _checks.processing.quadric_collapses(source, options)
        return source, meshes, reports


@mesh_arguments("mesh")
def quadric_collapse_trace(
    mesh: Mesh,
    count: int,
    *,
    boundary: str = "lock",
    max_normal_deviation: Optional[float] = 90.0,
    feature_angle: Optional[float] = None,
) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The first ``count`` collapses :func:`decimate` (``method="quadric"``) makes on a triangle
    mesh: ``(pairs, costs, positions)`` with pairs (k, 2) of input vertex indices (kept, removed),
    costs (k,) their quadric errors (area x length^2) and positions (k, 3) where the kept vertex
    went. For checking the decimator against :func:`shapekit.reference.processing.quadric_collapses`."""
    options = _decimation_options(None, boundary, feature_angle, max_normal_deviation, None, "quadric", 8)
    if not mesh.is_triangle_mesh:
        raise ValueError("quadric_collapse_trace needs a triangle mesh (shapekit.repair.triangulate first)")
    return _core.processing.quadric_collapse_trace(
        mesh._he, int(count), -1.0, options["lock_boundary"], options["feature_angle"], options["max_normal_deviation"]
    )


def quadric_trace_differences(
    trace: Tuple[np.ndarray, np.ndarray, np.ndarray], ref: Dict[str, np.ndarray], cost_atol: float = 1e-300
) -> List[str]:
    """What differs between a :func:`quadric_collapse_trace` and the reference replaying it: each
    collapse's cost and position, and whether each was the cheapest legal one (to 1e-6, the heap's
    float keys; costs below ``cost_atol`` count as equal)."""
    return _checks.processing.quadric_trace_differences(trace, ref, cost_atol)
