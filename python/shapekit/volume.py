# Past 800 lines for a reason: one class, Volume, and the functions that construct it; each
# method hands its grid to the C++ core (cpp/src/volume.cpp).
"""Sparse volumes and level sets on OpenVDB: :class:`Volume`.

A :class:`Volume` is an OpenVDB grid (a shallow B+tree of 8³ leaf blocks: memory goes only
where voxels are active, the seeds' octree argument, measured by :meth:`Volume.memory`) of
``dtype`` ``"float"`` (signed distance level sets, fog/density), ``"bool"`` (occupancy) or
``"uint8"`` (opacity or coverage, 0 transparent to 255 opaque).
Voxel ``(i, j, k)`` has its centre at world point ``origin + voxel_size * (i, j, k)``.

Dense arrays are **x-major**: ``dense[i, j, k]`` (numpy C order, shape ``(nx, ny, nz)``) is the
voxel at ``origin + voxel_size * (i, j, k)``; :meth:`Volume.to_dense` returns the array with
the world position of ``dense[0, 0, 0]``.

Level sets (``grid_class == "level_set"``) hold signed distances in world units, negative
inside, inside a narrow band of ``half_width`` voxels; the background is
``half_width * voxel_size`` outside and its negative inside.

Conversions: :func:`mesh_to_level_set` (closed meshes; :func:`mesh_to_dense_sdf` exact on every voxel of a box), :func:`mesh_to_unsigned_distance`
(any mesh), :func:`mesh_to_surface_voxels` (the voxels the surface passes through, as an index
array), :func:`mesh_to_occupancy` and :func:`mesh_to_coverage` (solid voxelization),
:func:`points_to_level_set` (spheres around points), :func:`from_function` (a
vectorized numpy ``f(x, y, z)``, evaluated in blocks in Python, see :mod:`shapekit.implicit`),
:meth:`Volume.from_dense`, :func:`load` (.vdb), and back with :meth:`Volume.to_mesh`,
:meth:`Volume.marching_cubes` and :func:`marching_cubes` (classic Lorensen-Cline, sparse and
dense), :meth:`Volume.to_dense` and :meth:`Volume.save`. Level-set operations: ``|``, ``&``, ``-``
(CSG), :meth:`Volume.offset`, :meth:`Volume.smoothed`, :meth:`Volume.renormalized`,
:meth:`Volume.normals`, :meth:`Volume.closest_surface_point`, :meth:`Volume.contains`,
:meth:`Volume.intersect_rays`, :meth:`Volume.morph` and :meth:`Volume.morphs`. C++ work is threaded (TBB) with the GIL released.

Accuracy of :func:`mesh_to_level_set` (measured against brute force): exact to float32 on
every band voxel by default (bunny at 48 voxels: worst 1.4e-7 voxel); with
``method="openvdb"`` exact in most voxels next to the surface and swept beyond by OpenVDB
(sphere: within 0.16 voxel; bunny at 48 voxels: 99 % within 0.19 voxel, worst 0.34).

Checked mode compares :meth:`Volume.sample` with numpy trilinear interpolation of the dense
array (volumes up to 16M voxels) and :func:`mesh_to_level_set` with the brute-force signed
distance at up to 500 active voxels (meshes up to 20k triangles).
"""

from __future__ import annotations

import math
from typing import Any, Callable, Dict, Iterator, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from . import _checks, _core
from ._args import memory_limit, whole_number
from ._faces import fan_triangles
from ._files import os_path
from ._progress import operation
from ._types import PathLike, ProgressCallback
from .mesh import Mesh, MeshLike, as_mesh

__all__ = [
    "LevelSetHits",
    "Volume",
    "from_function",
    "grid_names",
    "load",
    "marching_cubes",
    "mesh_to_coverage",
    "mesh_to_dense_sdf",
    "mesh_to_level_set",
    "mesh_to_occupancy",
    "mesh_to_surface_voxels",
    "mesh_to_unsigned_distance",
    "points_to_level_set",
    "sphere",
]

_MORPH_SETTLED = 40.0  # advection time units: e^-40 of a voxel
_DTYPES = ("float", "bool", "uint8")


