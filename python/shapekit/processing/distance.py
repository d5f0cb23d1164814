"""Hausdorff and mean distances between meshes, and area-uniform surface samples."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional, Tuple

import numpy as np

from .. import _checks
from .._faces import fan_triangles
from ..checked import checked
from ..mesh import Mesh, mesh_arguments
from ..rays import RayScene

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
