"""Benchmark cases of the z-buffer renderer: armadillo (a 1M-triangle torus where ../shared is
absent; quick: an 80k-face torus) at 1024x1024 (quick: 128x128), flat and Phong, and the bare
rasterizer (face-id and depth buffers only). Peers: Open3D's OffscreenRenderer (needs EGL or a
display: reported as failed where it cannot start), pyrender (rarely installed) and trimesh's
ray-based picture (one ray per pixel, only where embreex is installed: its numpy fallback
needs gigabytes).
Mtriangles/s are printed beside the ratios.

Then every seed visible-surface algorithm renders one scene side by side (bunny or, where
../shared is absent, two interpenetrating icospheres; back faces kept so hidden surfaces
count) with its asymptotic cost printed beside it; the ray tracer has trimesh's ray-based
picture (embreex) as its peer."""

from __future__ import annotations

import math

import numpy as np

import shapekit
from run import SHARED, optional, torus


def _open3d_render(o3d, vertices, faces, cam):
    renderer = o3d.visualization.rendering.OffscreenRenderer(cam.width, cam.height)
    mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(vertices), o3d.utility.Vector3iVector(faces))
    mesh.compute_vertex_normals()
    material = o3d.visualization.rendering.MaterialRecord()
    renderer.scene.add_geometry("mesh", mesh, material)
    renderer.setup_camera(math.degrees(cam.fov_y), cam.target, cam.position, cam.up)
    return lambda: np.asarray(renderer.render_to_image())


def _pyrender_render(pyrender, trimesh, vertices, faces, cam):
    scene = pyrender.Scene()
    scene.add(pyrender.Mesh.from_trimesh(trimesh.Trimesh(vertices, faces, process=False)))
    pose = np.linalg.inv(cam.view_matrix)
    scene.add(pyrender.PerspectiveCamera(yfov=cam.fov_y, aspectRatio=cam.aspect), pose=pose)
    renderer = pyrender.OffscreenRenderer(cam.width, cam.height)
    return lambda: renderer.render(scene)


def _trimesh_rays(trimesh, vertices, faces, cam):
    peer = trimesh.Trimesh(vertices, faces, process=False)
    rows, cols = np.mgrid[0 : cam.height, 0 : cam.width]
    ndc = np.stack([(cols.ravel() + 0.5) / cam.width * 2 - 1, 1 - (rows.ravel() + 0.5) / cam.height * 2], 1)
    inv = np.linalg.inv(cam.clip_matrix)
    far = np.c_[ndc, np.ones(len(ndc)), np.ones(len(ndc))] @ inv.T
    directions = far[:, :3] / far[:, 3:] - cam.position
    origins = np.broadcast_to(cam.position, directions.shape)
    return lambda: peer.ray.intersects_first(origins, directions)


def run(suite, quick: bool) -> None:
    o3d, pyrender, trimesh = optional("open3d"), optional("pyrender"), optional("trimesh")
    _algorithms(suite, quick, trimesh)
    source = SHARED / "armadillo.obj"
    if not quick and source.is_file():
        mesh = shapekit.load(source)
        label = "armadillo"
    else:
        v, f = torus(200, 200) if quick else torus(1000, 500)
        mesh = shapekit.Mesh(v, f)
        label = "torus"
    size = 128 if quick else 1024
    vertices = np.asarray(mesh.vertices)
    faces = mesh.faces if mesh.is_triangle_mesh else None
    cam = shapekit.Camera.framing(vertices, width=size, height=size)
    n_tris = int(np.sum(mesh.face_sizes - 2))
    base = f"{label} {n_tris // 1000}k tris, {size}x{size}"

    from shapekit.rendering import fan_triangulate, rasterize

    tris, fid = fan_triangulate(mesh.face_offsets, mesh.face_indices)
    peers = {
        "open3d OffscreenRenderer": o3d and faces is not None and (lambda: _open3d_render(o3d, vertices, faces, cam)()),
        "pyrender": pyrender
        and trimesh
        and faces is not None
        and (lambda: _pyrender_render(pyrender, trimesh, vertices, faces, cam)()),
    }
    peers = {k: (v or None) for k, v in peers.items()}
    with shapekit.checked(False):
        suite.case(f"z-buffer only (depth, face id), {base}", lambda: rasterize(cam, vertices, tris, fid), peers)
        _mtris(suite, n_tris)
        suite.case(f"render flat, {base}", lambda: shapekit.render_mesh(mesh, cam, shading="flat"), peers)
        _mtris(suite, n_tris)
        ray_peer = None
        # Only with embreex: trimesh's numpy ray_triangle needs gigabytes for one ray per pixel.
        if trimesh is not None and faces is not None and optional("embreex") is not None:
            ray_peer = _trimesh_rays(trimesh, vertices, faces, cam)
        suite.case(
            f"render phong, {base}",
            lambda: shapekit.render_mesh(mesh, cam, shading="phong", specular=0.3),
            dict(peers, **{"trimesh rays (first hit per pixel)": ray_peer}),
        )
        _mtris(suite, n_tris)
        suite.case(
            f"render flat, painter's order, {base}",
            lambda: shapekit.render_mesh(mesh, cam, shading="flat", algorithm="painter"),
            {},
        )
        _mtris(suite, n_tris)
        if not quick:  # the target scene: 1M triangles at 1920x1080
            v, f = torus(1000, 500)
            big = shapekit.Mesh(v, f)
            wide = shapekit.Camera.framing(v, width=1920, height=1080)
            btris, bfid = fan_triangulate(big.face_offsets, big.face_indices)
            suite.case("z-buffer only, torus 1000k tris, 1920x1080", lambda: rasterize(wide, v, btris, bfid), {})
            _mtris(suite, len(btris))
            suite.case("render flat, torus 1000k tris, 1920x1080", lambda: shapekit.render_mesh(big, wide), {})
            _mtris(suite, len(btris))
            suite.case(
                "render phong, torus 1000k tris, 1920x1080",
                lambda: shapekit.render_mesh(big, wide, shading="phong"),
                {},
            )
            _mtris(suite, len(btris))