def _voxel_size(voxel_size: Any) -> float:
    try:
        v = float(voxel_size)
    except (TypeError, ValueError):
        raise ValueError(f"voxel_size must be a number, got {voxel_size!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"voxel_size must be finite and > 0, got {voxel_size!r}")
    return v


# OpenVDB indexes voxels with int32 coordinates (the C++ side leaves this much of the range).
_INDEX_LIMIT = 2.0**31 - 2.0**16
# Bytes a narrow-band voxel costs in an OpenVDB tree at the default 3-voxel half width, peak
# during construction included: measured ~16-28 on spheres and the bunny (leaves of 8^3
# voxels, partly filled by a thin band), rounded up.
_BYTES_PER_BAND_VOXEL = 32


def _gib(n_bytes: float) -> str:
    return f"{n_bytes / 2**30:.3g} GiB"


def _check_output_size(operation: str, voxels: float, bytes_per_voxel: float, max_memory: Any) -> None:
    """MemoryError before building a grid of about ``voxels`` voxels that would not fit in
    ``max_memory`` bytes (None: half the physical memory), stating the estimate and the limit."""
    limit = memory_limit(max_memory)
    estimate = float(voxels) * bytes_per_voxel
    if estimate > limit:
        raise MemoryError(
            f"{operation}: the result would take about {_gib(estimate)} ({voxels:.3g} voxels), "
            f"beyond the limit of {_gib(limit)}; use a larger voxel_size or pass a larger max_memory"
        )


def _check_index_range(operation: str, lo: Any, hi: Any, voxel_size: float, band_voxels: float) -> None:
    """ValueError when the world box lo..hi, grown by ``band_voxels``, has voxel indices beyond
    OpenVDB's int32 coordinates (which would wrap around silently)."""
    worst = float(np.max(np.abs(np.concatenate([np.asarray(lo, float), np.asarray(hi, float)])))) / voxel_size
    worst += band_voxels + 2
    if not worst <= _INDEX_LIMIT:
        raise ValueError(
            f"{operation}: voxel index {worst:.6g} is beyond +-{_INDEX_LIMIT:.10g}, the range of "
            f"OpenVDB's 32-bit coordinates, at voxel_size {voxel_size:g}; use a larger voxel size or "
            "move the input nearer the origin"
        )


def _check_band(
    operation: str,
    points: np.ndarray,
    offsets: np.ndarray,
    indices: np.ndarray,
    voxel_size: float,
    band_voxels: float,
    max_memory: Any,
    bytes_per_voxel: float = _BYTES_PER_BAND_VOXEL,
) -> None:
    """The index range and the memory of a narrow band of ``band_voxels`` each side of a mesh:
    about area / voxel_size^2 x (2 band + 1) voxels, capped by the voxels of the grown box."""
    if len(points) == 0:
        return
    lo, hi = points.min(axis=0), points.max(axis=0)
    _check_index_range(operation, lo, hi, voxel_size, band_voxels)
    box = float(np.prod((hi - lo) / voxel_size + 2 * band_voxels + 2))
    if box * bytes_per_voxel <= memory_limit(max_memory):
        return  # the box bounds the band: the (slower) area estimate is not needed
    triangles, _ = fan_triangles(offsets, indices)
    a, b, c = (points[triangles[:, k]] for k in range(3))
    area = 0.5 * float(np.linalg.norm(np.cross(b - a, c - a), axis=1).sum())
    band = area / voxel_size**2 * (2 * band_voxels + 1)
    _check_output_size(operation, min(band, box), bytes_per_voxel, max_memory)


def _origin(origin: Any) -> Tuple[float, float, float]:
    o = np.asarray(origin, dtype=float).reshape(-1)
    if o.shape != (3,) or not np.all(np.isfinite(o)):
        raise ValueError(f"origin must be 3 finite numbers, got {origin!r}")
    return float(o[0]), float(o[1]), float(o[2])


class LevelSetHits(NamedTuple):
    """First zero crossings of N rays: ``t`` (N,) in units of the direction's length (inf on a
    miss), ``point`` (N, 3) and unit outward ``normal`` (N, 3), NaN on a miss."""

    t: np.ndarray
    point: np.ndarray
    normal: np.ndarray


class Volume:
    """A sparse grid (OpenVDB) of float, bool or uint8 voxels. Build one with :meth:`from_dense`,
    :func:`mesh_to_level_set`, :func:`mesh_to_unsigned_distance`, :func:`mesh_to_occupancy`,
    :func:`mesh_to_coverage` or :func:`from_function`; ``Volume(voxel_size, ...)`` is an empty
    grid (every voxel inactive at ``background``)."""

    def __init__(
        self,
        voxel_size: float = 1.0,
        background: float = 0.0,
        origin: Sequence[float] = (0, 0, 0),
        grid_class: str = "unknown",
        *,
        dtype: str = "float",
        _grid: Optional[_core.volume.Volume] = None,
    ) -> None:
        if _grid is None:
            background = float(background)
            if math.isnan(background):
                raise ValueError("background must not be NaN")
            if dtype not in _DTYPES:
                raise ValueError(f"dtype must be 'float', 'bool' or 'uint8', got {dtype!r}")
            _grid = _core.volume.Volume(_voxel_size(voxel_size), _origin(origin), background, grid_class, dtype)
        self._grid = _grid

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_dense(
        cls,
        array: Any,
        voxel_size: float = 1.0,
        origin: Sequence[float] = (0, 0, 0),
        background: float = 0.0,
        *,
        tolerance: float = 0.0,
        grid_class: str = "unknown",
        dtype: str = "float",
    ) -> "Volume":
        """A volume from an x-major dense array: ``array[i, j, k]`` becomes the voxel at world
        ``origin + voxel_size * (i, j, k)``. Values within ``tolerance`` of ``background``
        stay inactive (only the rest is stored). ``grid_class="level_set"`` treats the values as
        signed distances: values with ``|v| >= |background|`` become inactive and the inside is
        flood-filled with ``-|background|``. ``dtype="bool"`` stores occupancy (nonzero is
        true), ``dtype="uint8"`` integers 0..255 (others raise ValueError naming the first).
        Non-finite values raise ValueError."""
        a = np.asarray(array)
        if a.ndim != 3:
            raise ValueError(f"a dense volume must be a 3-D array, got shape {a.shape}")
        if a.dtype.kind not in "fiub":
            raise ValueError(f"a dense volume must hold numbers, got dtype {a.dtype}")
        if dtype != "float":
            if dtype not in _DTYPES:
                raise ValueError(f"dtype must be 'float', 'bool' or 'uint8', got {dtype!r}")
            if dtype == "uint8":
                bad = (
                    ~np.isfinite(a) | (a < 0) | (a > 255) | (a != np.round(a))
                    if a.dtype.kind == "f"
                    else (a < 0) | (a > 255)
                )
                if np.any(bad):
                    i = tuple(int(x) for x in np.argwhere(bad)[0])
                    raise ValueError(f"a uint8 volume holds integers 0..255; the array has {a[i]!r} at {i}")
            elif a.dtype.kind == "f" and not np.all(np.isfinite(a)):
                i = tuple(int(x) for x in np.argwhere(~np.isfinite(a))[0])
                raise ValueError(f"the dense array holds a non-finite value at {i}")
            vol = cls(voxel_size, background, origin, grid_class, dtype=dtype)
            if a.size:
                vol._grid.insert_dense_bytes(
                    np.ascontiguousarray(a != 0 if dtype == "bool" else a, dtype=np.uint8), (0, 0, 0)
                )
            return vol
        a = np.ascontiguousarray(a, dtype=np.float32)
        if not np.all(np.isfinite(a)):
            bad = tuple(int(i) for i in np.argwhere(~np.isfinite(a))[0])
            raise ValueError(f"the dense array holds a non-finite value at {bad}")
        if grid_class == "level_set" and not float(background) > 0:
            raise ValueError("a level set's background must be > 0 (the narrow band's half width in world units)")
        vol = cls(voxel_size, background, origin, grid_class)
        if a.size:
            vol._grid.insert_dense(a, (0, 0, 0), float(tolerance))
        if grid_class == "level_set":
            vol._grid.finalize_level_set()
        return vol

    def copy(self) -> "Volume":
        """A deep copy."""
        return Volume(_grid=self._grid.copy())

    # ------------------------------------------------------------------ properties
    @property
    def voxel_size(self) -> float:
        """Edge length of a voxel in world units."""
        return self._grid.voxel_size

    @property
    def origin(self) -> np.ndarray:
        """World centre of voxel (0, 0, 0)."""
        return np.array(self._grid.origin)

    @property
    def background(self) -> float:
        """The value of every inactive voxel (outside, for a level set)."""
        return self._grid.background

    @property
    def dtype(self) -> str:
        """Voxel type: ``"float"``, ``"bool"`` or ``"uint8"``."""
        return self._grid.dtype

    def astype(self, dtype: str) -> "Volume":
        """A copy with the same voxels as another type: float from bool (0, 1) or uint8 (0..255,
        unscaled); bool from the others (nonzero is true); uint8 from float (rounded, clamped to
        0..255). The active voxels and tiles stay the same (threaded, leaf by leaf)."""
        if dtype not in _DTYPES:
            raise ValueError(f"dtype must be 'float', 'bool' or 'uint8', got {dtype!r}")
        return Volume(_grid=self._grid.converted(dtype))

    @property
    def grid_class(self) -> str:
        """``"level_set"``, ``"fog"`` or ``"unknown"``."""
        return self._grid.grid_class

    @property
    def active_voxel_count(self) -> int:
        return self._grid.active_voxel_count

    @property
    def index_bbox(self) -> Optional[np.ndarray]:
        """int64 (2, 3): inclusive min and max voxel index of the active voxels, None when empty."""
        b = self._grid.index_bbox()
        return None if b is None else np.array(b, dtype=np.int64).reshape(2, 3)

    @property
    def world_bbox(self) -> Optional[np.ndarray]:
        """float64 (2, 3): world bounds of the active voxels' cubes (centres +- voxel_size / 2)."""
        b = self.index_bbox
        if b is None:
            return None
        return np.asarray(self.origin + self.voxel_size * (b + np.array([[-0.5], [0.5]])))

    def memory(self) -> Dict[str, float]:
        """Bytes used by the sparse tree and by a dense array of the voxel type (float32, or one
        byte for bool and uint8) over the active bbox, their ratio, and the active voxel and 8³
        leaf counts. The tree has a fixed cost: each of its
        top nodes (4096³ voxels each, split at the origin) takes ~0.3 MB, so a small volume around
        the origin is larger than its dense array; a narrow band wins from ~100³ voxels up.
        Measured on a sphere's 3-voxel band: 32 % of dense at 200³, 15 % at 400³, 11 % at 512³."""
        tree, dense = self._grid.memory_bytes, self._grid.dense_bytes
        return {
            "tree_bytes": tree,
            "dense_bytes": dense,
            "ratio": tree / dense if dense else float("nan"),
            "active_voxels": self.active_voxel_count,
            "leaves": self._grid.leaf_count,
        }

    # ------------------------------------------------------------------ numpy interchange
    def to_dense(self, index_bbox: Any = None, padding: int = 0) -> Tuple[np.ndarray, np.ndarray]:
        """(array, origin): an x-major array (float32, bool or uint8, the volume's dtype) over
        ``index_bbox`` (inclusive (2, 3) voxel indices; default the active bbox grown by
        ``padding`` voxels) and the world position of ``array[0, 0, 0]``. An empty volume gives
        a (0, 0, 0) array."""
        numpy_type = {"float": np.float32, "bool": np.bool_, "uint8": np.uint8}[self.dtype]
        if index_bbox is None:
            b = self.index_bbox
            if b is None:
                return np.zeros((0, 0, 0), numpy_type), self.origin
            b = b + np.array([[-padding], [padding]])
        else:
            b = np.asarray(index_bbox, dtype=np.int64).reshape(2, 3)
        dims = b[1] - b[0] + 1
        if np.any(dims <= 0):
            raise ValueError(f"index_bbox {b.tolist()} is empty")
        lo, n = tuple(int(x) for x in b[0]), tuple(int(x) for x in dims)
        if self.dtype == "float":
            array = self._grid.to_dense(lo, n)
        else:
            array = self._grid.to_dense_bytes(lo, n).view(numpy_type)
        return array, self.origin + self.voxel_size * b[0]

    def active_voxels(self) -> Tuple[np.ndarray, np.ndarray]:
        """(ijk, values): int32 (n, 3) indices and (n,) values (float32, bool or uint8) of every
        active voxel (active tiles expanded)."""
        ijk, values = self._grid.active_voxels()
        if self.dtype != "float":
            values = values.astype({"bool": np.bool_, "uint8": np.uint8}[self.dtype])
        return ijk, values

    def index_to_world(self, ijk: Any) -> np.ndarray:
        """World centres of voxels (n, 3)."""
        return np.asarray(self.origin + self.voxel_size * np.asarray(ijk, dtype=float))

    def values_at(self, ijk: Any) -> np.ndarray:
        """float32 (n,) values at integer voxel indices (n, 3), background where inactive.
        Indices must be whole numbers (integers, or floats with no fractional part) within
        OpenVDB's 32-bit range; others raise ValueError naming the first."""
        a = np.asarray(ijk)
        if a.size % 3 or (a.ndim and a.shape[-1] != 3):
            raise ValueError(f"ijk must have shape (n, 3), got {a.shape}")
        a = a.reshape(-1, 3)
        if a.dtype.kind not in "iuf" and a.dtype != np.bool_:
            raise ValueError(f"ijk must hold integer voxel indices, got dtype {a.dtype}")
        if a.dtype.kind == "f":
            bad = ~np.isfinite(a) | (a != np.round(a))
            if bad.any():
                i = int(np.flatnonzero(bad.any(axis=1))[0])
                raise ValueError(f"voxel index {i} is {a[i].tolist()}: indices must be whole numbers")
        limit = np.iinfo(np.int32)
        out_of_range = (a < limit.min) | (a > limit.max)
        if out_of_range.any():
            i = int(np.flatnonzero(out_of_range.any(axis=1))[0])
            raise ValueError(
                f"voxel index {i} is {a[i].tolist()}, beyond OpenVDB's 32-bit coordinates [{limit.min}, {limit.max}]"
            )
        return self._grid.values_at(np.ascontiguousarray(a, dtype=np.int32))

    def sample(self, points: Any) -> np.ndarray:
        """float64 (n,) trilinear interpolation at world points (n, 3); threaded, GIL released.
        Non-finite points raise ValueError."""
        pts = np.ascontiguousarray(np.asarray(points, dtype=float).reshape(-1, 3))
        result = self._grid.sample(pts)
        return _checks.volume.sample(result, self, pts)

    # ------------------------------------------------------------------ level-set queries
    def gradient(self, points: Any, step: Optional[float] = None) -> np.ndarray:
        """float64 (n, 3) central-difference gradient of the trilinear field at world points
        (step defaults to one voxel)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        h = self.voxel_size if step is None else float(step)
        offsets = np.concatenate([np.eye(3), -np.eye(3)]) * h
        values = self._grid.sample(np.ascontiguousarray((pts[:, None, :] + offsets[None]).reshape(-1, 3)))
        values = values.reshape(-1, 6)
        return (values[:, :3] - values[:, 3:]) / (2 * h)

    def normals(self, points: Any) -> np.ndarray:
        """float64 (n, 3) unit normals (the normalised gradient; outward for a level set), zero
        where the gradient vanishes (outside the band, deep inside)."""
        g = self.gradient(points)
        norm = np.linalg.norm(g, axis=1, keepdims=True)
        return np.asarray(np.divide(g, norm, out=np.zeros_like(g), where=norm > 1e-12))

    def contains(self, points: Any, isovalue: Optional[float] = None) -> np.ndarray:
        """bool (n,): inside. Float volumes: the interpolated value is below ``isovalue``
        (default 0, inside a level set). Bool volumes: the voxel nearest each point is true.
        uint8 volumes: the interpolated value is at least ``isovalue`` (default 127.5, half
        covered)."""
        if self.dtype == "bool":
            ijk = np.floor((np.asarray(points, float).reshape(-1, 3) - self.origin) / self.voxel_size + 0.5)
            stored = np.all(np.abs(ijk) < _INDEX_LIMIT, axis=1)  # beyond OpenVDB's range: nothing stored
            inside = np.full(len(ijk), self.background != 0)
            inside[stored] = self.values_at(ijk[stored]) != 0
            return inside
        if self.dtype == "uint8":
            return self.sample(points) >= (127.5 if isovalue is None else isovalue)
        return self.sample(points) < (0.0 if isovalue is None else isovalue)

    def closest_surface_point(self, points: Any, iterations: int = 4) -> np.ndarray:
        """float64 (n, 3): points moved onto the zero crossing along the normal, p -= phi * n,
        ``iterations`` times. Meaningful inside the narrow band; points outside it stay put."""
        pts = np.array(points, dtype=float).reshape(-1, 3)
        for _ in range(int(iterations)):
            phi = self.sample(pts)
            inband = np.abs(phi) < abs(self.background) * (1 - 1e-6)
            pts[inband] -= phi[inband, None] * self.normals(pts[inband])
        return pts

    def intersect_rays(self, origins: Any, directions: Any) -> LevelSetHits:
        """First zero crossing of each ray with a level set (OpenVDB's LevelSetRayIntersector:
        hierarchical DDA through the tree, then the root of the trilinear field; threaded, GIL
        released). Non-finite or zero-length rays raise ValueError."""
        o = np.ascontiguousarray(np.asarray(origins, dtype=float).reshape(-1, 3))
        d = np.ascontiguousarray(np.asarray(directions, dtype=float).reshape(-1, 3))
        return LevelSetHits(*self._grid.intersect_rays(o, d))

    # ------------------------------------------------------------------ level-set filters
    def offset(
        self, distance: float, *, max_memory: Optional[float] = None, progress: Optional[ProgressCallback] = None
    ) -> "Volume":
        """A copy with the surface moved outward by ``distance`` world units (dilation; < 0
        erodes). OpenVDB's LevelSetFilter, in half-voxel steps re-tracked each time, so it costs
        ~2 * |distance| / voxel_size passes over the band. An erosion deeper than half the
        shape's smallest extent leaves nothing and stops there; a dilation whose band (the grown
        bounding box's area / voxel_size² x band width) would not fit in ``max_memory`` (default
        half the physical memory) raises MemoryError before any work. ``progress``: a callable
        taking the fraction done (the steps done), as for :func:`marching_cubes`; a cancelled
        call leaves this volume as it was."""
        d = float(distance)
        if not math.isfinite(d):
            raise ValueError(f"distance must be finite, got {distance!r}")
        box = self.world_bbox
        if box is not None:
            extent = box[1] - box[0]
            if d < 0:
                d = max(d, -(0.5 * float(extent.min()) + 2 * self.voxel_size))
            else:
                grown = extent + 2 * d
                area = 2 * (grown[0] * grown[1] + grown[1] * grown[2] + grown[0] * grown[2])
                band = 2 * abs(self.background) / self.voxel_size + 1
                _check_output_size("Volume.offset", area / self.voxel_size**2 * band, _BYTES_PER_BAND_VOXEL, max_memory)
        with operation(progress):
            out = self.copy()
            out._grid.offset(-d)  # OpenVDB adds the value to phi: + erodes
        return out

    def smoothed(
        self,
        filter: str = "gaussian",
        width: int = 1,
        iterations: int = 1,
        *,
        progress: Optional[ProgressCallback] = None,
    ) -> "Volume":
        """A copy smoothed by OpenVDB's level-set filters: ``"gaussian"``, ``"mean"``,
        ``"median"`` (kernel ``width`` in voxels), ``"mean_curvature"`` or ``"laplacian"``
        flow, ``iterations`` times; the band is re-tracked after each. ``progress``: a callable
        taking the fraction done (the iterations done), as for :func:`marching_cubes`; a
        cancelled call leaves this volume as it was."""
        width, iterations = whole_number(width, "width", 1), whole_number(iterations, "iterations")
        with operation(progress):
            out = self.copy()
            out._grid.smooth(str(filter), width, iterations)
        return out

    def renormalized(self, *, progress: Optional[ProgressCallback] = None) -> "Volume":
        """A copy with the band re-solved to a signed distance (|gradient| = 1). ``progress``:
        called with 0 and 1 around the work, which it may cancel, as for :func:`marching_cubes`."""
        with operation(progress):
            out = self.copy()
            out._grid.renormalize()
        return out

    def _morph_duration(self, target: "Volume") -> float:
        """Advection time after which the surface is within a quarter voxel of the target's.
        The level-set speed is phi - phi_target (clamped to the bands), so a gap d below the
        band width b closes as d exp(-time), and a wider one first at b per time unit. d is
        the larger one-sided distance between the surfaces: read off the bands where they
        overlap, else from up to 2000 marching-cubes vertices of each surface by brute force."""
        vs = min(self.voxel_size, target.voxel_size)
        band = min(abs(self.background), abs(target.background))
        gap = 0.0
        for a, b in ((self, target), (target, self)):
            ijk, values = a.active_voxels()
            near = np.abs(values) < a.voxel_size
            if np.any(near):
                gap = max(gap, float(np.max(np.abs(b.sample(a.index_to_world(ijk[near]))))))
        if gap >= 0.99 * band:
            rng = np.random.default_rng(0)
            surfaces = []
            for v in (self, target):
                points = v.marching_cubes().vertices
                surfaces.append(points[rng.choice(len(points), min(2000, len(points)), replace=False)])
            d2 = np.sum((surfaces[0][:, None, :] - surfaces[1][None, :, :]) ** 2, axis=-1)
            gap = float(np.sqrt(max(d2.min(axis=1).max(), d2.min(axis=0).max())))
        eps = 0.25 * vs
        if gap <= eps:
            return 0.0
        return max(0.0, (gap - band) / band) + math.log(min(gap, band) / eps) + 1.0

    def _check_morph(self, target: "Volume") -> None:
        if not isinstance(target, Volume):
            raise TypeError(f"morphing needs a target Volume, got {type(target).__name__}")
        for name, v in (("the source", self), ("the target", target)):
            if v.dtype != "float" or v.grid_class != "level_set":
                raise ValueError(f"morphing needs two level sets; {name} is a {v.dtype} {v.grid_class} volume")

    def morph(self, target: "Volume", t: float = 1.0, *, duration: Optional[float] = None) -> "Volume":
        """The level set a fraction ``t`` in [0, 1] of the way from this shape into ``target``
        (OpenVDB LevelSetMorphing: the surface is advected with speed phi - phi_target, moving
        out where it is inside the target and in where outside, re-tracked every step; threaded).
        ``t=0`` is this volume unchanged, ``t=1`` lies within a voxel of the target. The time
        scale is ``duration`` advection units (default: estimated from the gap between the two
        surfaces, see :meth:`morphs`). A source nested inside the target grows monotonically."""
        self._check_morph(target)
        t = float(t)
        if not 0 <= t <= 1:
            raise ValueError(f"t must be in [0, 1], got {t!r}")
        total = self._morph_duration(target) if duration is None else float(duration)
        if not (math.isfinite(total) and total >= 0):
            raise ValueError(f"duration must be a finite time >= 0, got {duration!r}")
        out = self.copy()
        out._grid.morph(target._grid, self._converged_time(target, t * total))
        return out

    def _converged_time(self, target: "Volume", time: float) -> float:
        """``time``, or less when the morph has reached the target before: the gap decays as
        exp(-time) once within the band, so 40 units after the estimated duration it is below
        float precision and further advection changes nothing."""
        if time <= _MORPH_SETTLED:
            return time
        return min(time, self._morph_duration(target) + _MORPH_SETTLED)

    def morphs(self, target: "Volume", steps: int = 10, *, duration: Optional[float] = None) -> Iterator["Volume"]:
        """A generator of ``steps + 1`` level sets from this shape (t = 0) into ``target``
        (t = 1) at equal steps of advection time, computed incrementally (each step continues
        the previous one's advection). ``duration`` as in :meth:`morph`."""
        self._check_morph(target)
        steps = int(steps)
        if steps < 1:
            raise ValueError(f"steps must be >= 1, got {steps}")
        total = self._morph_duration(target) if duration is None else float(duration)
        if not (math.isfinite(total) and total >= 0):
            raise ValueError(f"duration must be a finite time >= 0, got {duration!r}")
        left = self._converged_time(target, total)  # advection beyond it changes nothing
        work = self.copy()
        yield work.copy()
        for _ in range(steps):
            step = min(total / steps, left)
            work._grid.morph(target._grid, step)
            left -= step
            yield work.copy()

    def enclosed_volume(self) -> float:
        """Volume enclosed by the zero isosurface (of :meth:`to_mesh`), world units cubed."""
        v = self.to_mesh().topology().signed_volume
        return 0.0 if v is None else v

    def surface_area(self) -> float:
        """Area of the zero isosurface (of :meth:`to_mesh`)."""
        return self.to_mesh().topology().area

    # ------------------------------------------------------------------ files
    def save(self, path: PathLike, name: str = "volume") -> None:
        """Write a .vdb file (OpenVDB's format, read by Houdini, Blender and other VDB tools).
        An existing file is replaced only once the new one is complete: a failed write raises
        OSError naming the path and leaves the old file as it was."""
        self._grid.write(os_path(path)[0], str(name))

    # ------------------------------------------------------------------ level-set CSG
    def _csg(self, other: "Volume", op: str) -> "Volume":
        if not isinstance(other, Volume):
            raise TypeError(f"level-set CSG needs another Volume, got {type(other).__name__}")
        return Volume(_grid=_core.volume.Volume.csg(self._grid, other._grid, op))

    def union(self, other: "Volume") -> "Volume":
        """Level-set union (OpenVDB csgUnion): both level sets on the same grid; inputs unchanged."""
        return self._csg(other, "union")

    def intersection(self, other: "Volume") -> "Volume":
        """Level-set intersection (OpenVDB csgIntersection)."""
        return self._csg(other, "intersection")

    def difference(self, other: "Volume") -> "Volume":
        """This level set minus ``other`` (OpenVDB csgDifference)."""
        return self._csg(other, "difference")

    __or__ = union
    __and__ = intersection
    __sub__ = difference

    # ------------------------------------------------------------------ to a mesh
    def to_mesh(self, isovalue: float = 0.0, adaptivity: float = 0.0) -> Mesh:
        """The isosurface at ``isovalue`` (OpenVDB volume-to-mesh: quads, plus triangles where
        ``adaptivity`` in [0, 1] merges cells) as a :class:`shapekit.Mesh`, wound so that normals
        point towards values above the isovalue (outward, for a level set). Closed where the
        surface does not leave the active region."""
        iso, adapt = float(isovalue), float(adaptivity)
        if not math.isfinite(iso):
            raise ValueError(f"isovalue must be finite, got {isovalue!r}")
        if not 0 <= adapt <= 1:
            raise ValueError(f"adaptivity must be in [0, 1], got {adaptivity!r}")
        points, offsets, indices = self._grid.to_mesh(iso, adapt)
        return Mesh._from_arrays(points, offsets, indices)

    def marching_cubes(self, isovalue: Optional[float] = None) -> Mesh:
        """Classic marching cubes (Lorensen-Cline, in C++) of the sparse tree at ``isovalue``:
        every cell touching one of the tree's 8³ leaf blocks, leaves meshed in parallel and
        welded. Triangles wound counter-clockwise seen from above the isovalue (outward, for a
        level set; for bool and uint8 volumes from below it, out of the occupied voxels); watertight and manifold where the surface stays inside the leaves (ambiguous
        faces keep their corners below the isovalue apart, the same way from both sides). Bool
        and uint8 volumes are meshed as float 0/1 or 0..255; the default ``isovalue`` is the
        halfway value of the voxel type (0 for float, 0.5 for bool, 127.5 for uint8)."""
        iso = _default_isovalue(self.dtype) if isovalue is None else float(isovalue)
        if not math.isfinite(iso):
            raise ValueError(f"isovalue must be finite, got {isovalue!r}")
        grid = self._grid if self.dtype == "float" else self._grid.converted("float")
        points, triangles = grid.marching_cubes(iso)
        if self.dtype != "float":  # occupied is above the isovalue here: face out of it
            triangles = np.ascontiguousarray(triangles[:, ::-1])
        points, triangles = _checks.volume.volume_marching_cubes((points, triangles), self, iso)
        return Mesh._from_triangles(points, triangles)

    def _repr_png_(self) -> Optional[bytes]:
        """A notebook's picture of the volume: its surface (the zero level set of a level set,
        else :meth:`marching_cubes` at its default isovalue) rendered as a Mesh is; None where
        that surface is empty."""
        try:
            surface = self.to_mesh() if self.grid_class == "level_set" else self.marching_cubes()
        except ValueError:
            return None
        return surface._repr_png_()

    def __repr__(self) -> str:
        return (
            f"Volume({self.dtype} {self.grid_class}, voxel_size={self.voxel_size:g}, background={self.background:g}, "
            f"{self.active_voxel_count} active voxels)"
        )


def load(path: PathLike, name: Optional[str] = None) -> Volume:
    """Read a grid from a .vdb file: the one called ``name``, or the first float, bool or uint8
    grid. Unreadable files, missing grids and grids of other types raise
    shapekit.MeshFormatError naming the file (FileNotFoundError, IsADirectoryError for those)."""
    return Volume(_grid=_core.volume.Volume.read(os_path(path)[0], "" if name is None else str(name)))


def grid_names(path: PathLike) -> List[str]:
    """Names of every grid in a .vdb file."""
    return list(_core.volume.Volume.grid_names(os_path(path)[0]))


# ---------------------------------------------------------------------- mesh -> volume


def _mesh_arrays(mesh: MeshLike) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    m = as_mesh(mesh)
    return m.vertices, m.face_offsets, m.face_indices


def _closed_mesh_arrays(mesh: MeshLike, operation: str) -> Tuple[Mesh, Tuple[np.ndarray, np.ndarray, np.ndarray]]:
    m = as_mesh(mesh)
    topo = m.topology()
    if not topo.is_closed:
        raise ValueError(
            f"{operation} needs a closed mesh (this one has {topo.n_boundary_edges} boundary "
            "edges); use shapekit.volume.mesh_to_unsigned_distance for open meshes"
        )
    if not topo.is_edge_manifold:
        raise ValueError(
            f"{operation} needs a manifold mesh, but {len(topo.nonmanifold_edges)} edges have more than two "
            "faces (a repeated face, faces glued along an edge); shapekit.repair.clean first"
        )
    if not topo.is_consistently_oriented:
        raise ValueError(
            f"{operation} needs a consistently oriented mesh (neighbouring faces wound alike); "
            "shapekit.repair.orient_outward fixes the winding"
        )
    # A closed surface with no inside (flattened, faces back to back) or wound inward would be
    # signed all negative by the flood fill: a silently wrong distance.
    volume, extent = topo.signed_volume, float(np.max(np.ptp(m.vertices, axis=0))) if m.n_vertices else 0.0
    if volume is not None and extent > 0 and not volume / extent / extent / extent > 1e-9:
        raise ValueError(
            f"{operation} needs a closed mesh wound outward around a volume, but its signed volume is "
            f"{volume:.6g} (flat, faces back to back, or wound inward: "
            "shapekit.repair.orient_outward)"
        )
    return m, _mesh_arrays(m)


def _default_isovalue(kind: str) -> float:
    """The isovalue halfway between outside and inside: 0 for float data (a signed distance),
    0.5 for bool and 127.5 for uint8 occupancy (where 0 would find no surface at all)."""
    return {"bool": 0.5, "uint8": 127.5}.get(kind, 0.0)


def marching_cubes(
    values: Any,
    isovalue: Optional[float] = None,
    voxel_size: float = 1.0,
    origin: Sequence[float] = (0, 0, 0),
    *,
    progress: Optional[ProgressCallback] = None,
) -> Tuple[np.ndarray, np.ndarray]:
    """Classic marching cubes (Lorensen-Cline, in C++, threaded over blocks) of an x-major dense
    array ``values`` (nx, ny, nz), sample ``[i, j, k]`` at world ``origin + voxel_size * (i,
    j, k)``: (vertices float64 (n, 3), triangles int32 (m, 3)), one vertex per crossed grid
    edge (linear interpolation), triangles counter-clockwise seen from above the isovalue
    (outward, for a signed distance). Watertight and manifold for a surface that does not reach
    the array's border (ambiguous faces separate the corners below the isovalue, the same way in
    both cubes). Non-finite samples raise ValueError naming the index. The default
    ``isovalue`` is 0, or the halfway value for bool (0.5) and uint8 (127.5) arrays. Checked
    mode compares with the numpy reference (arrays up to 2M samples). ``progress``: a callable
    taking the fraction done (0 to 1), called from this thread at most every 0.1 s during the
    work; returning False cancels with :class:`shapekit.errors.Cancelled`."""
    a = np.asarray(values)
    if a.ndim != 3:
        raise ValueError(f"marching cubes needs a 3-D array, got shape {a.shape}")
    if a.dtype.kind not in "fiub":
        raise ValueError(f"marching cubes needs numbers, got dtype {a.dtype}")
    kind = "bool" if a.dtype == np.bool_ else "uint8" if a.dtype == np.uint8 else "float"
    a = np.ascontiguousarray(a, dtype=np.float32)
    iso = _default_isovalue(kind) if isovalue is None else float(isovalue)
    if not math.isfinite(iso):
        raise ValueError(f"isovalue must be finite, got {isovalue!r}")
    o, vs = _origin(origin), _voxel_size(voxel_size)
    with operation(progress):
        surface = _core.volume.marching_cubes(a, iso, vs, o)
    return _checks.volume.marching_cubes(surface, a, iso, vs, o)


def mesh_to_occupancy(
    mesh: MeshLike,
    voxel_size: float,
    *,
    max_memory: Optional[float] = None,
    progress: Optional[ProgressCallback] = None,
) -> Volume:
    """Solid voxelization of a closed, outward mesh to a bool occupancy :class:`Volume`: voxel
    ``(i, j, k)`` (centre ``voxel_size * (i, j, k)``, the lattice of :func:`mesh_to_level_set`)
    is active and true where its centre is inside (winding number > 0; a centre on the surface
    counts inside). Each triangle adds its crossing to the voxel columns (x = i, y = j) through
    its projection (points on shared edges go to one triangle only), and each column's sorted
    crossings give its inside runs; threaded in C++, 8³ leaves built per leaf column, full ones
    stored as tiles, so memory grows with the surface, not the volume. Open meshes raise
    ValueError. Checked mode compares up to 500 voxels with the brute-force winding number
    (meshes up to 20k triangles). ``max_memory`` as for :func:`mesh_to_level_set`.
    ``progress``: a callable taking the fraction done (the faces, then the leaf columns), as for
    :func:`marching_cubes`."""
    vs = _voxel_size(voxel_size)
    _m, (points, offsets, indices) = _closed_mesh_arrays(mesh, "mesh_to_occupancy")
    _check_band("mesh_to_occupancy", points, offsets, indices, vs, 2.0, max_memory)
    with operation(progress):
        vol = Volume(_grid=_core.volume.Volume.mesh_to_occupancy(points, offsets, indices, vs))
    return _checks.volume.mesh_to_occupancy(vol, points, offsets, indices)


def mesh_to_surface_voxels(
    mesh: MeshLike, voxel_size: float, origin: Sequence[float] = (0, 0, 0), *, max_memory: Optional[float] = None
) -> np.ndarray:
    """Surface voxelization of any mesh (:class:`shapekit.Mesh` or (vertices, faces), open or
    closed): int32 (n, 3) indices ``(i, j, k)`` of every voxel whose closed cube (centre
    ``origin + voxel_size * (i, j, k)`` in world units, side ``voxel_size``) the surface
    meets, each once, sorted by i, then j, then k. Every triangle (polygons fan-triangulated) is
    tested exactly against the cubes its plane can reach with the separating-axis theorem (box
    axes, normal, the nine edge cross products), threaded in C++; this is the voxel set of
    Open3D's ``VoxelGrid.create_from_triangle_mesh`` (whose voxel ``(i, j, k)`` is this one with
    ``origin`` its grid origin plus half a voxel) and a superset of trimesh's subdivision
    voxels. World centres: ``origin + voxel_size * ijk``. A result estimated (surface area /
    voxel_size² x 2 voxels) beyond ``max_memory`` bytes (default half the physical memory) raises
    MemoryError before any work; indices beyond +-2^30 raise ValueError."""
    vs, o = _voxel_size(voxel_size), _origin(origin)
    points, offsets, indices = _mesh_arrays(mesh)
    if len(points):
        _check_band(
            "mesh_to_surface_voxels", points - np.asarray(o), offsets, indices, vs, 0.5, max_memory, bytes_per_voxel=20
        )
    ijk = _core.volume.surface_voxels(points, offsets, indices, vs, o)
    return _checks.volume.mesh_to_surface_voxels(ijk, points, offsets, indices, vs, o)


def mesh_to_coverage(
    mesh: MeshLike, voxel_size: float, supersample: int = 4, *, max_memory: Optional[float] = None
) -> Volume:
    """Solid voxelization of a closed, outward mesh to a uint8 :class:`Volume` of coverage: 255
    times the fraction of each voxel's cube (centre ``voxel_size * (i, j, k)``, side
    ``voxel_size``) inside the mesh, 0 (inactive) outside, 255 inside (tiles deep inside).
    Voxels within half a diagonal of the surface count ``supersample``³ sub-points by trilinear
    interpolation of the signed distance (exact for planes); threaded. The coverages sum to the
    mesh's volume / voxel_size³ * 255 up to the sub-point resolution. Open meshes raise
    ValueError. Checked mode compares 100 partial voxels with the fraction of their sub-points
    inside by brute-force winding number (meshes up to 20k triangles; median error at most 0.08,
    at most 10 % of them off by more than 0.25)."""
    vs = _voxel_size(voxel_size)
    _m, (points, offsets, indices) = _closed_mesh_arrays(mesh, "mesh_to_coverage")
    _check_band("mesh_to_coverage", points, offsets, indices, vs, 3.0, max_memory)
    s = int(supersample)
    vol = Volume(_grid=_core.volume.Volume.mesh_to_coverage(points, offsets, indices, vs, s))
    return _checks.volume.mesh_to_coverage(vol, points, offsets, indices, s)


def mesh_to_level_set(
    mesh: MeshLike,
    voxel_size: float,
    half_width: float = 3.0,
    method: str = "exact",
    *,
    max_memory: Optional[float] = None,
    progress: Optional[ProgressCallback] = None,
) -> Volume:
    """Signed distance level set of a closed, outward-wound mesh (:class:`shapekit.Mesh` or
    (vertices, faces)) in a narrow band of ``half_width`` voxels each side of the surface.
    ``method="exact"``: every band voxel is an exact closest-point distance (Embree), signed by
    the pseudonormal test, which is exact for closed meshes without self-intersections at any
    resolution (thin parts included); ``"openvdb"``: OpenVDB's mesh-to-volume (quads kept), exact next to the surface
    and swept beyond (within 0.34 voxel measured). Both then flood-fill the inside tiles. Open
    meshes raise ValueError: use :func:`mesh_to_unsigned_distance` for them. Voxel indices are
    OpenVDB's 32-bit integers: a mesh beyond about 2.1e9 voxels from the origin raises
    ValueError.
    ``max_memory``: the most bytes the result may take (default: half the machine's physical
    memory); a larger estimate (narrow band: surface area / voxel_size² x band width) raises
    MemoryError before any work. ``progress``: a callable taking the fraction done, as for
    :func:`marching_cubes`."""
    vs = _voxel_size(voxel_size)
    if method not in ("exact", "openvdb"):
        raise ValueError(f"method must be 'exact' or 'openvdb', got {method!r}")
    _m, (points, offsets, indices) = _closed_mesh_arrays(mesh, "mesh_to_level_set")
    hw = float(half_width)
    if not hw >= 1:
        raise ValueError(f"half_width must be >= 1 voxel, got {half_width!r}")
    _check_band("mesh_to_level_set", points, offsets, indices, vs, hw, max_memory)
    build = _core.volume.Volume.mesh_to_exact_level_set if method == "exact" else _core.volume.Volume.mesh_to_level_set
    with operation(progress):
        vol = Volume(_grid=build(points, offsets, indices, vs, float(half_width)))
    return _checks.volume.mesh_to_level_set(vol, points, offsets, indices)


def mesh_to_unsigned_distance(
    mesh: MeshLike, voxel_size: float, band_width: float = 3.0, *, max_memory: Optional[float] = None
) -> Volume:
    """Unsigned distance to any mesh (open or closed) up to ``band_width`` voxels away.
    ``max_memory`` as for :func:`mesh_to_level_set`."""
    vs = _voxel_size(voxel_size)
    points, offsets, indices = _mesh_arrays(mesh)
    bw = float(band_width)
    if not bw >= 1:
        raise ValueError(f"band_width must be >= 1 voxel, got {band_width!r}")
    _check_band("mesh_to_unsigned_distance", points, offsets, indices, vs, bw, max_memory)
    return Volume(_grid=_core.volume.Volume.mesh_to_unsigned_distance(points, offsets, indices, vs, float(band_width)))


def mesh_to_dense_sdf(
    mesh: MeshLike,
    voxel_size: float,
    padding: int = 3,
    index_bbox: Any = None,
    *,
    max_memory: Optional[float] = None,
    progress: Optional[ProgressCallback] = None,
) -> Tuple[np.ndarray, np.ndarray]:
    """(array, origin): the exact signed distance of a closed, outward-wound mesh at every voxel
    centre of a dense box, negative inside: float32 x-major array (nx, ny, nz) in world units
    and the world position of ``array[0, 0, 0]``, on the same lattice as
    :func:`mesh_to_level_set` (voxel ``(i, j, k)`` at ``voxel_size * (i, j, k)``). The box is
    ``index_bbox`` (inclusive (2, 3) voxel indices) or the mesh's bounds grown by ``padding``
    voxels. Distances are closest-point queries on Embree's BVH (each bounded by its row
    neighbour's distance plus one voxel), signs the angle-weighted pseudonormal test at the
    closest feature, threaded in C++; unlike the narrow band, every voxel is exact. For a
    sparse grid use ``Volume.from_dense(array, voxel_size, origin, background,
    grid_class="level_set")``. Open meshes raise ValueError. An array larger than ``max_memory``
    bytes (default: half the machine's physical memory) raises MemoryError before any work.
    ``progress``: a callable taking the fraction done, as for :func:`marching_cubes`."""
    vs = _voxel_size(voxel_size)
    _m, (points, offsets, indices) = _closed_mesh_arrays(mesh, "mesh_to_dense_sdf")
    if index_bbox is None:
        if not isinstance(padding, (int, np.integer)) or padding < 0:
            raise ValueError(f"padding must be a whole number of voxels >= 0, got {padding!r}")
        lo = np.floor(points.min(axis=0) / vs).astype(np.int64) - int(padding)
        hi = np.ceil(points.max(axis=0) / vs).astype(np.int64) + int(padding)
    else:
        box = np.asarray(index_bbox)
        if box.shape != (2, 3) or not np.issubdtype(box.dtype, np.integer):
            raise ValueError(
                f"index_bbox must be (2, 3) integer voxel indices [[i0, j0, k0], [i1, j1, k1]], got {index_bbox!r}"
            )
        lo, hi = box.astype(np.int64)
    dims = hi - lo + 1
    if np.any(dims <= 0):
        raise ValueError(f"index_bbox {[lo.tolist(), hi.tolist()]} is empty")
    _check_output_size("mesh_to_dense_sdf", float(np.prod(dims.astype(float))), 4, max_memory)
    origin = vs * lo.astype(float)
    with operation(progress) as stages:
        stages.stage(0.0, 0.05)  # the BVH, then the distances
        scene = _core.rays.RayScene("high", True)
        scene.add_mesh(points, offsets, indices, None)
        stages.stage(0.05, 1.0)
        array = scene.signed_distance_lattice(tuple(origin), vs, tuple(int(d) for d in dims), 0)
    return _checks.volume.mesh_to_dense_sdf((array, origin), points, offsets, indices, vs, lo)


def points_to_level_set(
    points: Any, radius: Any, voxel_size: float, half_width: float = 3.0, *, max_memory: Optional[float] = None
) -> Volume:
    """Level set of the union of spheres around points (OpenVDB particles to level set), a
    surface for a point cloud. ``radius``: one number or (n,) per point, world units; radii
    under 1.5 voxels are raised to 1.5 voxels (OpenVDB cannot resolve smaller spheres).
    ``max_memory`` as for :func:`mesh_to_level_set` (the estimate: every sphere's band)."""
    vs = _voxel_size(voxel_size)
    pts = np.ascontiguousarray(np.asarray(points, dtype=float).reshape(-1, 3))
    r = np.asarray(radius, dtype=float)
    hw = float(half_width)
    if not hw >= 1:
        raise ValueError(f"half_width must be >= 1 voxel, got {half_width!r}")
    if len(pts) and np.all(np.isfinite(pts)) and np.all(np.isfinite(r)) and np.all(r > 0):
        rv = np.maximum(np.broadcast_to(r, (len(pts),)) / vs, 1.5)
        _check_index_range("points_to_level_set", pts.min(axis=0), pts.max(axis=0), vs, float(rv.max()) + hw)
        band = np.minimum(4 * np.pi * rv**2 * (2 * hw + 1), (2 * (rv + hw) + 1) ** 3).sum()
        _check_output_size("points_to_level_set", float(band), _BYTES_PER_BAND_VOXEL, max_memory)
    if r.ndim == 0:
        return Volume(_grid=_core.volume.Volume.points_to_level_set(pts, None, float(r), vs, float(half_width)))
    return Volume(
        _grid=_core.volume.Volume.points_to_level_set(
            pts, np.ascontiguousarray(r.reshape(-1)), 0.0, vs, float(half_width)
        )
    )


def sphere(
    radius: float,
    center: Sequence[float] = (0, 0, 0),
    voxel_size: float = 0.05,
    half_width: float = 3.0,
    *,
    max_memory: Optional[float] = None,
) -> Volume:
    """Narrow-band level set of an analytic sphere, built in C++ visiting only the band (OpenVDB
    createLevelSetSphere): a 512³ sphere in well under a second. ``max_memory`` as for
    :func:`mesh_to_level_set`."""
    vs, c, r, hw = _voxel_size(voxel_size), _origin(center), float(radius), float(half_width)
    if math.isfinite(r) and r > 0 and hw >= 1:
        _check_index_range("sphere", np.subtract(c, r), np.add(c, r), vs, hw)
        _check_output_size("sphere", 4 * math.pi * (r / vs) ** 2 * (2 * hw + 1), _BYTES_PER_BAND_VOXEL, max_memory)
    return Volume(_grid=_core.volume.Volume.sphere(r, c, vs, hw))


# ---------------------------------------------------------------------- implicit -> volume
def from_function(
    f: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    bbox: Any,
    voxel_size: float,
    *,
    half_width: float = 3.0,
    level_set: bool = True,
    background: float = 0.0,
    block: int = 32,
) -> Volume:
    """Sample a vectorized numpy function ``f(x, y, z)`` (arrays in, an array of the same shape
    out; negative inside) on the voxel centres ``voxel_size * (i, j, k)`` (origin 0, the lattice
    :func:`mesh_to_level_set` uses too, so volumes of one voxel size combine with CSG) inside
    ``bbox`` ((2, 3): min and max corner). ``f`` is called once per block of ``block``³ voxels,
    never per point. With ``level_set=True`` the values (world units, ideally a signed distance:
    see :mod:`shapekit.implicit`) are kept in a narrow band of ``half_width`` voxels and the
    inside is flood-filled; blocks with no value in the band are never stored. With
    ``level_set=False`` every value differing from ``background`` is stored (a fog volume)."""
    vs = _voxel_size(voxel_size)
    b = np.asarray(bbox, dtype=float)
    if b.shape != (2, 3) or not np.all(np.isfinite(b)) or np.any(b[1] < b[0]):
        raise ValueError(f"bbox must be finite (2, 3) [min corner, max corner], got {bbox!r}")
    if not callable(f):
        raise ValueError("f must be a callable f(x, y, z) on numpy arrays")
    block = int(block)
    if block < 1:
        raise ValueError("block must be >= 1")
    _check_index_range("from_function", b[0], b[1], vs, float(half_width) if level_set else 0.0)
    lo = np.ceil(b[0] / vs - 1e-9).astype(np.int64)
    hi = np.floor(b[1] / vs + 1e-9).astype(np.int64)
    dims = hi - lo + 1
    if np.any(dims <= 0):
        raise ValueError(f"bbox {b.tolist()} holds no voxel centre at voxel_size {vs}")
    if level_set:
        hw = float(half_width)
        if not hw >= 1:
            raise ValueError(f"half_width must be >= 1 voxel, got {half_width!r}")
        bg = hw * vs
        vol = Volume(vs, bg, (0, 0, 0), "level_set")
    else:
        bg = float(background)
        vol = Volume(vs, bg, (0, 0, 0), "fog")
    for di in range(0, dims[0], block):
        for dj in range(0, dims[1], block):
            for dk in range(0, dims[2], block):
                i0, j0, k0 = lo[0] + di, lo[1] + dj, lo[2] + dk
                n = np.minimum(block, dims - (di, dj, dk))
                x = vs * np.arange(i0, i0 + n[0])
                y = vs * np.arange(j0, j0 + n[1])
                z = vs * np.arange(k0, k0 + n[2])
                X, Y, Z = np.meshgrid(x, y, z, indexing="ij")
                values = np.asarray(f(X, Y, Z), dtype=np.float64)
                if values.shape != X.shape:
                    values = np.broadcast_to(values, X.shape)
                if not np.all(np.isfinite(values)):
                    bad = np.argwhere(~np.isfinite(values))[0]
                    p = (x[bad[0]], y[bad[1]], z[bad[2]])
                    raise ValueError(f"f returned a non-finite value at {p}")
                if level_set:
                    if np.all(np.abs(values) >= bg):
                        if np.all(values <= -bg):  # a block wholly inside: keep it, flood fill can't see it
                            vol._grid.insert_dense(np.full(X.shape, -bg, np.float32), (int(i0), int(j0), int(k0)), 0.0)
                        continue
                    values = np.clip(values, -bg, bg)
                elif np.all(values == bg):
                    continue
                vol._grid.insert_dense(np.ascontiguousarray(values, dtype=np.float32), (int(i0), int(j0), int(k0)), 0.0)
    if level_set:
        vol._grid.finalize_level_set()
    return vol
