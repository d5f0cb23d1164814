"""Benchmark cases of volumes: mesh -> signed distance level set, level set -> mesh, classic
marching cubes, solid voxelization.

Mesh -> SDF: shapekit (exact narrow band, 3 voxels each side) against Open3D's
RaycastingScene.compute_signed_distance, libigl's signed_distance and MeshLib's
findSignedDistances evaluated at the same points (the band's active voxel centres), so every
tool computes the same distances; and the
exact dense SDF on every voxel of the padded bounding box (mesh_to_dense_sdf, the issue's
measured case at 128 voxels) against the same peers on the same lattice.
Volume -> mesh: OpenVDB's mesher on the sparse narrow band of an analytic sphere against
scikit-image's marching cubes on the dense array of the same grid. Marching cubes: shapekit's
C++ Lorensen-Cline on the same dense array and on the sparse band, against scikit-image (and
MeshLib's marching cubes on the dense array).
Surface voxelization: the voxels the surface passes through (exact triangle/box test) at 128
and 512 voxels along the longest side against Open3D's VoxelGrid.create_from_triangle_mesh
(the same voxel set on its grid) and trimesh's voxelized(pitch) (subdivision, a subset).
Solid voxelization: occupancy (and 0-255 coverage) at 128 and 512 voxels along the longest
side against trimesh's voxelized(pitch).fill() and Open3D's VoxelGrid (surface voxels only);
the tree's memory beside the dense array's is printed.
"""

from __future__ import annotations

import numpy as np

import meshlib_peer
import shapekit
from run import SHARED, optional
from shapekit import implicit
from shapekit.primitives import icosphere
from shapekit.reference import volume as reference_volume
from shapekit.volume import (
    Volume,
    from_function,
    marching_cubes,
    mesh_to_coverage,
    mesh_to_dense_sdf,
    mesh_to_level_set,
    mesh_to_occupancy,
    mesh_to_surface_voxels,
)


