"""Benchmark cases of point clouds: k-NN, normal estimation and Poisson reconstruction.

Points are sampled uniformly from armadillo (bunny in quick mode, an icosphere without
../shared), so the true normals (the faces') and surface are known. k-NN: shapekit's nanoflann
tree against scipy's cKDTree (all workers) and Open3D's tensor NearestNeighborSearch, tree build
included. Normals: PCA over 16 neighbours against Open3D's estimate_normals and PyMeshLab's
compute_normal_for_point_clouds (quality: median angle to the face normals, as lines). Poisson:
shapekit's screened Poisson solver against Open3D's screened Poisson at the same depth, 8
(Open3D's default; its phases printed below) and 9 (full mode only), and in full mode CGAL's
Poisson reconstruction (solver="cgal", marching cubes on voxels of the point spacing) as a
second line; quality: Hausdorff and mean distance to the source mesh as a fraction of its
bounding-box diagonal. Orientation: the default MST orientation of 30k uniform samples of
closed genus-0 scans with thin parts (armadillo, horse) against Open3D's
orient_normals_consistent_tangent_plane on the same normals, normals and orientation from one
k-NN search (estimate_normals(orient=True)) against Open3D's estimate_normals and
orient_normals_consistent_tangent_plane, and the corpus: on every sampling seed (2 in quick
mode, 10 in full) of armadillo and horse (full mode also homer, bunny, fandisk, spot, fertility,
rocker-arm, meshes whose true normals reconstruct right at 30k points, and a generated sphere
with six thin cones; `python benchmarks/cases_pointcloud.py --corpus` runs this part alone)
the fraction of normals pointing outward (as their faces) and whether screened Poisson
reconstructs the source's genus in one outward component.
"""

from __future__ import annotations

import time

import numpy as np

import shapekit
from run import SHARED, optional
from shapekit import pointcloud
from shapekit.primitives import icosphere


def _angle_median(normals, true):
    cosine = np.abs((normals * true).sum(axis=1)) / np.linalg.norm(normals, axis=1)
    return float(np.degrees(np.median(np.arccos(np.clip(cosine, 0, 1)))))


def run(suite, quick: bool, parts=("knn", "normals", "poisson", "orientation")) -> None:
    o3d = optional("open3d")
    scipy_spatial = optional("scipy.spatial")
    if scipy_spatial is not None:
        from scipy import spatial as scipy_spatial

    source = SHARED / ("bunny.off" if quick else "armadillo.obj")
    mesh = shapekit.load(source) if source.is_file() else icosphere(5)
    label = source.stem if source.is_file() else "icosphere"
    n = 20_000 if quick else 1_000_000
    cloud, faces = pointcloud.sample_mesh(mesh, n, seed=0, return_faces=True)
    true_normals = mesh.face_normals()[faces]
    points = np.array(cloud.points)  # writable: Open3D refuses read-only arrays
    k = 16
    if "knn" in parts:
        _knn_case(suite, o3d, scipy_spatial, points, k, label)
    if "normals" in parts:
        _normals_case(suite, o3d, points, true_normals, k, label)
    if "poisson" in parts:
        _poisson_case(
            suite, o3d, mesh, label, 2_000 if quick else 200_000, (8,) if quick else (8, 9), k, with_cgal=not quick
        )
    if "orientation" in parts:
        _orientation_case(suite, o3d, range(2) if quick else range(10), k, quick)


def _spiked_sphere():
    """A unit sphere with six cones of base radius 0.1 along the axes, tips at 2.1: every
    direction's extreme points lie on a thin tip."""
    from shapekit import csg
    from shapekit.primitives import cone

    solid = icosphere(4)
    for direction in np.vstack([np.eye(3), -np.eye(3)]):
        place = np.eye(4)
        if direction[2] < 0:  # the half turn about x
            place[:3, :3] = np.diag([1.0, -1.0, -1.0])
        else:  # the rotation taking +z to direction: I + K + K^2 / (1 + cos), K the cross product by z x d
            x, y, _ = np.cross([0.0, 0.0, 1.0], direction)
            cross = np.array([[0, 0, y], [0, 0, -x], [-y, x, 0]])
            place[:3, :3] = np.eye(3) + cross + cross @ cross / (1 + direction[2])
        place[:3, 3] = direction * 1.3
        solid = csg.union(solid, cone(0.1, 1.6, 24, transform=place))
    return solid


