"""Mesh processing: decimation, levels of detail, smoothing, remeshing, hole filling, Hausdorff distance.

Every operation takes a :class:`~shapekit.Mesh` (the half-edge mesh as it stands, copies made by
a split included) and returns ``(new_mesh, report)``; each report carries the
:class:`HausdorffDistance` between input and result (``measure=False`` skips it). Decimation
(Garland-Heckbert quadrics: our own edge collapses with optimal placement by default, OpenMesh's
Decimater on request) and smoothing (Laplacian and Taubin,
uniform or cotangent weights) run in the C++ core with the GIL released; isotropic remeshing and
hole filling run CGAL's Polygon Mesh Processing in the ``shapekit._cgal`` module, which is
GPL-3.0-or-later and imported only when those two functions are called. Distances are in the
mesh's units of length. In checked mode (:func:`shapekit.checked`) smoothing and Hausdorff
distances are compared with :mod:`shapekit.reference.processing`, decimation's topology with
:mod:`shapekit.reference.topology`, and the quadric decimator's first collapses with the
brute-force quadric reference.
"""

from __future__ import annotations

import contextvars
import math
from dataclasses import dataclass, field
from types import ModuleType
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, cast

import numpy as np

from . import _checks, _core
from ._args import memory_limit, whole_number
from ._faces import fan_triangles
from ._optional import cgal
from ._progress import operation
from ._types import DecimationMethod, ProgressCallback, SmoothingWeights
from .checked import checked
from .mesh import Mesh, mesh_arguments
from .rays import RayScene
from .repair import triangulate

__all__ = [
    "DecimateReport",
    "HausdorffDistance",
    "HoleFillReport",
    "LodChain",
    "LodLevel",
    "RemeshReport",
    "SmoothReport",
    "decimate",
    "fill_holes",
    "hausdorff",
    "lod_chain",
    "quadric_collapse_trace",
    "quadric_trace_differences",
    "remesh_isotropic",
    "sample_surface",
    "select_lod",
    "smooth_laplacian",
    "smooth_taubin",
]

_DEFAULT_SAMPLES = 20000


# ---------------------------------------------------------------------- Hausdorff distance
@dataclass(frozen=True)
class HausdorffDistance:
    """Distances between surfaces A and B in units of length. ``forward_*``: from points of A
    to B, ``backward_*``: from points of B to A; ``max`` = max(forward_max, backward_max) is the
    symmetric Hausdorff distance, ``mean`` the average of the two mean distances. Each side is
    measured at the mesh's vertices plus ``n_samples`` points spread uniformly by area (the means
    use the area samples only), so ``max`` is a lower bound that tightens with more samples."""

    forward_max: float
    forward_mean: float
    backward_max: float
    backward_mean: float
    n_samples: int

    @property
    def max(self) -> float:
        return max(self.forward_max, self.backward_max)

    @property
    def mean(self) -> float:
        return 0.5 * (self.forward_mean + self.backward_mean)

    def __str__(self) -> str:
        return (
            f"Hausdorff {self.max:.6g} (A->B max {self.forward_max:.6g} mean {self.forward_mean:.6g}; "
            f"B->A max {self.backward_max:.6g} mean {self.backward_mean:.6g})"
        )


def _triangles(mesh: Mesh) -> np.ndarray:
    """(t, 3) fan triangles of the mesh's faces (the faces themselves for a triangle mesh)."""
    return fan_triangles(mesh.face_offsets, mesh.face_indices)[0]


@mesh_arguments("mesh")
def sample_surface(mesh: Mesh, n: int, seed: int = 0) -> np.ndarray:
    """(n, 3) float64 points spread uniformly by area over the mesh's faces (fan-triangulated):
    the points :func:`shapekit.pointcloud.sample_mesh` draws (``method="uniform"``, the same
    ``seed``), as a bare array. Here ``n = 0`` and a mesh without faces give an empty array, a
    mesh of zero area its first vertex ``n`` times."""
    if n < 0:
        raise ValueError(f"the number of samples must be >= 0, got {n}")
    if n == 0 or mesh.n_faces == 0:
        return np.empty((0, 3))
    return _sample_triangles(mesh, n, np.random.default_rng(seed))[0]


