"""Level sets not made from meshes: spheres around points, an analytic sphere and a vectorized
numpy function sampled in blocks."""

from __future__ import annotations

import math
from typing import Any, Callable, Optional, Sequence

import numpy as np

from .. import _core
from ._inputs import _BYTES_PER_BAND_VOXEL, _check_index_range, _check_output_size, _origin, _voxel_size
from .grid import Volume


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
