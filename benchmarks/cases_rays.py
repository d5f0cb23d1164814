"""Benchmark cases of the ray queries: first hit and occlusion for 1M random and 1M coherent
camera rays (10k with --quick), containment of 100k points (10k), against Open3D's
RaycastingScene, MeshLib's multiRayMeshIntersect (first hit) and trimesh's ray intersector (embreex when installed, else its numpy
ray_triangle, which only runs on the quick sizes). Mrays/s are printed beside the ratios, and on
the full sizes the limit: Embree called directly on the same rays (benchmarks/embree_direct).
Closest points on analytic quadrics beside a tessellation of the same ellipsoid."""

from __future__ import annotations

import re
import subprocess
import tempfile
from pathlib import Path

import numpy as np

import meshlib_peer
import shapekit
from run import SHARED, optional, torus
from shapekit.rays import random_rays


def _camera_rays(vertices, n):
    lo, hi = vertices.min(0), vertices.max(0)
    c, r = (lo + hi) / 2, np.linalg.norm(hi - lo)
    side = int(np.sqrt(n))
    ys, xs = np.mgrid[-0.5 : 0.5 : side * 1j, -0.5 : 0.5 : side * 1j]
    d = np.stack([xs.ravel(), ys.ravel(), -np.ones(side * side)], 1)
    return np.broadcast_to(c + [0, 0, 1.5 * r], d.shape).copy(), d


DIRECT = Path(__file__).resolve().parents[1] / "build" / "embree_direct" / "embree_direct"


def _direct(mesh_arg, rays, robust: bool):
    """Embree called directly from C++ (benchmarks/embree_direct, which make bench builds) on
    ``mesh_arg`` (an OBJ path, or "torus" for run.torus(1000, 500)) with the same rays (a list
    of the random then the camera (origins, directions), float32 as traced): {(query, kind):
    (best wall seconds, best CPU ms)} for query "first hit" / "occlusion" and kind "random" /
    "camera"; {} where the program is not built or the mesh has no direct counterpart."""
    if mesh_arg is None or not DIRECT.is_file():
        return {}
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "rays.f32"
        np.concatenate([np.hstack([o, d]) for o, d in rays]).astype(np.float32).tofile(path)
        flags = "robust" if robust else "plain"
        command = [str(DIRECT), str(mesh_arg), str(len(rays[0][0])), flags, str(path)]
        out = subprocess.run(command, capture_output=True, text=True).stdout
    found = {}
    for line in out.splitlines():
        m = re.match(r"(first hit|occlusion), (random|camera) rays \(.*?\)\s+([\d.]+) ms.*?([\d.]+) ms CPU$", line)
        if m:
            found[m.group(1), m.group(2)] = (float(m.group(3)) / 1e3, float(m.group(4)))
    return found


def _trimesh_intersector(trimesh, vertices, faces):
    peer = trimesh.Trimesh(vertices, faces, process=False)
    try:
        from trimesh.ray.ray_pyembree import RayMeshIntersector

        return "trimesh+embreex", RayMeshIntersector(peer)
    except Exception:
        from trimesh.ray.ray_triangle import RayMeshIntersector

        return "trimesh (ray_triangle)", RayMeshIntersector(peer)