def _frame(*meshes: Mesh) -> Tuple[np.ndarray, float]:
    """(centre, unit) of the meshes' common box, as RayScene's own frame: the box's middle and
    the power of two at or above its largest half-extent, so that ``(v - centre) / unit`` lies in
    [-1, 1]^3. Differences taken there keep their digits at any offset (a unit mesh at 1e15 has
    coordinates 0.125 apart) and areas stay normal numbers at any size."""
    v = np.concatenate([m.vertices for m in meshes])
    v = v[np.all(np.isfinite(v), axis=1)]
    if len(v) == 0:
        return np.zeros(3), 1.0
    lo, hi = v.min(axis=0), v.max(axis=0)
    half = float(np.max(0.5 * hi - 0.5 * lo))
    unit = math.ldexp(1.0, math.frexp(half)[1]) if 0 < half < math.inf else 1.0
    return 0.5 * lo + 0.5 * hi, unit


def _in_frame(mesh: Mesh, centre: np.ndarray, unit: float) -> Mesh:
    """The mesh with vertices ``(v - centre) / unit`` (see :func:`_frame`), faces shared."""
    return Mesh._from_arrays((mesh.vertices - centre) / unit, mesh.face_offsets, mesh.face_indices)


def _sample_triangles(mesh: Mesh, n: int, rng: np.random.Generator) -> Tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """``n`` points uniform by area on the mesh's fan triangles: (n, 3) points, (n, 3) unit normals
    of their triangles, (n,) faces they lie on, and the total area. A mesh of zero area gives
    its first vertex n times (and area 0). Drawn in the mesh's frame (:func:`_frame`): far from
    the origin only the final world coordinates round."""
    tri, face = fan_triangles(mesh.face_offsets, mesh.face_indices)
    centre, unit = _frame(mesh)
    v = (mesh.vertices - centre) / unit
    a, b, c = v[tri[:, 0]], v[tri[:, 1]], v[tri[:, 2]]
    cross = np.cross(b - a, c - a)
    area2 = np.linalg.norm(cross, axis=1)
    total = float(area2.sum())
    if not total > 0:
        return (
            np.repeat(mesh.vertices[tri[:1, 0]], n, axis=0),
            np.repeat(cross[:1], n, axis=0),
            np.zeros(n, np.int64),
            0.0,
        )
    pick = np.searchsorted(np.cumsum(area2), rng.random(n) * total, side="right").clip(0, len(tri) - 1)
    # Uniform in a triangle: sqrt(r1) folds the unit square onto it (Osada et al. 2002).
    r1, r2 = np.sqrt(rng.random(n))[:, None], rng.random(n)[:, None]
    points = (1 - r1) * a[pick] + r1 * (1 - r2) * b[pick] + r1 * r2 * c[pick]
    normals = cross[pick] / np.where(area2[pick] > 0, area2[pick], 1)[:, None]
    return centre + unit * points, normals, face[pick], 0.5 * total * unit * unit


def _distances_to(points: np.ndarray, target: Mesh) -> np.ndarray:
    # Checked here against brute force on a smaller budget than RayScene's own check.
    with checked(False):
        result = RayScene(target).closest_point(points).distance
    return _checks.processing.distances(result, points, target)


def _one_sided(a: Mesh, b: Mesh, samples: int, seed: int) -> Tuple[float, float]:
    area_points = sample_surface(a, samples, seed)
    d = _distances_to(np.concatenate([a.vertices, area_points]), b)
    if len(d) == 0:
        return 0.0, 0.0
    mean = float(d[len(a.vertices) :].mean()) if samples else float(d.mean())
    return float(d.max()), mean


@mesh_arguments("a", "b")
def hausdorff(a: Mesh, b: Mesh, samples: int = _DEFAULT_SAMPLES, seed: int = 0) -> HausdorffDistance:
    """Symmetric and one-sided Hausdorff and mean distances between two meshes (see
    :class:`HausdorffDistance`): every vertex of each mesh plus ``samples`` area-uniform points
    per side are projected onto the other mesh with Embree closest-point queries
    (:meth:`shapekit.RayScene.closest_point`, all cores). Samples and distances are taken in the
    two meshes' common frame (centred, scaled by a power of two), so the measure holds its
    digits at any offset and size. O((V + samples) log F)."""
    if a.n_faces == 0 or b.n_faces == 0:
        raise ValueError(f"hausdorff needs two meshes with faces, got {a.n_faces} and {b.n_faces} faces")
    centre, unit = _frame(a, b)
    a, b = _in_frame(a, centre, unit), _in_frame(b, centre, unit)
    fmax, fmean = _one_sided(a, b, samples, seed)
    bmax, bmean = _one_sided(b, a, samples, seed + 1)
    return HausdorffDistance(unit * fmax, unit * fmean, unit * bmax, unit * bmean, samples)