def run(suite, quick: bool) -> None:
    o3d, igl, trimesh = optional("open3d"), optional("igl"), optional("trimesh")
    skimage_measure = optional("skimage.measure")
    if skimage_measure is not None:
        from skimage import measure as skimage_measure

    # ------------------------------------------------------------------ mesh -> SDF
    source = SHARED / ("bunny.off" if quick else "armadillo.obj")
    if source.is_file():
        mesh = shapekit.load(source)
        label = source.name
    else:
        mesh = icosphere(4)
        label = "icosphere (5k faces)"
    n = 64 if quick else 256
    vs = float(np.ptp(mesh.vertices, axis=0).max()) / n
    vol = mesh_to_level_set(mesh, vs, half_width=3)
    ijk, _ = vol.active_voxels()
    points = vol.index_to_world(ijk)
    vertices = np.ascontiguousarray(mesh.vertices, dtype=float)
    tris = reference_volume.triangulate(mesh.face_offsets, mesh.face_indices).astype(np.int32)

    def o3d_signed_distance(vertices, tris, points):
        scene = o3d.t.geometry.RaycastingScene()
        scene.add_triangles(o3d.core.Tensor(vertices.astype(np.float32)), o3d.core.Tensor(tris.astype(np.uint32)))
        return scene.compute_signed_distance(o3d.core.Tensor(points.astype(np.float32))).numpy()

    peers = {
        "open3d RaycastingScene": o3d and (lambda: o3d_signed_distance(vertices, tris, points)),
        "libigl signed_distance": igl and (lambda: igl.signed_distance(points, vertices, tris)),
        "meshlib findSignedDistances": meshlib_peer.peer(lambda: meshlib_peer.signed_distances(vertices, tris, points)),
    }
    suite.case(
        f"mesh -> SDF band, {label} {n} vox ({len(points) // 1000}k pts)",
        lambda: mesh_to_level_set(mesh, vs, half_width=3),
        peers,
    )

    # The measured case: the exact SDF on every voxel of the padded bounding box.
    n = 32 if quick else 128
    vs = float(np.ptp(mesh.vertices, axis=0).max()) / n
    dense, origin = mesh_to_dense_sdf(mesh, vs, padding=3)
    lattice = origin + vs * np.indices(dense.shape).reshape(3, -1).T
    peers = {
        "open3d RaycastingScene": o3d and (lambda: o3d_signed_distance(vertices, tris, lattice)),
        "libigl signed_distance": igl and (lambda: igl.signed_distance(lattice, vertices, tris)),
        "meshlib findSignedDistances": meshlib_peer.peer(
            lambda: meshlib_peer.signed_distances(vertices, tris, lattice)
        ),
    }
    suite.case(
        f"mesh -> dense SDF, {label} {n} vox ({dense.size // 1000}k pts)",
        lambda: mesh_to_dense_sdf(mesh, vs, padding=3),
        peers,
    )

    # ------------------------------------------------------------------ volume -> mesh
    m = 64 if quick else 256
    vs = 2.4 / m
    x = -1.2 + vs * np.arange(m)
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    dense = (np.sqrt(X * X + Y * Y + Z * Z) - 1.0).astype(np.float32)
    del X, Y, Z
    sphere = Volume.from_dense(np.clip(dense, -3 * vs, 3 * vs), vs, (x[0],) * 3, 3 * vs, grid_class="level_set")
    mem = sphere.memory()
    print(f"   sphere at {m}^3: tree {mem['tree_bytes'] / 1e6:.1f} MB vs dense {dense.nbytes / 1e6:.1f} MB")
    suite.case(
        f"volume -> mesh, sphere {m}^3",
        lambda: sphere.to_mesh(),
        {
            "skimage marching_cubes (dense)": skimage_measure and (lambda: skimage_measure.marching_cubes(dense, 0.0)),
        },
    )
    suite.case(
        f"implicit -> level set, sphere {m}^3",
        lambda: from_function(implicit.sphere(1.0), [[-1.2] * 3, [1.2 - vs] * 3], vs),
        {},
    )

    def o3d_uniform_tsdf(values):
        """Open3D's marching cubes on a dense grid: a UniformTSDFVolume holding the field (as a
        truncated SDF, weight 1), meshed by extract_triangle_mesh (the injection is set-up)."""
        if o3d is None:
            return None
        integration = o3d.pipelines.integration
        grid = integration.UniformTSDFVolume(
            length=m * vs, resolution=m, sdf_trunc=3 * vs, color_type=integration.TSDFVolumeColorType.NoColor
        )
        tsdf = np.clip(values.reshape(-1).astype(float) / (3 * vs), -1, 1)
        grid.inject_volume_tsdf(o3d.utility.Vector2dVector(np.stack([tsdf, np.ones_like(tsdf)], 1)))
        return grid.extract_triangle_mesh

    suite.case(
        f"marching cubes (C++), dense sphere {m}^3",
        lambda: marching_cubes(dense, 0.0, vs, (x[0],) * 3),
        {
            "open3d UniformTSDFVolume": o3d_uniform_tsdf(dense),
            "skimage marching_cubes": skimage_measure and (lambda: skimage_measure.marching_cubes(dense, 0.0)),
            "meshlib marchingCubes": meshlib_peer.peer(lambda: meshlib_peer.marching_cubes(dense, 0.0)),
        },
    )
    torus = (
        np.sqrt((np.sqrt(x[:, None, None] ** 2 + x[None, :, None] ** 2) - 0.7) ** 2 + x[None, None, :] ** 2) - 0.3
    ).astype(np.float32)
    suite.case(
        f"marching cubes (C++), dense torus {m}^3",
        lambda: marching_cubes(torus, 0.0, vs, (x[0],) * 3),
        {
            "open3d UniformTSDFVolume": o3d_uniform_tsdf(torus),
            "skimage marching_cubes": skimage_measure and (lambda: skimage_measure.marching_cubes(torus, 0.0)),
            "meshlib marchingCubes": meshlib_peer.peer(lambda: meshlib_peer.marching_cubes(torus, 0.0)),
        },
    )
    suite.case(
        f"marching cubes (C++), sparse band {m}^3",
        lambda: sphere.marching_cubes(),
        {
            "open3d UniformTSDFVolume (dense)": o3d_uniform_tsdf(dense),
            "skimage marching_cubes (dense)": skimage_measure and (lambda: skimage_measure.marching_cubes(dense, 0.0)),
        },
    )

    # ------------------------------------------------------------------ surface voxelization
    for n in (32,) if quick else (128, 512):
        pitch = float(np.ptp(mesh.vertices, axis=0).max()) / n
        peers = {"open3d VoxelGrid": None, "trimesh voxelized()": None}
        origin = (0.0, 0.0, 0.0)
        if o3d is not None:
            legacy = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(vertices), o3d.utility.Vector3iVector(tris))
            grid = o3d.geometry.VoxelGrid.create_from_triangle_mesh(legacy, pitch)
            origin = tuple(np.asarray(grid.origin) + pitch / 2)  # the same voxels, index for index
            peers["open3d VoxelGrid"] = lambda legacy=legacy, pitch=pitch: (
                o3d.geometry.VoxelGrid.create_from_triangle_mesh(legacy, pitch)
            )
        if trimesh is not None:
            tm = trimesh.Trimesh(vertices, tris, process=False)
            peers["trimesh voxelized()"] = lambda tm=tm, pitch=pitch: tm.voxelized(pitch)
        count = len(mesh_to_surface_voxels(mesh, pitch, origin))
        print(f"   surface voxels of {label} at {n}: {count}")
        suite.case(
            f"surface voxels, {label} at {n}",
            lambda pitch=pitch, origin=origin: mesh_to_surface_voxels(mesh, pitch, origin),
            peers,
        )

    # ------------------------------------------------------------------ solid voxelization
    for n in (32,) if quick else (128, 512):
        pitch = float(np.ptp(mesh.vertices, axis=0).max()) / n
        occupancy = mesh_to_occupancy(mesh, pitch)
        mem = occupancy.memory()
        print(
            f"   occupancy of {label} at {n}: {mem['active_voxels']} voxels, tree {mem['tree_bytes'] / 1e6:.2f} MB "
            f"vs dense bool {mem['dense_bytes'] / 1e6:.2f} MB ({100 * mem['ratio']:.0f} %)"
        )
        peers = {}
        if trimesh is not None:
            tm = trimesh.Trimesh(vertices, tris, process=False)
            peers["trimesh voxelized().fill()"] = lambda tm=tm, pitch=pitch: tm.voxelized(pitch).fill()
        else:
            peers["trimesh voxelized().fill()"] = None
        if o3d is not None:
            legacy = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(vertices), o3d.utility.Vector3iVector(tris))
            peers["open3d VoxelGrid (surface)"] = lambda legacy=legacy, pitch=pitch: (
                o3d.geometry.VoxelGrid.create_from_triangle_mesh(legacy, pitch)
            )
        else:
            peers["open3d VoxelGrid (surface)"] = None
        suite.case(f"solid voxels, {label} at {n}", lambda pitch=pitch: mesh_to_occupancy(mesh, pitch), peers)
        suite.case(f"0-255 coverage, {label} at {n}", lambda pitch=pitch: mesh_to_coverage(mesh, pitch), {})
