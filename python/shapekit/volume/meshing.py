"""Dense arrays to meshes: classic marching cubes of an x-major numpy array."""

from __future__ import annotations

import math
from typing import Any, Optional, Sequence, Tuple

import numpy as np

from .. import _checks, _core
from .._progress import operation
from .._types import ProgressCallback
from ._inputs import _default_isovalue, _origin, _voxel_size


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