def _orientation_case(suite, o3d, seeds, k, quick, n=30_000):
    names = [name for name in ("armadillo.obj", "horse_quad.obj") if (SHARED / name).is_file()]
    if not names:
        print("   orientation corpus: ../shared absent, skipped")
        return
    if not quick:
        extra = CORPUS_EXTRA
        names += [name for name in extra if (SHARED / name).is_file()]
    for name in names[:2]:
        mesh = shapekit.load(SHARED / name)
        raw = pointcloud.sample_mesh(mesh, n, seed=0)
        cloud = raw.estimate_normals(k)
        cloud.orient_normals(k)  # the k-d tree built once, outside the timing

        def o3d_orient():
            pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.array(cloud.points)))
            pcd.normals = o3d.utility.Vector3dVector(np.array(cloud.normals))
            pcd.orient_normals_consistent_tangent_plane(k)
            return pcd

        def o3d_estimate_and_orient():
            pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.array(cloud.points)))
            pcd.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(k))
            pcd.orient_normals_consistent_tangent_plane(k)
            return pcd

        suite.case(
            f"orient normals k={k}, {mesh_label(name)} {n // 1000}k points",
            lambda: cloud.orient_normals(k),
            {"open3d consistent tangent plane": o3d_orient if o3d is not None else None},
        )
        suite.case(
            f"estimate + orient k={k}, {mesh_label(name)} {n // 1000}k points",
            lambda: raw.estimate_normals(k, orient=True),
            {"open3d estimate + consistent tangent plane": o3d_estimate_and_orient if o3d is not None else None},
        )
        if o3d is not None:
            pcd = o3d_orient()
            faces = pointcloud.sample_mesh(mesh, n, seed=0, return_faces=True)[1]
            agree = float(((np.asarray(pcd.normals) * mesh.face_normals()[faces]).sum(axis=1) > 0).mean())
            print(
                f"   open3d consistent tangent plane on {mesh_label(name)} seed 0: {max(agree, 1 - agree):.4%} consistent"
            )
    _corpus(names, seeds, k, n, spiked=not quick)


# The full corpus beyond armadillo and horse: closed scans whose true normals reconstruct right at
# 30k points (fertility genus 4, rocker-arm genus 1, the rest genus 0).
CORPUS_EXTRA = ("homer.obj", "bunny.off", "fandisk.obj", "spot_triangulated.obj", "fertility.off", "rocker-arm.obj")


def _corpus(names, seeds, k, n, spiked):
    """Each mesh's samplings oriented on the defaults: the outward fraction and whether screened
    Poisson reconstructs the source's genus in one outward component."""
    meshes = [(mesh_label(name), shapekit.load(SHARED / name)) for name in names]
    if spiked:
        meshes.append(("spiked sphere", _spiked_sphere()))
    right = total = 0
    for label, mesh in meshes:
        genus = mesh.topology().genus
        for seed in seeds:
            sample, faces = pointcloud.sample_mesh(mesh, n, seed=seed, return_faces=True)
            oriented = sample.estimate_normals(k, orient=True)
            outward = float(((oriented.normals * mesh.face_normals()[faces]).sum(axis=1) > 0).mean())
            if label == "spiked sphere":  # its tips are thinner than Poisson resolves: the sign only
                topo = oriented.reconstruct("poisson", depth=7).topology()
                ok = outward > 0.98 and topo.signed_volume > 0
            else:
                topo = oriented.reconstruct("poisson").topology()
                ok = outward > 0.998 and topo.genus == genus and topo.n_components == 1 and topo.signed_volume > 0
            right, total = right + ok, total + 1
            print(
                f"   {label} seed {seed}: {outward:.4%} outward, reconstruction genus {topo.genus} "
                f"(source {genus}), {topo.n_components} component(s), "
                f"{'outward' if topo.signed_volume > 0 else 'INWARD'}{'' if ok else '  WRONG'}"
            )
    print(f"   orientation corpus: {right} of {total} samplings right (outward > 99.8 %, genus and one component)")


def mesh_label(name: str) -> str:
    return name.rsplit(".", 1)[0]


def _knn_case(suite, o3d, scipy_spatial, points, k, label):
    n = len(points)

    def ours_knn():
        return shapekit.PointCloud(points).knn(k)

    peers = {"scipy cKDTree": scipy_spatial and (lambda: scipy_spatial.cKDTree(points).query(points, k, workers=-1))}
    if o3d is not None:

        def o3d_knn():
            nns = o3d.core.nns.NearestNeighborSearch(o3d.core.Tensor(points))
            nns.knn_index()
            return nns.knn_search(o3d.core.Tensor(points), k)

        peers["open3d NearestNeighborSearch"] = o3d_knn
    else:
        peers["open3d NearestNeighborSearch"] = None
    suite.case(f"k-NN k={k}, {label} {n // 1000}k points", ours_knn, peers)