# Asymptotic costs: n triangles, P pixels, d depth complexity (surfaces per pixel), a active
# polygons per scan line, k polygons overlapping in depth, R regions of the subdivision.
COSTS = {
    "zbuffer": "O(n + covered pixels); memory O(P)",
    "abuffer": "O(n + covered pixels * 16 + P d log d); memory O(P d)",
    "scanline": "O(n + H a log a + covered pixels)",
    "painter": "O(n log n + n k) tests, O(n^2) worst; splits on cycles",
    "bsp": "build O(n^2) worst (once), traversal O(n + splits)",
    "warnock": "O(R * polygons per region)",
    "raytrace": "O(P log n) rays (BVH), shadow rays O(P L log n)",
}


def _algorithms(suite, quick: bool, trimesh) -> None:
    source = SHARED / "bunny.off"
    if source.is_file():
        mesh, label = shapekit.load(source), "bunny"
    else:
        a = shapekit.primitives.icosphere(3 if quick else 4)
        b = shapekit.primitives.icosphere(3 if quick else 4, radius=0.7, center=(0.8, 0.2, 0.1))
        va, vb = np.asarray(a.vertices), np.asarray(b.vertices)
        mesh = shapekit.Mesh(np.vstack([va, vb]), np.vstack([a.faces, b.faces + len(va)]))
        label = "two spheres"
    width, height = (160, 120) if quick else (640, 480)
    vertices = np.asarray(mesh.vertices)
    cam = shapekit.Camera.framing(vertices, width=width, height=height)
    n_tris = int(np.sum(mesh.face_sizes - 2))
    base = f"{label} {n_tris / 1000:.0f}k tris {width}x{height}"
    print(f"   seed algorithms on {base}, flat shading, back faces kept:", flush=True)
    with shapekit.checked(False):
        tree = shapekit.BSPTree(mesh)
        suite.case(f"BSP tree build, {label}", lambda: shapekit.BSPTree(mesh), {})
        print(f"{'':<40} {tree.n_pieces} pieces ({tree.splits} splits), depth {tree.depth}; {COSTS['bsp']}", flush=True)
        for algorithm in shapekit.rendering.ALGORITHMS:
            peers = {}
            if algorithm == "raytrace":
                ray_peer = None
                if trimesh is not None and optional("embreex") is not None:
                    ray_peer = _trimesh_rays(trimesh, vertices, mesh.faces, cam)
                peers = {"trimesh rays (first hit per pixel)": ray_peer}
            extra = dict(bsp=tree) if algorithm == "bsp" else dict(shadows=False) if algorithm == "raytrace" else {}
            suite.case(
                f"{algorithm}, {label}",
                lambda a=algorithm, e=extra: shapekit.render(mesh, cam, algorithm=a, cull_backfaces=False, **e),
                peers,
            )
            print(f"{'':<40} {COSTS[algorithm]}", flush=True)
        scene = shapekit.RayScene(mesh).commit()  # the BVH built once, as the peer keeps its own
        suite.case(
            f"raytrace, prebuilt RayScene, {label}",
            lambda: shapekit.render(scene, cam, algorithm="raytrace", shadows=False),
            {"trimesh rays (first hit per pixel)": peers["trimesh rays (first hit per pixel)"]},
        )
        suite.case(
            f"raytrace + shadow rays, RayScene, {label}",
            lambda: shapekit.render(scene, cam, algorithm="raytrace", shadows=True),
            {},
        )


def _mtris(suite, n_tris: int) -> None:
    seconds = suite.rows[-1]["shapekit_s"]
    print(f"{'':<40} {n_tris / seconds / 1e6:.1f} Mtriangles/s", flush=True)
