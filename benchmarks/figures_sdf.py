"""The dense signed distance of the issue's table: armadillo's exact SDF at every voxel centre of
its padded bounding box (128 voxels along the longest side, 1.66M points), shapekit's
`mesh_to_dense_sdf` against MeshLib's `findSignedDistances` on the same lattice (a benchmark
peer only) and Open3D's `compute_signed_distance` where installed; best of 3 in one process,
wall and process CPU seconds, in two rounds, and the largest difference between the answers.

    .venv/bin/python benchmarks/figures_sdf.py [voxels]
"""

from __future__ import annotations

import sys
import time

import numpy as np

import meshlib_peer
import shapekit
from run import SHARED, optional
from shapekit.reference import volume as reference_volume
from shapekit.volume import mesh_to_dense_sdf


def best(f, repeats: int = 3):
    """(wall s, CPU s) of the fastest of ``repeats`` calls, and the last call's result."""
    times, result = [], None
    for _ in range(repeats):
        wall, cpu = time.perf_counter(), time.process_time()
        result = f()
        times.append((time.perf_counter() - wall, time.process_time() - cpu))
    return min(times), result


def main(voxels: int) -> None:
    mesh = shapekit.load(SHARED / "armadillo.obj")
    vs = float(np.ptp(mesh.vertices, axis=0).max()) / voxels
    dense, origin = mesh_to_dense_sdf(mesh, vs, padding=3)
    lattice = origin + vs * np.indices(dense.shape).reshape(3, -1).T
    vertices = np.ascontiguousarray(mesh.vertices, dtype=float)
    triangles = reference_volume.triangulate(mesh.face_offsets, mesh.face_indices).astype(np.int32)
    peers = {}
    if meshlib_peer.available():
        peers["MeshLib"] = lambda: np.asarray(meshlib_peer.signed_distances(vertices, triangles, lattice))
    o3d = optional("open3d")
    if o3d is not None:
        scene = o3d.t.geometry.RaycastingScene()
        scene.add_triangles(o3d.core.Tensor(vertices.astype(np.float32)), o3d.core.Tensor(triangles.astype(np.uint32)))
        query = o3d.core.Tensor(lattice.astype(np.float32))
        peers["Open3D"] = lambda: scene.compute_signed_distance(query).numpy()
    for _ in range(2):
        (wall, cpu), ours = best(lambda: mesh_to_dense_sdf(mesh, vs, padding=3)[0])
        cells = [f"shapekit {wall:.2f} s ({cpu:.2f} CPU)"]
        for name, peer in peers.items():
            (peer_wall, peer_cpu), theirs = best(peer)
            difference = np.abs(ours - np.asarray(theirs).reshape(ours.shape)).max()
            cells.append(
                f"{name} {peer_wall:.2f} s ({peer_cpu:.2f} CPU): x{peer_wall / wall:.2f} wall, "
                f"x{peer_cpu / cpu:.2f} CPU, max |difference| {difference:.1e}"
            )
        print(f"{dense.size} points: " + "; ".join(cells), flush=True)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 128)