def _normals_case(suite, o3d, points, true_normals, k, label):
    n = len(points)
    ours_normals = shapekit.PointCloud(points).estimate_normals(k).normals
    quality = [f"shapekit {_angle_median(ours_normals, true_normals):.2f} deg"]
    o3d_normals = None
    if o3d is not None:

        def o3d_estimate():
            pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
            pcd.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(k))
            return pcd

        o3d_normals = o3d_estimate
        quality.append(f"open3d {_angle_median(np.asarray(o3d_estimate().normals), true_normals):.2f} deg")
    pymeshlab_normals = None
    pymeshlab = optional("pymeshlab")
    if pymeshlab is not None:

        def pymeshlab_normals():
            meshes = pymeshlab.MeshSet()
            meshes.add_mesh(pymeshlab.Mesh(vertex_matrix=points))
            meshes.compute_normal_for_point_clouds(k=k, smoothiter=0)
            return meshes.current_mesh().vertex_normal_matrix()

        quality.append(f"pymeshlab {_angle_median(pymeshlab_normals(), true_normals):.2f} deg")
    jet = shapekit.PointCloud(points).estimate_normals(k, "jet").normals
    quality.append(f"shapekit jet {_angle_median(jet, true_normals):.2f} deg")
    suite.case(
        f"PCA normals k={k}, {label} {n // 1000}k points",
        lambda: shapekit.PointCloud(points).estimate_normals(k),
        {"open3d estimate_normals": o3d_normals, "pymeshlab compute_normal_for_point_clouds": pymeshlab_normals},
    )
    print("   median angle to the true normals: " + ", ".join(quality))


def _poisson_case(suite, o3d, mesh, label, m, depths, k, with_cgal):
    oriented = pointcloud.sample_mesh(mesh, m, seed=1).estimate_normals(k).orient_normals(k)
    diagonal = float(np.linalg.norm(np.ptp(mesh.vertices, axis=0)))
    results, phases, cgal_phases = {}, {}, {}

    def ours_poisson(depth):
        def reconstruct():
            results[f"shapekit depth {depth}"] = oriented.reconstruct("poisson", depth=depth, timings=phases[depth])
            return results[f"shapekit depth {depth}"]

        phases[depth] = {}
        return reconstruct

    def cgal_poisson():
        results["shapekit cgal"] = oriented.reconstruct("poisson", solver="cgal", timings=cgal_phases)
        return results["shapekit cgal"]

    def o3d_poisson(depth):
        def reconstruct():
            pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.array(oriented.points)))
            pcd.normals = o3d.utility.Vector3dVector(np.array(oriented.normals))
            surface, _ = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(pcd, depth=depth)
            results[f"open3d depth {depth}"] = shapekit.Mesh(
                np.asarray(surface.vertices), np.asarray(surface.triangles)
            )
            return surface

        return reconstruct if o3d is not None else None

    repeats, suite.repeats = suite.repeats, 1  # seconds per run at full size
    try:
        for depth in depths:
            suite.case(
                f"Poisson depth {depth}, {label} {m // 1000}k points",
                ours_poisson(depth),
                {f"open3d poisson depth {depth}": o3d_poisson(depth)},
            )
        if with_cgal:  # one timed run (no warm-up: it takes a minute)
            start = time.perf_counter()
            cgal_poisson()
            print(
                f"   shapekit solver='cgal': {time.perf_counter() - start:.1f} s ("
                + ", ".join(
                    f"{phase} {cgal_phases[phase]:.1f} s"
                    for phase in ("spacing", "refinement", "assembly", "solve", "contouring")
                )
                + ")"
            )
    finally:
        suite.repeats = repeats
    for depth in depths:
        print(
            f"   shapekit depth {depth} phases: "
            + ", ".join(
                f"{phase} {phases[depth][phase]:.2f} s" for phase in ("density", "system", "solve", "contouring")
            )
            + f" (unknowns per level {phases[depth]['unknowns']}, CG iterations {phases[depth]['iterations']})"
        )
    for name, surface in results.items():
        topo = surface.topology()
        hausdorff, mean = pointcloud.hausdorff_distance(mesh, surface, samples=50_000)
        print(
            f"   {name}: {surface.n_faces} faces, closed {topo.is_closed}, genus {topo.genus}, "
            f"Hausdorff {hausdorff / diagonal:.3%} / mean {mean / diagonal:.4%} of the diagonal"
        )


if __name__ == "__main__":
    # Only the orientation corpus, on ten seeds: python benchmarks/cases_pointcloud.py --corpus
    import sys

    if "--corpus" in sys.argv:
        present = [name for name in ("armadillo.obj", "horse_quad.obj") + CORPUS_EXTRA if (SHARED / name).is_file()]
        _corpus(present, range(10), 16, 30_000, spiked=True)
