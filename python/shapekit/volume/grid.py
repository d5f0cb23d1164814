"""The :class:`Volume` class (one OpenVDB grid; each method hands it to the C++ core,
cpp/src/volume/) and the .vdb files it is read from."""

from __future__ import annotations

import math
from typing import Any, Dict, Iterator, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from .. import _checks, _core
from .._args import whole_number
from .._files import os_path
from .._progress import operation
from .._types import PathLike, ProgressCallback
from ..mesh import Mesh
from ._inputs import (
    _BYTES_PER_BAND_VOXEL,
    _DTYPES,
    _INDEX_LIMIT,
    _check_output_size,
    _default_isovalue,
    _origin,
    _voxel_size,
)

_MORPH_SETTLED = 40.0  # advection time units: e^-40 of a voxel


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
