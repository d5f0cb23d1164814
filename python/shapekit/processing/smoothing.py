"""Laplacian and Taubin smoothing (uniform or cotangent weights) in the C++ core."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional, Tuple, cast

import numpy as np

from .. import _checks, _core
from .._args import whole_number
from .._progress import operation
from .._types import ProgressCallback, SmoothingWeights
from ..mesh import Mesh, mesh_arguments
from .common import _Deferred, _value
from .distance import HausdorffDistance, _measured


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
