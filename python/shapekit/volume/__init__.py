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

# One module per concern, each importing only those before it in this order: _inputs (argument
# checks and size estimates), grid (Volume, .vdb files), meshing (dense marching cubes),
# from_mesh (meshes to volumes), shapes (points, spheres and functions to level sets).
from .from_mesh import (
    mesh_to_coverage,
    mesh_to_dense_sdf,
    mesh_to_level_set,
    mesh_to_occupancy,
    mesh_to_surface_voxels,
    mesh_to_unsigned_distance,
)
from .grid import LevelSetHits, Volume, grid_names, load
from .meshing import marching_cubes
from .shapes import from_function, points_to_level_set, sphere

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
