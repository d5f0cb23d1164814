"""The volume rows at the sizes of the issue's table, one run, best of 5 (Open3D best of 3):
classic marching cubes of a 256^3 sphere and torus (dense array and the sparse 3-voxel band)
against Open3D's UniformTSDFVolume mesher on the same field, and surface and solid voxels of
armadillo at 128 and 512 voxels along its longest side against Open3D's VoxelGrid (surface).

    .venv/bin/python benchmarks/figures_volume.py
"""

from __future__ import annotations

import time

import numpy as np

import shapekit
from run import SHARED
from shapekit.volume import Volume, marching_cubes, mesh_to_occupancy, mesh_to_surface_voxels


def best(f, repeats: int = 5) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return 1e3 * min(times)


def main() -> None:
    import open3d as o3d

    integration = o3d.pipelines.integration
    m = 256
    vs = 2.4 / m
    x = -1.2 + vs * np.arange(m)
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    fields = {
        "sphere": np.sqrt(X * X + Y * Y + Z * Z) - 1.0,
        "torus": np.sqrt((np.sqrt(X * X + Y * Y) - 0.7) ** 2 + Z * Z) - 0.3,
    }
    for name, field in fields.items():
        d = field.astype(np.float32)
        tsdf_volume = integration.UniformTSDFVolume(
            length=m * vs, resolution=m, sdf_trunc=3 * vs, color_type=integration.TSDFVolumeColorType.NoColor
        )
        tsdf = np.clip(d.reshape(-1).astype(float) / (3 * vs), -1, 1)
        tsdf_volume.inject_volume_tsdf(o3d.utility.Vector2dVector(np.stack([tsdf, np.ones_like(tsdf)], 1)))
        band = Volume.from_dense(np.clip(d, -3 * vs, 3 * vs), vs, (x[0],) * 3, 3 * vs, grid_class="level_set")
        dense_ms = best(lambda d=d: marching_cubes(d, 0.0, vs, (x[0],) * 3))
        sparse_ms = best(band.marching_cubes)
        o3d_ms = best(tsdf_volume.extract_triangle_mesh, 3)
        print(
            f"marching cubes, {name} {m}^3: dense {dense_ms:.1f} ms, sparse band {sparse_ms:.1f} ms, "
            f"Open3D UniformTSDFVolume {o3d_ms:.1f} ms"
        )
    mesh = shapekit.load(SHARED / "armadillo.obj")
    legacy = o3d.geometry.TriangleMesh(
        o3d.utility.Vector3dVector(mesh.vertices.copy()), o3d.utility.Vector3iVector(mesh.faces.copy())
    )
    for n in (128, 512):
        pitch = float(np.ptp(mesh.vertices, axis=0).max()) / n
        o3d_ms = best(lambda pitch=pitch: o3d.geometry.VoxelGrid.create_from_triangle_mesh(legacy, pitch), 3)
        surface_ms = best(lambda pitch=pitch: mesh_to_surface_voxels(mesh, pitch))
        solid_ms = best(lambda pitch=pitch: mesh_to_occupancy(mesh, pitch))
        print(
            f"armadillo at {n}: surface voxels {surface_ms:.1f} ms, solid voxels {solid_ms:.1f} ms, "
            f"Open3D VoxelGrid (surface) {o3d_ms:.1f} ms"
        )


if __name__ == "__main__":
    main()
