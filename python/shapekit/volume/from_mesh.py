"""Meshes to volumes: signed and unsigned distance bands, the exact dense signed distance, solid
(occupancy, coverage) and surface voxelization."""

from __future__ import annotations

from typing import Any, Optional, Sequence, Tuple

import numpy as np

from .. import _checks, _core
from .._progress import operation
from .._types import ProgressCallback
from ..mesh import MeshLike
from ._inputs import (
    _check_band,
    _check_output_size,
    _closed_mesh_arrays,
    _mesh_arrays,
    _origin,
    _voxel_size,
)
from .grid import Volume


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