def run(suite, quick: bool) -> None:
    trimesh, o3d = optional("trimesh"), optional("open3d")
    source = SHARED / "armadillo.obj"
    if source.is_file():
        mesh = shapekit.load(source)
        label, direct_mesh = "armadillo", source
    else:
        mesh = shapekit.Mesh(*torus(300, 150))
        label, direct_mesh = "torus", None
    vertices, faces = mesh.vertices, mesh.faces
    meshes = [(label, mesh, direct_mesh)]
    if not quick:
        meshes.append(("1M-face torus", shapekit.Mesh(*torus(1000, 500)), "torus"))
    n = 10_000 if quick else 1_000_000
    for label, mesh, direct_mesh in meshes:
        vertices, faces = mesh.vertices, mesh.faces
        ray_sets = [("random", random_rays(vertices, n)), ("camera", _camera_rays(vertices, n))]
        # The limit: Embree called directly on the same rays (t and the primitive out).
        float32_rays = [(o.astype(np.float32), d.astype(np.float32)) for _, (o, d) in ray_sets]
        direct = {} if quick else _direct(direct_mesh, float32_rays, robust=True)
        direct_plain = {} if quick else _direct(direct_mesh, float32_rays, robust=False)

        def limit(found, query, kind):
            return ("Embree direct", found[query, kind][0]) if (query, kind) in found else None

        scene = shapekit.RayScene(mesh, quality="high").commit()
        fast = shapekit.RayScene(mesh, quality="high", robust=False).commit()
        o3d_scene = None
        if o3d is not None:
            o3d_scene = o3d.t.geometry.RaycastingScene()
            o3d_scene.add_triangles(
                o3d.core.Tensor(vertices.astype(np.float32)), o3d.core.Tensor(faces.astype(np.uint32))
            )
        tm_name, tm = _trimesh_intersector(trimesh, vertices, faces) if trimesh is not None else ("trimesh", None)
        slow_peer = tm_name.endswith("(ray_triangle)")  # minutes per case: reported, not run
        if slow_peer:
            tm_name += ", not run: too slow"
        for (kind, (o, d)), (o32, d32) in zip(ray_sets, float32_rays):
            o3d_rays = o3d and o3d.core.Tensor(np.hstack([o32, d32]))
            tag = f"{len(o) // 1000}k {kind} rays, {label}"
            peers = {
                "open3d": o3d and (lambda: o3d_scene.cast_rays(o3d_rays)),
                tm_name: (tm is not None and not slow_peer and (lambda: tm.intersects_first(o, d))) or None,
            }
            peers["meshlib"] = (
                meshlib_peer.first_hit_caster(vertices, faces, o32, d32) if meshlib_peer.available() else None
            )
            first_hit = limit(direct, "first hit", kind)
            row = suite.case(f"first hit, {tag}", lambda: scene.intersect(o32, d32), peers, first_hit)
            _mrays(suite, len(o))
            # t and the face only, as benchmarks/embree_direct writes (t and the primitive).
            suite.beside(
                f"same, t and face_id only, {tag}",
                lambda: scene.intersect(o32, d32, fields=("face_id",)),
                row,
                first_hit,
            )
            _mrays(suite, len(o))
            # Embree's robust (watertight) mode is shapekit's default; Open3D runs without it.
            first_hit = limit(direct_plain, "first hit", kind)
            row = suite.case(
                f"first hit, robust=False, {tag}",
                lambda: fast.intersect(o32, d32),
                {"open3d": peers["open3d"], "meshlib": peers["meshlib"]},
                first_hit,
            )
            _mrays(suite, len(o))
            suite.beside(
                f"same, robust=False, t and face_id only, {tag}",
                lambda: fast.intersect(o32, d32, fields=("face_id",)),
                row,
                first_hit,
            )
            _mrays(suite, len(o))
            peers = {
                "open3d": o3d and (lambda: o3d_scene.test_occlusions(o3d_rays)),
                tm_name: (tm is not None and not slow_peer and (lambda: tm.intersects_any(o, d))) or None,
            }
            suite.case(f"occlusion, {tag}", lambda: scene.occluded(o32, d32), peers, limit(direct, "occlusion", kind))
            _mrays(suite, len(o))
        rng = np.random.default_rng(1)
        lo, hi = vertices.min(0), vertices.max(0)
        pts = lo + rng.random((10_000 if quick else 100_000, 3)) * (hi - lo)
        pts32 = o3d and o3d.core.Tensor(pts.astype(np.float32))
        suite.case(
            f"contains (3 rays voted), {len(pts) // 1000}k points, {label}",
            lambda: scene.contains(pts),
            {
                "open3d (1-ray parity)": o3d and (lambda: o3d_scene.compute_occupancy(pts32)),
                f"{tm_name} contains": (tm is not None and not slow_peer and (lambda: tm.contains_points(pts))) or None,
            },
        )
        suite.case(
            f"contains (1 ray), {len(pts) // 1000}k points, {label}",
            lambda: scene.contains(pts, directions=1),
            {
                "open3d (1-ray parity)": o3d and (lambda: o3d_scene.compute_occupancy(pts32)),
            },
        )
        q = pts[: len(pts) // 10]
        q32 = o3d and o3d.core.Tensor(q.astype(np.float32))
        suite.case(
            f"closest point, {len(q) // 1000}k points, {label}",
            lambda: scene.closest_point(q),
            {
                "open3d": o3d and (lambda: o3d_scene.compute_closest_points(q32)),
            },
        )
    _quadric_closest_points(suite, quick, o3d)


def _ellipsoid_mesh(axes, n_lat: int, n_lon: int):
    """A latitude-longitude triangle mesh of the ellipsoid with these semi-axes."""
    theta = np.linspace(0, np.pi, n_lat + 1)[1:-1]
    phi = np.linspace(0, 2 * np.pi, n_lon, endpoint=False)
    t, f = np.meshgrid(theta, phi, indexing="ij")
    ring = np.stack([np.sin(t) * np.cos(f), np.sin(t) * np.sin(f), np.cos(t)], -1).reshape(-1, 3)
    vertices = np.vstack([[0, 0, 1], ring, [0, 0, -1]]) * axes
    idx = 1 + np.arange(len(ring)).reshape(n_lat - 1, n_lon)
    nxt = np.roll(idx, -1, axis=1)
    faces = [np.stack([np.zeros(n_lon, int), nxt[0], idx[0]], 1)]
    faces.append(np.stack([idx[:-1], nxt[:-1], nxt[1:]], -1).reshape(-1, 3))
    faces.append(np.stack([idx[:-1], nxt[1:], idx[1:]], -1).reshape(-1, 3))
    faces.append(np.stack([idx[-1], nxt[-1], np.full(n_lon, len(vertices) - 1)], 1))
    return vertices, np.vstack(faces).astype(np.int32)


def _quadric_closest_points(suite, quick: bool, o3d) -> None:
    """Closest points on an analytic ellipsoid (semi-axes 3, 1, 0.5, a general quadric) beside
    the same query on a 40k-triangle tessellation of it (shapekit's mesh path and Open3D); the
    tessellation's distance error is printed. Then a scene of clipped quadrics (cylinder,
    hyperboloid, paraboloid, rotated and scaled), where the box's faces and edges count."""
    from shapekit import transform as T

    rng = np.random.default_rng(3)
    n = 10_000 if quick else 100_000
    axes = np.array([3.0, 1.0, 0.5])
    pts = rng.normal(size=(n, 3)) * axes * 1.5
    analytic = shapekit.RayScene()
    analytic.add_quadric([1 / 9, 1, 4, 0, 0, 0, 0, 0, 0, -1], -axes, axes)
    vertices, faces = _ellipsoid_mesh(axes, 101, 200)
    mesh = shapekit.RayScene((vertices, faces)).commit()
    peers = {"shapekit on the 40k-triangle mesh": lambda: mesh.closest_point(pts)}
    if o3d is not None:
        o3d_scene = o3d.t.geometry.RaycastingScene()
        o3d_scene.add_triangles(o3d.core.Tensor(vertices.astype(np.float32)), o3d.core.Tensor(faces.astype(np.uint32)))
        pts32 = o3d.core.Tensor(pts.astype(np.float32))
        peers["open3d on the 40k-triangle mesh"] = lambda: o3d_scene.compute_closest_points(pts32)
    suite.case(f"closest point, ellipsoid quadric, {n // 1000}k points", lambda: analytic.closest_point(pts), peers)
    exact = analytic.closest_point(pts).distance
    error = np.abs(mesh.closest_point(pts).distance - exact).max()
    print(f"{'':<40} tessellation distance error up to {error:.1e} (the quadric is exact)")
    clipped = shapekit.RayScene()
    clipped.add_quadric(
        [1, 1, 0, 0, 0, 0, 0, 0, 0, -1],
        [-1, -1, -1],
        [1, 1, 1],
        transform=T.compose(T.translation([-3, 0, 0]), T.rotation_x(0.6)),
    )
    clipped.add_quadric(
        [1, 1, -1, 0, 0, 0, 0, 0, 0, -1],
        [-2, -2, -1.5],
        [2, 2, 1.5],
        transform=T.compose(T.rotation_y(0.3), T.scaling([1, 0.5, 1])),
    )
    clipped.add_quadric([1, 1, 0, 0, 0, 0, 0, 0, -1, 0], [-1, -1, 0], [1, 1, 1], transform=T.translation([3, 0, 0]))
    box_pts = rng.normal(size=(n, 3)) * [3, 2, 2]
    suite.case(f"closest point, 3 clipped quadrics, {n // 1000}k points", lambda: clipped.closest_point(box_pts), {})


def _mrays(suite, n_rays: int) -> None:
    """Print Mrays/s of the last case for shapekit and each timed peer."""
    row = suite.rows[-1]
    parts = [f"shapekit {n_rays / row['shapekit_s'] / 1e6:.1f}"]
    for peer, result in row["peers"].items():
        if result and "seconds" in result:
            parts.append(f"{peer} {n_rays / result['seconds'] / 1e6:.1f}")
    print(f"{'':<40} Mrays/s: " + ", ".join(parts))


def core_cpu(repeats: int = 7) -> None:
    """CPU time (all threads, best of `repeats`) of shapekit's first hits and occlusion for 1M
    random and 1M camera rays on armadillo (where the shared data is present) and the
    1M-triangle torus (float32 rays, robust default), beside
    Embree called directly (build/embree_direct, `make bench-direct`, run here in the same
    session with the same flags and rays) and Open3D, and of containment for 100k points in the
    torus beside Open3D's one-ray parity. CPU time moves far less than wall time on a shared machine."""
    import time

    o3d = optional("open3d")

    def cpu(fn):
        fn()
        best = float("inf")
        for _ in range(repeats):
            start = time.process_time()
            fn()
            best = min(best, time.process_time() - start)
        return best * 1e3

    def cell(ms, limit):
        return f"{ms:.0f} ms" + (f" ({limit / ms:.2f})" if limit else "")

    meshes = []
    if (SHARED / "armadillo.obj").is_file():
        meshes.append(("armadillo", shapekit.load(SHARED / "armadillo.obj"), SHARED / "armadillo.obj"))
    meshes.append(("1M-triangle torus", shapekit.Mesh(*torus(1000, 500)), "torus"))
    print("| 1M rays | shapekit, all fields | shapekit, t and face_id | Embree direct | Open3D |")
    print("|---|---|---|---|---|")
    for label, mesh, direct_mesh in meshes:
        vertices, faces = mesh.vertices, mesh.faces
        ray_sets = [("random", random_rays(vertices, 1_000_000)), ("camera", _camera_rays(vertices, 1_000_000))]
        float32_rays = [(o.astype(np.float32), d.astype(np.float32)) for _, (o, d) in ray_sets]
        direct = _direct(direct_mesh, float32_rays, robust=True)
        scene = shapekit.RayScene(mesh, quality="high").commit()
        o3d_scene = None
        if o3d is not None:
            o3d_scene = o3d.t.geometry.RaycastingScene()
            o3d_scene.add_triangles(
                o3d.core.Tensor(vertices.astype(np.float32)), o3d.core.Tensor(faces.astype(np.uint32))
            )
        for (kind, _), (o32, d32) in zip(ray_sets, float32_rays):
            rays = o3d and o3d.core.Tensor(np.hstack([o32, d32]))
            for query in ("first hit", "occlusion"):
                limit = direct[query, kind][1] if (query, kind) in direct else None
                if query == "first hit":
                    ours = [
                        cpu(lambda: scene.intersect(o32, d32)),
                        cpu(lambda: scene.intersect(o32, d32, fields=("face_id",))),
                    ]
                    peer = o3d_scene and cpu(lambda: o3d_scene.cast_rays(rays))
                else:
                    ours = [cpu(lambda: scene.occluded(o32, d32))]
                    peer = o3d_scene and cpu(lambda: o3d_scene.test_occlusions(rays))
                cells = [cell(ms, limit) for ms in ours] + (["-"] if len(ours) == 1 else [])
                limit_cell = f"{limit:.0f} ms" if limit else "- (make bench-direct)"
                peer_cell = f"{peer:.0f} ms" if peer else "-"
                print(
                    f"| {query}, {kind}, {label} | " + " | ".join(cells) + f" | {limit_cell} | {peer_cell} |",
                    flush=True,
                )
    rng = np.random.default_rng(1)
    lo, hi = vertices.min(0), vertices.max(0)
    pts = lo + rng.random((100_000, 3)) * (hi - lo)
    peer = o3d_scene and cpu(lambda: o3d_scene.compute_occupancy(o3d.core.Tensor(pts.astype(np.float32))))
    print(
        f"| contains, 100k points | {cpu(lambda: scene.contains(pts)):.0f} ms (default) | "
        f"{cpu(lambda: scene.contains(pts, directions=1)):.0f} ms (one ray) | - | "
        + (f"{peer:.0f} ms (one-ray parity) |" if peer else "- |")
    )


if __name__ == "__main__":
    # python benchmarks/cases_rays.py --cpu: the CPU-time table against Embree called directly
    import sys

    if "--cpu" in sys.argv:
        core_cpu()