def _measured(a: Mesh, b: Mesh, measure: Any) -> Optional[HausdorffDistance]:
    if measure is False or measure is None:
        return None
    return hausdorff(a, b, _DEFAULT_SAMPLES if measure is True else int(measure))


class _Deferred:
    """A report value, ``function(*args)``, computed on the first get() in the context (checked
    mode) of its creation and then kept; pickled as the computed value."""

    __slots__ = ("_args", "_context", "_function", "_value")

    def __init__(self, function: Any, *args: Any):
        self._function, self._args, self._context, self._value = function, args, contextvars.copy_context(), None

    def get(self) -> Any:
        if self._args is not None:
            self._value = self._context.run(self._function, *self._args)
            self._function = self._args = self._context = None  # type: ignore[assignment]
        return self._value

    def __reduce__(self) -> Tuple[Callable[[Any], Any], Tuple[Any]]:
        return (_identity, (self.get(),))


def _identity(value: Any) -> Any:
    return value


def _value(item: Any) -> Any:
    """A report field's value: a _Deferred computed now, anything else (a pickled value) as is."""
    return item.get() if isinstance(item, _Deferred) else item


# ---------------------------------------------------------------------- decimation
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


def _as_triangles(mesh: Mesh) -> Tuple[Mesh, bool]:
    if mesh.is_triangle_mesh:
        return mesh, False
    return triangulate(mesh)[0], True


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
    rising by rounds, down to 4x the target plus the borders, then again with neighbouring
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


# ---------------------------------------------------------------------- levels of detail
@dataclass(frozen=True)
class LodLevel:
    """One level of a :class:`LodChain`: its mesh, face count and ``error``, the symmetric
    Hausdorff distance to the chain's full-resolution mesh in units of length (0 for level 0);
    ``hausdorff`` holds the one-sided and mean distances too."""

    mesh: Mesh
    n_faces: int
    error: float
    hausdorff: Optional[HausdorffDistance]


@dataclass(frozen=True)
class LodChain:
    """Levels of detail from fine (level 0, the input) to coarse, with the object's bounding
    ``center`` and ``radius`` (half the bounding-box diagonal). :meth:`select` picks a level."""

    levels: Tuple[LodLevel, ...]
    center: np.ndarray
    radius: float

    def __len__(self) -> int:
        return len(self.levels)

    def __getitem__(self, i: int) -> LodLevel:
        return self.levels[i]

    @property
    def face_counts(self) -> List[int]:
        return [level.n_faces for level in self.levels]

    @property
    def errors(self) -> List[float]:
        return [level.error for level in self.levels]

    def select(
        self,
        camera: Any = None,
        *,
        distance: Optional[float] = None,
        screen_size: Optional[float] = None,
        pixel_error: float = 1.0,
    ) -> int:
        """Index of the coarsest level whose error projects to at most ``pixel_error`` pixels;
        see :func:`select_lod`."""
        return select_lod(self, camera, distance=distance, screen_size=screen_size, pixel_error=pixel_error)


@mesh_arguments("mesh")
def lod_chain(
    mesh: Mesh,
    levels: Sequence[Any] = (0.5, 0.25, 0.125, 0.0625),
    *,
    boundary: str = "lock",
    feature_angle: Optional[float] = None,
    max_normal_deviation: Optional[float] = 90.0,
    method: DecimationMethod = "quadric",
    parallel: bool = True,
    measure: Any = True,
    progress: Optional[ProgressCallback] = None,
) -> LodChain:
    """A chain of levels of detail from one decimation pass (each level continues from the one
    before, quadrics carried on, so the chain costs one decimation). ``levels``: face counts
    (ints) or ratios of the input's faces (floats in (0, 1], made reachable), decreasing; level 0
    of the result is the input itself (triangulated if it has polygons). Every level reports its Hausdorff distance to the input
    (``measure=False``: errors are NaN and selection is impossible). Options as :func:`decimate`
    (``parallel`` applies when the first level is at most 1/8 of the input's faces). ``progress``:
    a callable taking the fraction done (the decimation, then the levels' distances), as for
    :func:`decimate`; a cancelled call returns nothing."""
    if len(levels) == 0:
        raise ValueError("lod_chain needs at least one level")
    with operation(progress) as stages:
        stages.stage(0.0, 0.8 if measure else 1.0)
        source, meshes, reports = _decimate_levels(
            mesh, list(levels), None, boundary, feature_angle, max_normal_deviation, None, method, 8, measure, parallel
        )
        out = [LodLevel(source, source.n_faces, 0.0, None)]
        for i, (m, r) in enumerate(zip(meshes, reports)):
            stages.stage(0.8 + 0.2 * i / len(meshes), 0.8 + 0.2 * (i + 1) / len(meshes))
            out.append(LodLevel(m, m.n_faces, r.hausdorff.max if r.hausdorff else math.nan, r.hausdorff))
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    return LodChain(tuple(out), 0.5 * (lo + hi), float(0.5 * np.linalg.norm(hi - lo)))


