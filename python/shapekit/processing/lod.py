"""Levels of detail: a chain from one decimation pass, and the level a camera or screen size needs."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, List, Optional, Sequence, Tuple, cast

import numpy as np

from .._progress import operation
from .._types import DecimationMethod, ProgressCallback
from ..mesh import Mesh, mesh_arguments
from .decimation import _decimate_levels
from .distance import HausdorffDistance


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
