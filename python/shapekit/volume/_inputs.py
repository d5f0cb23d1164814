"""The argument checks and size estimates the volume modules share: voxel sizes, origins, OpenVDB's
index range, the memory a result would take, and the closed meshes level sets need."""

from __future__ import annotations

import math
from typing import Any, Tuple

import numpy as np

from .._args import memory_limit
from .._faces import fan_triangles
from ..mesh import Mesh, MeshLike, as_mesh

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