def _pixels_per_unit(chain: LodChain, camera: Any, distance: Optional[float], screen_size: Optional[float]) -> float:
    if screen_size is not None:
        if not screen_size > 0:
            raise ValueError(f"screen_size must be positive (pixels), got {screen_size}")
        return float(screen_size) / (2.0 * chain.radius) if chain.radius > 0 else math.inf
    if camera is None:
        raise ValueError("select_lod needs a camera (with or without distance) or a screen_size")
    if camera.orthographic:
        return cast(float, camera.height / camera.ortho_height)
    if distance is None:
        # The object's centre in camera space: its depth along the view direction sets the scale.
        distance = float(np.dot(chain.center - camera.position, camera.forward))
    if not distance > 0:
        return math.inf  # at or behind the eye: the finest level
    return cast(float, camera.height / (2.0 * distance * math.tan(0.5 * camera.fov_y)))


def select_lod(
    chain: LodChain,
    camera: Any = None,
    *,
    distance: Optional[float] = None,
    screen_size: Optional[float] = None,
    pixel_error: float = 1.0,
) -> int:
    """Index of the coarsest level of ``chain`` whose error, projected to the screen, is at most
    ``pixel_error`` pixels. The scale comes from a :class:`shapekit.Camera` (perspective: image
    height / (2 d tan(fov_y / 2)) pixels per unit at the depth d of the chain's centre, or at
    ``distance`` when given; orthographic: height / ortho_height), or from ``screen_size``, the
    object's projected diameter in pixels (no camera needed)."""
    if not pixel_error > 0:
        raise ValueError(f"pixel_error must be positive, got {pixel_error}")
    scale = _pixels_per_unit(chain, camera, distance, screen_size)
    chosen = 0
    for i, level in enumerate(chain.levels):
        if math.isnan(level.error):
            raise ValueError("the chain was built with measure=False: its levels have no error to select by")
        if level.error * scale <= pixel_error:
            chosen = i
    return chosen


# ---------------------------------------------------------------------- smoothing
@dataclass(frozen=True)
class SmoothReport:
    """What smoothing did: ``iterations``, ``lam`` and ``mu`` (0 for Laplacian), the weights,
    the signed volume before and after (None unless closed) and the Hausdorff distance to the
    input; the volumes and the distance are measured when first read."""

    method: str
    iterations: int
    lam: float
    mu: float
    weights: str
    volumes: Any = field(default=None, repr=False, compare=False)  # a _Deferred of (before, after)
    distance: Any = field(default=None, repr=False, compare=False)  # a _Deferred or a HausdorffDistance

    @property
    def volume_before(self) -> Optional[float]:
        """The input's signed volume (None unless it is closed), measured on first read."""
        return cast(Optional[float], _value(self.volumes)[0])

    @property
    def volume_after(self) -> Optional[float]:
        """The result's signed volume (None unless it is closed), measured on first read."""
        return cast(Optional[float], _value(self.volumes)[1])

    @property
    def hausdorff(self) -> Optional[HausdorffDistance]:
        """The :class:`HausdorffDistance` between input and result (None with ``measure=False``),
        measured on first read in the checked mode current when smoothing ran."""
        return cast(Optional[HausdorffDistance], _value(self.distance))

    def __str__(self) -> str:
        vol = (
            f", volume {self.volume_before:.6g} -> {self.volume_after:.6g}"
            if self.volume_before is not None and self.volume_after is not None
            else ""
        )
        error = f"; {self.hausdorff}" if self.hausdorff else ""
        return f"{self.method} smoothing ({self.iterations} iterations, {self.weights} weights){vol}{error}"


def _smooth(
    mesh: Mesh,
    method: str,
    iterations: int,
    lam: float,
    mu: float,
    weights: str,
    fix_boundary: bool,
    measure: Any,
    progress: Optional[ProgressCallback],
) -> Tuple[Mesh, SmoothReport]:
    if weights not in ("uniform", "cotangent"):
        raise ValueError(f"weights must be 'uniform' or 'cotangent', got {weights!r}")
    if weights == "cotangent" and not mesh.is_triangle_mesh:
        raise ValueError("cotangent weights need a triangle mesh (shapekit.repair.triangulate first)")
    iterations = whole_number(iterations, "iterations")
    with operation(progress):
        points = _core.processing.smooth(mesh._he, iterations, float(lam), float(mu), weights, bool(fix_boundary))
    points = _checks.processing.smooth(points, mesh, method, iterations, lam, mu, weights, fix_boundary)
    # The connectivity arrays are read-only, so the smoothed copy shares them.
    out = Mesh._from_arrays(
        points,
        mesh.face_offsets,
        mesh.face_indices,
        {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in mesh.attributes.items()},
    )
    return out, SmoothReport(
        method,
        int(iterations),
        float(lam),
        float(mu),
        weights,
        _Deferred(_volumes, mesh, out),
        _Deferred(_measured, mesh, out, measure),
    )


def _volumes(before: Mesh, after: Mesh) -> Tuple[Optional[float], Optional[float]]:
    """The signed volumes of a mesh and its smoothed copy, (None, None) unless closed: smoothing
    moves vertices only, so both are closed or neither (counted on the input's half-edge
    structure, which smoothing built)."""
    if len(before.face_indices) != 2 * before.n_edges:
        return None, None
    return _signed_volume(before), _signed_volume(after)


def _signed_volume(mesh: Mesh) -> float:
    """The signed volume of a closed mesh: the divergence theorem over fan triangles, O(F),
    without a full topology report."""
    return _core.mesh.surface_measures(mesh.vertices, mesh.face_offsets, mesh.face_indices)[1]


@mesh_arguments("mesh")
def smooth_laplacian(
    mesh: Mesh,
    iterations: int = 10,
    lam: float = 0.5,
    *,
    weights: SmoothingWeights = "uniform",
    fix_boundary: bool = True,
    measure: Any = True,
    progress: Optional[ProgressCallback] = None,
) -> Tuple[Mesh, SmoothReport]:
    """Laplacian smoothing: ``iterations`` Jacobi steps moving each vertex ``lam`` of the way to
    the weighted average of its neighbours (``weights="uniform"`` or ``"cotangent"``, the latter
    recomputed each step, triangles only), boundary vertices fixed unless ``fix_boundary=False``.
    Shrinks closed shapes; see :func:`smooth_taubin`. Connectivity is kept; O(iterations * E) on
    all cores. ``progress``: a callback taking the fraction done, as for :func:`decimate`."""
    return _smooth(mesh, "laplacian", iterations, lam, 0.0, weights, fix_boundary, measure, progress)


@mesh_arguments("mesh")
def smooth_taubin(
    mesh: Mesh,
    iterations: int = 10,
    lam: float = 0.5,
    mu: float = -0.53,
    *,
    weights: SmoothingWeights = "uniform",
    fix_boundary: bool = True,
    measure: Any = True,
    progress: Optional[ProgressCallback] = None,
) -> Tuple[Mesh, SmoothReport]:
    """Taubin's lambda/mu smoothing: each iteration a shrinking Laplacian step (``lam`` > 0) then
    an inflating one (``mu`` < -``lam``), a low-pass filter that keeps the volume far better than
    Laplacian smoothing. Weights, boundary, progress and cost as :func:`smooth_laplacian`."""
    if not (lam > 0 and mu < -lam):
        raise ValueError(f"Taubin smoothing needs lam > 0 and mu < -lam, got lam={lam}, mu={mu}")
    return _smooth(mesh, "taubin", iterations, lam, mu, weights, fix_boundary, measure, progress)


# ---------------------------------------------------------------------- CGAL: remeshing, holes (GPL)
def _cgal(operation: str) -> ModuleType:
    """The remeshing bindings of shapekit._cgal, or CGALUnavailableError naming ``operation``."""
    remeshing: ModuleType = cgal(f"shapekit.processing.{operation}").remeshing
    return remeshing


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
