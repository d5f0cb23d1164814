# Past 800 lines for a reason: one entry point, render_mesh / render, whose options select the
# package's stages (camera, clipping and fill rule, visible-surface algorithm, shading, wireframes,
# volumes, materials); the tests call through it and compare with the one numpy reference and
# the golden images, on shared fixtures.
"""shapekit.rendering: Camera, the C++ z-buffer (fill rule, clipping, interpolation) vs the numpy reference."""

import math
import struct
import sys
import warnings
import zlib
from pathlib import Path

import numpy as np
import pytest

import shapekit
from conftest import icosphere, shared_path
from shapekit import _core, primitives
from shapekit.reference import rendering as ref
from shapekit.rendering import (
    Camera,
    DirectionalLight,
    PointLight,
    back_faces,
    corner_normals,
    fan_triangulate,
    rasterize,
    render_mesh,
    three_point_lights,
)


def compare_with_reference(vertices, faces, camera, cull=True, attributes=True):
    mesh = shapekit.Mesh(vertices, faces)
    off, idx = mesh.face_offsets, mesh.face_indices
    tris, fid = fan_triangulate(off, idx)
    attr = np.asarray(vertices, np.float32) if attributes else None
    got = rasterize(camera, vertices, tris, fid, attr, cull_backfaces=cull)
    clip = camera.to_clip(np.asarray(vertices, float))
    exp = ref.rasterize(clip, tris, fid, attr, camera.width, camera.height, cull_backfaces=cull)
    np.testing.assert_array_equal(got.face, exp["face"])
    finite = np.isfinite(exp["depth"])
    np.testing.assert_array_equal(np.isfinite(got.depth), finite)
    np.testing.assert_allclose(got.depth[finite], exp["depth"][finite], atol=1e-6, rtol=0)
    if attributes:
        np.testing.assert_allclose(got.attributes, exp["attributes"], atol=1e-5, rtol=1e-5)
    return got


# ------------------------------------------------------------------------- C++ vs reference
@pytest.mark.parametrize("cull", [True, False])
def test_tetrahedron_and_cube_match_reference(tetrahedron, cube_quads, cull):
    for vertices, faces in (tetrahedron, cube_quads):
        cam = Camera(position=(2.1, 1.7, 2.6), target=(0.4, 0.4, 0.4), width=48, height=40, fov_y=math.radians(40))
        got = compare_with_reference(vertices, faces, cam, cull=cull)
        assert (got.face >= 0).sum() > 200


def test_orthographic_cube_matches_reference(cube_quads):
    cam = Camera(position=(3, 2.5, 4), target=(0.5, 0.5, 0.5), ortho_height=2.5, width=40, height=40, near=0.5, far=10)
    compare_with_reference(*cube_quads, cam)


def test_bunny_matches_reference():
    mesh = shapekit.load(shared_path("meshes", "bunny.off"))
    cam = Camera.framing(mesh.vertices, width=64, height=64)
    got = compare_with_reference(mesh.vertices, (mesh.face_offsets, mesh.face_indices), cam)
    assert (got.face >= 0).sum() > 500


def test_near_plane_clipping_matches_reference_and_keeps_triangles():
    # A large ground quad reaching behind the camera: it crosses the near plane and is clipped, not dropped.
    v = np.array([[-20, 0, -40], [20, 0, -40], [20, 0, 5], [-20, 0, 5]], float)
    f = np.array([[0, 3, 2, 1]])  # normal +y, seen from above
    cam = Camera(position=(0, 1, 0), target=(0, 0.6, -2), width=40, height=32, near=0.5, far=100)
    got = compare_with_reference(v, f, cam)
    assert got.stats["clipped_pieces"] >= 1
    assert (got.face[-1] == 0).all()  # the bottom row, just beyond the near plane, is covered


# ------------------------------------------------------------------------- fill rule
def screen(tris_xy, z=0.0):
    tris_xy = np.asarray(tris_xy, float)
    corners = np.zeros(tris_xy.shape[:2] + (4,))
    corners[..., :2] = tris_xy
    corners[..., 2] = z
    corners[..., 3] = 1.0
    return corners


def test_square_of_two_triangles_covers_each_pixel_once():
    # Edges run exactly through pixel centres: the top-left rule decides every one of them.
    a, b, c, d = (2.5, 2.5), (10.5, 2.5), (10.5, 10.5), (2.5, 10.5)
    for split in ([[a, b, c], [a, c, d]], [[a, b, d], [b, c, d]]):
        out = _core.render.rasterize_screen(screen(split), None, None, 16, 16, count_coverage=True)
        cov = out.coverage
        expected = np.zeros((16, 16), np.int32)
        expected[2:10, 2:10] = 1
        np.testing.assert_array_equal(cov, expected)
        exp = ref.rasterize_screen(screen(split), None, None, 16, 16, count_coverage=True)
        np.testing.assert_array_equal(exp["coverage"], expected)
        np.testing.assert_array_equal(out.face, exp["face"])


@pytest.mark.parametrize("n", [3, 7, 8, 16])
def test_fan_around_a_pixel_centre_has_no_gaps_or_overlaps(n):
    centre = np.array([8.5, 8.5])
    angles = 2 * np.pi * np.arange(n) / n + (0.0 if n in (8, 16) else 0.3)
    rim = centre + 6.3 * np.stack([np.cos(angles), np.sin(angles)], 1)
    tris = [[centre, rim[i], rim[(i + 1) % n]] for i in range(n)]
    out = _core.render.rasterize_screen(screen(tris), None, None, 17, 17, count_coverage=True)
    cov = out.coverage
    assert cov.max() == 1 and cov[8, 8] == 1
    # Every pixel centre strictly inside the polygon is covered exactly once.
    ys, xs = np.mgrid[0:17, 0:17] + 0.5
    inside = np.ones((17, 17), bool)
    for i in range(n):
        p, q = rim[i], rim[(i + 1) % n]
        inside &= (q[0] - p[0]) * (ys - p[1]) - (q[1] - p[1]) * (xs - p[0]) > 1e-9
    assert (cov[inside] == 1).all()
    exp = ref.rasterize_screen(screen(tris), None, None, 17, 17, count_coverage=True)
    np.testing.assert_array_equal(cov, exp["coverage"])
    np.testing.assert_array_equal(out.face, exp["face"])


def test_grid_mesh_covers_every_pixel_once():
    rng = np.random.default_rng(1)
    xs = np.linspace(-0.3, 24.3, 7)
    gx, gy = np.meshgrid(xs, xs)
    pts = np.stack([gx, gy], -1) + rng.uniform(-1, 1, gx.shape + (2,)) * np.array([0, 0])
    pts[1:-1, 1:-1] += rng.uniform(-1.5, 1.5, (5, 5, 2))
    tris = []
    for i in range(6):
        for j in range(6):
            p00, p01, p11, p10 = pts[i, j], pts[i, j + 1], pts[i + 1, j + 1], pts[i + 1, j]
            tris += [[p00, p01, p11], [p00, p11, p10]]
    out = _core.render.rasterize_screen(screen(tris), None, None, 24, 24, count_coverage=True)
    np.testing.assert_array_equal(out.coverage, np.ones((24, 24), np.int32))


# ------------------------------------------------------------------------- geometry of the image
def test_projected_square_area_matches_analytic_area():
    s, dist = 1.0, 4.0
    v = np.array([[-s / 2, -s / 2, 0], [s / 2, -s / 2, 0], [s / 2, s / 2, 0], [-s / 2, s / 2, 0]])
    cam = Camera(position=(0.013, 0.021, dist), target=(0.013, 0.021, 0), width=200, height=200, fov_y=math.radians(30))
    img = render_mesh((v, [[0, 1, 2, 3]]), cam, return_buffers=True)
    side_px = s * (cam.height / 2) / (dist * math.tan(cam.fov_y / 2))
    covered = (img.face_id == 0).sum()
    assert abs(covered - side_px**2) <= 4 * side_px + 4
    ortho = Camera(position=(0, 0, 3), target=(0, 0, 0), ortho_height=2.0, width=101, height=101)
    covered = (render_mesh((v, [[0, 1, 2, 3]]), ortho, return_buffers=True).face_id == 0).sum()
    assert abs(covered - (101 / 2.0) ** 2) <= 4 * 50.5


def test_depth_of_a_plane_equals_the_analytic_depth():
    v = np.array([[-10, 0, -10], [10, 0, -10], [10, 0, 10], [-10, 0, 10]], float)
    cam = Camera(position=(0.3, 2.0, 4.0), target=(0, 0, 0), width=64, height=48, near=0.5, far=30)
    res = render_mesh((v, [[0, 3, 2, 1]]), cam, return_buffers=True)
    rows, cols = np.nonzero(res.face_id == 0)
    assert len(rows) > 1000
    # Ray through each pixel centre, intersected with y = 0, projected to NDC depth.
    inv = np.linalg.inv(cam.clip_matrix)
    ndc = np.stack([(cols + 0.5) / cam.width * 2 - 1, 1 - (rows + 0.5) / cam.height * 2], 1)
    near = np.c_[ndc, -np.ones(len(ndc)), np.ones(len(ndc))] @ inv.T
    far = np.c_[ndc, np.ones(len(ndc)), np.ones(len(ndc))] @ inv.T
    near, far = near[:, :3] / near[:, 3:], far[:, :3] / far[:, 3:]
    t = near[:, 1] / (near[:, 1] - far[:, 1])
    hit = near + t[:, None] * (far - near)
    expected = cam.project(hit)[:, 2]
    np.testing.assert_allclose(res.depth[rows, cols], expected, atol=2e-6)
    dist = cam.linear_depth(res.depth[rows, cols])
    view_z = -(np.c_[hit, np.ones(len(hit))] @ cam.view_matrix.T)[:, 2]
    np.testing.assert_allclose(dist, view_z, rtol=1e-4)


def test_flat_shading_of_a_cube_face_is_the_lambert_value(cube_quads):
    light = DirectionalLight(direction=(-0.3, -0.5, -0.8))
    cam = Camera(position=(2.5, 2.0, 3.0), target=(0.5, 0.5, 0.5), width=64, height=64)
    res = render_mesh(
        cube_quads,
        cam,
        shading="flat",
        lights=[light],
        color=(0.9, 0.6, 0.3),
        ambient=0.1,
        diffuse=0.9,
        return_buffers=True,
    )
    normals = np.array([[0, 0, -1], [0, 0, 1], [0, -1, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0]], float)
    seen = 0
    for f in range(6):
        mask = res.face_id == f
        if not mask.any():
            continue
        seen += 1
        lam = max(0.0, float(normals[f] @ -light.direction))
        rgb = 0.1 * np.array([0.9, 0.6, 0.3]) + 0.9 * np.array([0.9, 0.6, 0.3]) * lam
        expected = np.floor(np.clip(rgb, 0, 1) * 255 + 0.5).astype(np.uint8)
        assert (res.image[mask] == expected).all()
    assert seen == 3


def test_perspective_correct_interpolation_on_a_slanted_quad():
    v = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -6], [-1, 1, -6]], float)
    cam = Camera(position=(0, 0, 1), target=(0, 0, -1), width=64, height=64, fov_y=math.radians(60), near=0.5, far=20)
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    out = rasterize(cam, v, tris, None, v.astype(np.float32), cull_backfaces=False)
    rows, cols = np.nonzero(out.face >= 0)
    world = out.attributes[rows, cols].astype(float)
    px = cam.project(world)
    # The interpolated world point lies on the ray through the pixel centre (screen-linear would not).
    np.testing.assert_allclose(px[:, 0], cols + 0.5, atol=2e-3)
    np.testing.assert_allclose(px[:, 1], rows + 0.5, atol=2e-3)
    np.testing.assert_allclose(px[:, 2], out.depth[rows, cols], atol=1e-5)


def test_culling_halves_a_closed_convex_mesh(cube_quads):
    cam = Camera(position=(3.1, 2.3, 4.2), target=(0.5, 0.5, 0.5), ortho_height=3, width=32, height=32)
    on = render_mesh(cube_quads, cam, return_buffers=True, cull_backfaces=True)
    off = render_mesh(cube_quads, cam, return_buffers=True, cull_backfaces=False)
    assert on.stats["culled"] == 6 and on.stats["rasterized"] == 6 and off.stats["rasterized"] == 12
    np.testing.assert_array_equal(on.face_id, off.face_id)
    v, f = icosphere(2)
    cam = Camera(position=(0.4, 0.9, 3.5), target=(0, 0, 0), width=64, height=64)
    res = render_mesh((v, f), cam, return_buffers=True)
    back = back_faces((v, f), cam)
    assert res.stats["culled"] == back.sum()
    assert 0.5 * len(f) < back.sum() < 0.7 * len(f)  # perspective shows less than half of a sphere
    visible = np.unique(res.face_id[res.face_id >= 0])
    assert not back[visible].any()


def test_painter_equals_zbuffer_without_cyclic_overlap():
    quads = []
    rng = np.random.default_rng(3)
    for i in range(6):  # stacked parallel squares at different depths, overlapping on screen
        c = rng.uniform(-0.6, 0.6, 2)
        z = -i * 0.4
        quads.append(
            [
                [c[0] - 0.5, c[1] - 0.5, z],
                [c[0] + 0.5, c[1] - 0.5, z],
                [c[0] + 0.5, c[1] + 0.5, z],
                [c[0] - 0.5, c[1] + 0.5, z],
            ]
        )
    v = np.array(quads).reshape(-1, 3)
    f = np.arange(len(v)).reshape(-1, 4)
    cam = Camera(position=(0.2, 0.1, 4), target=(0, 0, -1), width=64, height=64)
    z = render_mesh((v, f), cam, return_buffers=True)
    p = render_mesh((v, f), cam, return_buffers=True, algorithm="painter")
    np.testing.assert_array_equal(z.face_id, p.face_id)
    np.testing.assert_array_equal(z.image, p.image)
    assert len(np.unique(z.face_id)) >= 5  # several squares partly hidden behind nearer ones


# ------------------------------------------------------------------------- camera
def test_camera_matrices_and_projection():
    cam = Camera(position=(1, 2, 5), target=(0, 0, 0), width=80, height=60, fov_y=0.9)
    pts = np.array([[0.1, 0.2, 0.3], [-1, 0.5, 0.0]])
    full = cam.viewport_matrix @ cam.projection_matrix @ cam.view_matrix
    expected = shapekit.transform.project(pts, full)
    got = cam.project(pts)
    np.testing.assert_allclose(got[:, :2], expected[:, :2])
    np.testing.assert_allclose(got[:, 2] * 0.5 + 0.5, expected[:, 2])  # viewport depth = (z_ndc + 1) / 2
    np.testing.assert_allclose(cam.project([[0, 0, 0]])[0, :2], [40, 30])


def test_one_two_three_point_perspective():
    one = Camera.one_point(distance=4)
    two = Camera.two_point(distance=4)
    three = Camera.three_point(distance=4)
    assert [c.principal_vanishing_points() for c in (one, two, three)] == [1, 2, 3]
    assert one.vanishing_point((1, 0, 0)) is None and one.vanishing_point((0, 1, 0)) is None
    np.testing.assert_allclose(one.vanishing_point((0, 0, 1)), [128, 128])
    assert two.vanishing_point((0, 1, 0)) is None
    for d in ((1, 0, 0), (0, 0, 1)):
        vp = two.vanishing_point(d)
        assert abs(vp[1] - 128) < 1e-9  # on the horizon
        # Two parallel lines along d, projected: both pass through the vanishing point.
        for start in ((0.3, 0.2, 0.1), (-0.2, -0.4, 0.5)):
            a = two.project([start, np.add(start, d)])[:, :2]
            cross = (a[1, 0] - a[0, 0]) * (vp[1] - a[0, 1]) - (a[1, 1] - a[0, 1]) * (vp[0] - a[0, 0])
            assert abs(cross) < 1e-6 * np.linalg.norm(a[1] - a[0]) * np.linalg.norm(vp - a[0])
    assert all(three.vanishing_point(d) is not None for d in np.eye(3))
    with pytest.raises(ValueError):
        Camera.two_point(azimuth=0.0)


def test_bad_input_raises_value_error(tetrahedron):
    with pytest.raises(ValueError):
        Camera(width=0)
    with pytest.raises(ValueError):
        Camera(height=0)
    with pytest.raises(ValueError):
        Camera(near=0.0)
    with pytest.raises(ValueError):
        Camera(near=-1.0)
    with pytest.raises(ValueError):
        Camera(near=5, far=1)
    with pytest.raises(ValueError):
        Camera(position=(0, 3, 0), target=(0, 0, 0), up=(0, 1, 0))
    with pytest.raises(ValueError):
        Camera(position=(0, 0, 0), target=(0, 0, 0))
    v, f = tetrahedron
    bad = v.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError):
        render_mesh((bad, f), Camera(width=8, height=8))
    with pytest.raises(ValueError):
        rasterize(Camera(width=8, height=8), bad, f)
    with pytest.raises(ValueError):
        _core.render.rasterize_screen(screen([[(0, 0), (np.nan, 1), (1, 1)]]), None, None, 8, 8)
    with pytest.raises(ValueError):
        _core.render.rasterize_screen(screen([[(0, 0), (1, 0), (1, 1)]]), None, None, 0, 8)
    with pytest.raises(ValueError):
        render_mesh((v, f), Camera(width=8, height=8), shading="toon")


# ------------------------------------------------------------------------- shading, output, API
def test_gouraud_and_phong_agree_on_a_fine_sphere():
    v, f = icosphere(3)
    cam = Camera(position=(0, 0, 4), target=(0, 0, 0), width=64, height=64)
    lights = [PointLight(position=(3, 3, 4))]
    g = render_mesh((v, f), cam, shading="gouraud", lights=lights, dtype=float)
    p = render_mesh((v, f), cam, shading="phong", lights=lights, dtype=float)
    assert np.abs(g - p).mean() < 0.01
    # Lit from the upper right: the top-right quadrant is brighter than the bottom-left one.
    assert p[8:32, 32:56].mean() > p[32:56, 8:32].mean() + 0.1


def test_vertex_colors_and_specular(tetrahedron):
    v, f = tetrahedron
    mesh = shapekit.Mesh(
        v, f, attributes={"vertex_colors": np.array([[255, 0, 0], [0, 255, 0], [0, 0, 255], [255] * 3])}
    )
    cam = Camera(position=(2, 1.5, 2.5), target=(0.3, 0.3, 0.3), width=48, height=48)
    img = render_mesh(mesh, cam, shading="phong", specular=0.5)
    assert img.shape == (48, 48, 3) and img.dtype == np.uint8
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 50


def test_zlib_png_writer_round_trip():
    img = (np.arange(5 * 7 * 3) % 256).astype(np.uint8).reshape(5, 7, 3)
    data = shapekit.rendering._png_bytes_zlib(img)
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    w, h = struct.unpack(">II", data[16:24])
    assert (w, h) == (7, 5)
    idat_len = struct.unpack(">I", data[33:37])[0]
    raw = np.frombuffer(zlib.decompress(data[41 : 41 + idat_len]), np.uint8).reshape(5, 1 + 21)
    np.testing.assert_array_equal(raw[:, 1:].reshape(5, 7, 3), img)


@pytest.mark.parametrize("channels", [3, 4])
def test_save_png_round_trip_through_pillow(tmp_path, channels):
    Image = pytest.importorskip("PIL.Image")
    img = (np.arange(5 * 7 * channels) * 7 % 256).astype(np.uint8).reshape(5, 7, channels)
    path = tmp_path / "x.png"
    shapekit.save_png(path, img)
    np.testing.assert_array_equal(np.asarray(Image.open(path)), img)


def test_module_is_callable_and_checked_mode(tetrahedron):
    cam = Camera(position=(2, 1.5, 2.5), target=(0.3, 0.3, 0.3), width=32, height=32)
    a = shapekit.render(tetrahedron, cam, shading="gouraud")
    b = shapekit.render_mesh(tetrahedron, cam, shading="gouraud")
    np.testing.assert_array_equal(a, b)
    with shapekit.checked():
        shapekit.render(tetrahedron, cam, shading="phong")


def test_result_does_not_depend_on_tiling():
    v, f = icosphere(3)
    cam = Camera(position=(0.5, 0.4, 3), target=(0, 0, 0), width=333, height=177)
    a = render_mesh((v, f), cam, return_buffers=True)
    b = render_mesh((v, f), cam, return_buffers=True)
    np.testing.assert_array_equal(a.face_id, b.face_id)
    assert (a.face_id >= 0).sum() > 10000


@pytest.mark.parametrize("seed", range(4))
def test_random_soup_with_clipping_matches_reference(seed):
    # Interpenetrating triangles, some crossing the near plane or reaching behind the eye.
    rng = np.random.default_rng(seed)
    v = rng.uniform(-2, 2, (150, 3)) + [0, 0, -0.2]
    tris = rng.integers(0, 150, (50, 3))
    tris = tris[(tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2])]
    cam = Camera(
        position=(0, 0, 1.5),
        target=(0, 0, -1),
        width=56,
        height=44,
        near=0.3,
        far=6,
        ortho_height=None if seed % 2 == 0 else 3.0,
    )
    attr = rng.uniform(0, 1, (150, 2)).astype(np.float32)
    for cull in (True, False):
        got = rasterize(cam, v, tris, None, attr, cull_backfaces=cull)
        exp = ref.rasterize(cam.to_clip(v), tris.astype(np.int32), None, attr, 56, 44, cull_backfaces=cull)
        np.testing.assert_array_equal(got.face, exp["face"])
        finite = np.isfinite(exp["depth"])
        np.testing.assert_allclose(got.depth[finite], exp["depth"][finite], atol=1e-6, rtol=0)
        np.testing.assert_allclose(got.attributes, exp["attributes"], atol=1e-5)
        assert cam.orthographic or got.stats["clipped_pieces"] > 0
    assert (got.face >= 0).sum() > 300


def test_huge_screen_triangles_do_not_overflow():
    # Corners a million pixels away (the limit is 2^20): the snapped edge functions stay exact.
    big = [[(-1.0e6, -1.0e6), (1.0e6, -1.0e6), (1.0e6, 1.0e6)], [(-1.0e6, -1.0e6), (1.0e6, 1.0e6), (-1.0e6, 1.0e6)]]
    out = _core.render.rasterize_screen(screen(big), None, None, 37, 23, count_coverage=True)
    np.testing.assert_array_equal(out.coverage, np.ones((23, 37), np.int32))
    with pytest.raises(ValueError):
        _core.render.rasterize_screen(screen([[(0, 0), (3.0e6, 0), (0, 5)]]), None, None, 8, 8)


# ------------------------------------------------------------------------- visible-surface algorithms
from shapekit.rendering import ALGORITHMS, SPLIT_PIXEL_FRACTION, BSPTree, visibility_differences  # noqa: E402

RASTER_ALGORITHMS = [a for a in ALGORITHMS if a not in ("zbuffer", "raytrace")]


def assert_same_surfaces(got, ref, algorithm, tie_fraction=0.005):
    """Face ids equal the z-buffer's except on depth ties (bounded), and for the splitting
    algorithms on at most SPLIT_PIXEL_FRACTION of the covered pixels along split lines."""
    ties, others = visibility_differences(got.face_id, got.depth, ref.face_id, ref.depth)
    covered = int((ref.face_id >= 0).sum())
    assert ties <= tie_fraction * covered + 2, (algorithm, ties, covered)
    allowed = int(SPLIT_PIXEL_FRACTION * covered) + 2 if algorithm in ("painter", "bsp") else 0
    assert others <= allowed, (algorithm, others, allowed)
    same = (got.face_id == ref.face_id) & (ref.face_id >= 0)
    # A polygon's fan triangles share its face id: along split lines the neighbouring triangle
    # of a non-planar quad may show, at a depth within the tie tolerance.
    np.testing.assert_allclose(
        got.depth[same], ref.depth[same], rtol=0, atol=1e-5 if algorithm in ("painter", "bsp") else 1e-6
    )
    return ties, others


def sphere_pair():
    """Two interpenetrating icospheres: silhouettes, an intersection curve, depth complexity 4."""
    a, fa = icosphere(2)
    b, fb = icosphere(2, radius=0.7)
    b = b + [0.8, 0.2, 0.1]
    return np.vstack([a, b]), np.vstack([fa, fb + len(a)])


@pytest.mark.parametrize("algorithm", RASTER_ALGORITHMS)
@pytest.mark.parametrize("cull", [True, False])
def test_every_algorithm_sees_the_zbuffer_surfaces(algorithm, cull):
    v, f = sphere_pair()
    for cam in (
        Camera(position=(1.5, 1.2, 3.5), target=(0.3, 0.1, 0), width=96, height=80),
        Camera(position=(-2, 3, 2.5), target=(0.3, 0.1, 0), ortho_height=3.0, width=64, height=64),
    ):
        ref = render_mesh((v, f), cam, return_buffers=True, cull_backfaces=cull)
        got = render_mesh((v, f), cam, return_buffers=True, cull_backfaces=cull, algorithm=algorithm)
        assert_same_surfaces(got, ref, algorithm)
        assert (ref.face_id >= 0).sum() > 1500


SHARED_MESHES = ["bunny.off", "cow.obj", "fandisk.obj", "teapot.obj", "spot_quadrangulated.obj", "truck.obj"]


@pytest.mark.filterwarnings("ignore")
@pytest.mark.parametrize("algorithm", RASTER_ALGORITHMS + ["raytrace"])
@pytest.mark.parametrize("name", SHARED_MESHES)
def test_every_algorithm_on_shared_meshes(name, algorithm):
    # Closed and open meshes, sharp creases (fandisk), quads (spot), self-intersections (teapot).
    mesh = shapekit.load(shared_path("meshes", name))
    cam = Camera.framing(mesh.vertices, width=120, height=96)
    ref = render_mesh(mesh, cam, return_buffers=True, cull_backfaces=False)
    got = render_mesh(mesh, cam, return_buffers=True, cull_backfaces=False, algorithm=algorithm, shadows=False)
    if algorithm == "raytrace":  # rays and the fill rule part only on centres within rounding of an edge
        ties, others = visibility_differences(got.face_id, got.depth, ref.face_id, ref.depth)
        assert others <= 0.003 * (ref.face_id >= 0).sum() + 2 and ties <= 0.01 * (ref.face_id >= 0).sum()
    else:
        assert_same_surfaces(got, ref, algorithm)


def tilted_sticks():
    """Three tilted sticks around a triangle, each lying on the previous one at its high end:
    the classic cyclic overlap no depth order of whole polygons can paint."""
    quads = []
    corners = [np.array([np.cos(a), np.sin(a)]) for a in np.radians([90, 210, 330])]
    for k in range(3):
        a, b = corners[k], corners[(k + 1) % 3]
        d = (b - a) / np.linalg.norm(b - a)
        n = np.array([-d[1], d[0]]) * 0.12
        s, e = a - 0.3 * d, b + 0.3 * d
        quads.append([[*(s - n), 0.5], [*(e - n), -0.5], [*(e + n), -0.5], [*(s + n), 0.5]])
    v = np.array(quads, float).reshape(-1, 3)
    return v, np.arange(len(v)).reshape(-1, 4)


def crossing_triangles():
    """Two triangles piercing each other (interpenetration: also needs a split)."""
    v = np.array([[-1, -0.8, -0.5], [1, -0.8, 0.5], [0, 1, 0], [-1, 0.8, 0.5], [1, 0.8, -0.5], [0, -1, 0]], float)
    return v, np.array([[0, 1, 2], [3, 5, 4]])


@pytest.mark.parametrize("scene", [tilted_sticks, crossing_triangles])
def test_painter_and_bsp_resolve_cyclic_overlap_by_splitting(scene):
    v, f = scene()
    cam = Camera(position=(0.1, 0.2, 5), target=(0, 0, 0), width=96, height=96)
    ref = render_mesh((v, f), cam, return_buffers=True, cull_backfaces=False)
    # Painting whole polygons in any depth order gets this scene wrong ...
    mesh = shapekit.Mesh(v, f)
    tris, fid = fan_triangulate(mesh.face_offsets, mesh.face_indices)
    zmax = cam.project(v)[:, 2][tris].max(axis=1)
    naive = rasterize(cam, v, tris[np.argsort(-zmax)], fid[np.argsort(-zmax)], cull_backfaces=False, depth_test=False)
    assert (naive.face != ref.face_id).sum() > 20
    # ... the depth sort splits, the BSP tree cuts along planes, and both agree with the z-buffer.
    painter = render_mesh((v, f), cam, return_buffers=True, cull_backfaces=False, algorithm="painter")
    assert painter.stats["splits"] >= 1 and painter.stats["unresolved"] == 0
    assert_same_surfaces(painter, ref, "painter")
    tree = BSPTree((v, f))
    assert tree.splits >= 1
    bsp = render_mesh((v, f), cam, return_buffers=True, cull_backfaces=False, algorithm="bsp", bsp=tree)
    assert_same_surfaces(bsp, ref, "bsp")


def test_bsp_tree_is_built_once_for_many_viewpoints():
    v, f = sphere_pair()
    tree = BSPTree((v, f))
    assert tree.n_pieces >= len(f) and tree.n_nodes >= 1
    for k, angle in enumerate(np.radians([0, 70, 150, 230, 300])):
        position = (3.5 * np.sin(angle), 1.0 + 0.5 * k, 3.5 * np.cos(angle))
        cam = Camera(position=position, target=(0.3, 0.1, 0), width=64, height=64)
        ref = render_mesh((v, f), cam, return_buffers=True)
        got = render_mesh((v, f), cam, return_buffers=True, algorithm="bsp", bsp=tree)
        assert_same_surfaces(got, ref, "bsp")
        order = tree.back_to_front(cam)
        assert sorted(order.tolist()) == list(range(tree.n_pieces))  # every piece exactly once
    with pytest.raises(ValueError):
        render_mesh(icosphere(1), cam, algorithm="bsp", bsp=tree)


def test_scanline_and_warnock_use_the_zbuffer_tie_rule():
    # Two coplanar squares overlapping exactly: the z-buffer keeps the earlier triangle.
    sq = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    v = np.vstack([sq, sq])
    f = np.array([[0, 1, 2, 3], [4, 5, 6, 7]])
    cam = Camera(position=(0, 0, 4), target=(0, 0, 0), width=40, height=40)
    ref = render_mesh((v, f), cam, return_buffers=True)
    assert set(np.unique(ref.face_id)) == {-1, 0}
    for algorithm in ("scanline", "warnock", "abuffer"):
        got = render_mesh((v, f), cam, return_buffers=True, algorithm=algorithm)
        np.testing.assert_array_equal(got.face_id, ref.face_id)


def test_abuffer_blends_transparent_faces_and_antialiases_edges():
    # A half-transparent red square in front of an opaque blue one, flat unlit colours (ambient 1).
    front = [[-1, -1, 0.5], [0.5, -1, 0.5], [0.5, 0.5, 0.5], [-1, 0.5, 0.5]]
    back = [[-0.5, -0.5, 0], [1, -0.5, 0], [1, 1, 0], [-0.5, 1, 0]]
    v = np.array(front + back, float)
    f = np.array([[0, 1, 2, 3], [4, 5, 6, 7]])
    mesh = shapekit.Mesh(v, f)
    mesh.attributes["vertex_colors"] = np.array([[1, 0, 0]] * 4 + [[0, 0, 1]] * 4, float)
    cam = Camera(position=(0, 0, 5), target=(0, 0, 0), width=64, height=64, ortho_height=3.0)
    res = render_mesh(
        mesh, cam, algorithm="abuffer", ambient=1.0, diffuse=0.0, opacity=[0.5, 1.0], return_buffers=True, dtype=float
    )
    img = res.image
    assert img.shape == (64, 64, 4)
    ref = render_mesh(mesh, cam, return_buffers=True)
    np.testing.assert_array_equal(res.face_id, ref.face_id)  # the nearest surface at each centre
    both = (ref.face_id == 0) & (render_mesh((v[4:], f[:1]), cam, return_buffers=True).face_id == 0)
    inner = both.copy()
    inner[1:-1, 1:-1] &= both[:-2, 1:-1] & both[2:, 1:-1] & both[1:-1, :-2] & both[1:-1, 2:]
    assert inner.sum() > 300
    np.testing.assert_allclose(img[inner], [[0.5, 0, 0.5, 1.0]] * int(inner.sum()), atol=1e-6)
    only_front = (ref.face_id == 0) & ~both
    rows, cols = np.nonzero(only_front)
    interior = only_front[rows, cols] & (rows > 30) & (cols < 20)
    assert interior.sum() > 100
    np.testing.assert_allclose(img[rows[interior], cols[interior]], [[1, 0, 0, 0.5]] * int(interior.sum()), atol=1e-6)
    # Edges: an opaque square whose left edge runs through pixel centres covers half of them.
    sq = np.array([[-0.5, -1, 0], [1, -1, 0], [1, 1, 0], [-0.5, 1, 0]], float)
    cam2 = Camera(position=(0, 0, 5), target=(0, 0, 0), width=64, height=64, ortho_height=2.0)
    # x = -0.5 world is pixel x = 16: move it to 16.5 (a pixel centre column).
    sq[[0, 3], 0] += 0.5 / 32
    a = render_mesh((sq, [[0, 1, 2, 3]]), cam2, algorithm="abuffer", dtype=float)[..., 3]
    np.testing.assert_allclose(a[10:50, 16], 0.5, atol=1e-6)
    np.testing.assert_allclose(a[10:50, 17:60], 1.0, atol=1e-6)
    np.testing.assert_allclose(a[10:50, :16], 0.0, atol=1e-6)
    # Per-vertex opacity is interpolated: constant per square gives the per-face result.
    per_vertex = render_mesh(
        mesh, cam, algorithm="abuffer", ambient=1.0, diffuse=0.0, opacity=[0.5] * 4 + [1.0] * 4, dtype=float
    )
    np.testing.assert_allclose(per_vertex, img, atol=1e-6)
    with pytest.raises(ValueError):
        render_mesh(mesh, cam, algorithm="abuffer", opacity=[0.5])
    with pytest.raises(ValueError):
        render_mesh(mesh, cam, algorithm="abuffer", opacity=1.5)
    with pytest.raises(ValueError):
        render_mesh(mesh, cam, algorithm="abuffer", shading="phong")


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_raytraced_depth_and_image_match_the_zbuffer(shading):
    v, f = sphere_pair()
    cam = Camera(position=(1.5, 1.2, 3.5), target=(0.3, 0.1, 0), width=80, height=64)
    ref = render_mesh((v, f), cam, return_buffers=True, shading=shading)
    got = render_mesh((v, f), cam, return_buffers=True, shading=shading, algorithm="raytrace", shadows=False)
    ties, others = visibility_differences(got.face_id, got.depth, ref.face_id, ref.depth)
    covered = (ref.face_id >= 0).sum()
    # Rays and the rasterizer's fill rule disagree only on pixel centres within rounding of an edge.
    assert others <= 0.003 * covered + 2 and ties <= 0.01 * covered
    same = (got.face_id == ref.face_id) & (ref.face_id >= 0)
    np.testing.assert_allclose(got.depth[same], ref.depth[same], atol=1e-5, rtol=0)
    diff = np.abs(got.image[same].astype(int) - ref.image[same].astype(int))
    assert diff.max() <= (0 if shading == "flat" else 3)


def test_raytraced_shadows_and_analytic_sphere():
    # A ground square under a sphere, the sun straight above: the shadow is the sphere's disc.
    ground = np.array([[-3, 0, -3], [-3, 0, 3], [3, 0, 3], [3, 0, -3]], float)
    scene = shapekit.RayScene([(ground, [[0, 1, 2, 3]])])
    sphere = scene.add_sphere(1.0, center=(0, 1.5, 0))
    cam = Camera(
        position=(0, 8, 0.001), target=(0, 0, 0), up=(0, 0, -1), ortho_height=8.0, width=80, height=80, near=1, far=20
    )
    sun = DirectionalLight(direction=(0, -1, 0))
    res = render_mesh(
        scene, cam, algorithm="raytrace", lights=[sun], ambient=0.2, diffuse=0.8, return_buffers=True, dtype=float
    )
    # The disc of radius 1 seen from above: 10 px per unit, area pi * 100 pixels.
    ids = np.asarray(scene.intersect(*shapekit.rendering.primary_rays(cam)).mesh_id).reshape(80, 80)
    assert abs((ids == sphere).sum() - np.pi * 100) < 12
    # Ground pixels right around the sphere's footprint are in its shadow: ambient only.
    ground_px = ids == 0
    rows, cols = np.mgrid[0:80, 0:80]
    r = np.hypot(cols + 0.5 - 40, rows + 0.5 - 40) / 10
    assert ground_px[r < 0.9].sum() == 0  # hidden under the sphere from above
    lit = render_mesh(
        scene, cam, algorithm="raytrace", lights=[sun], ambient=0.2, diffuse=0.8, dtype=float, shadows=False
    )
    np.testing.assert_allclose(res.image[ground_px & (r > 1.2)], lit[ground_px & (r > 1.2)], atol=1e-6)
    top = ids == sphere
    assert (ground_px & (r > 1.2)).sum() > 1000
    # Lambert on the analytic normal: base * (ambient + diffuse * N.L), N.L = n_y.
    expected = 0.8 * (0.2 + 0.8 * np.maximum(res.normal[top][:, 1], 0))
    np.testing.assert_allclose(res.image[top][:, 0], expected, atol=1e-6)
    # Tilt the sun: the shadow falls beside the sphere, on lit ground only ambient remains.
    tilted = DirectionalLight(direction=(1, -1, 0))
    shadowed = render_mesh(scene, cam, algorithm="raytrace", lights=[tilted], ambient=0.2, diffuse=0.8, dtype=float)
    spot = ground_px & (np.hypot(cols + 0.5 - 40 - 15, rows + 0.5 - 40) < 4)
    assert spot.sum() > 20
    np.testing.assert_allclose(shadowed[spot], 0.2 * 0.8, atol=1e-6)
    with pytest.raises(ValueError):
        render_mesh(scene, cam)  # a RayScene needs algorithm="raytrace"


# ------------------------------------------------------------------------- golden images
GOLDEN = Path(__file__).parent / "data" / "golden"


def golden_scenes():
    cube = (
        np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float),
        np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [2, 3, 7, 6], [1, 2, 6, 5], [0, 4, 7, 3]]),
    )
    cube_cam = Camera(position=(2.2, 1.8, 2.6), target=(0.5, 0.5, 0.5), width=48, height=48)
    sphere_cam = Camera(position=(1.5, 1.2, 3.5), target=(0.3, 0.1, 0), width=64, height=48)
    lights = [DirectionalLight(direction=(-1, -1.5, -2)), PointLight(position=(3, 4, 5), intensity=0.3)]
    yield "cube_flat", lambda: render_mesh(cube, cube_cam, shading="flat", lights=lights)
    for shading in ("flat", "gouraud", "phong"):
        yield (
            f"spheres_{shading}",
            lambda s=shading: render_mesh(sphere_pair(), sphere_cam, shading=s, lights=lights, specular=0.4),
        )
    yield (
        "spheres_abuffer",
        lambda: render_mesh(
            sphere_pair(), sphere_cam, algorithm="abuffer", shading="gouraud", lights=lights, opacity=0.6
        ),
    )
    # The defaults: framed by the camera, three-point lights, Phong with normals split at 30
    # degrees (hard box edges, smooth cylinder side), anti-aliased by 3 x 3 supersampling.
    part = primitives.cylinder(0.5, 1.2, resolution=24)
    yield "box_default", lambda: render_mesh(primitives.box((1.0, 0.6, 0.4)), samples=3)
    yield "cylinder_default", lambda: render_mesh(part, samples=3)


def regenerate_golden_images():
    """Write every golden scene's picture into tests/data/golden (make golden): after a change
    to rendering that is meant to change pictures, look at the new ones before committing."""
    from PIL import Image

    for name, make in golden_scenes():
        Image.fromarray(make()).save(GOLDEN / f"{name}.png")
        print(f"wrote {GOLDEN / name}.png")


@pytest.mark.parametrize("name,make", list(golden_scenes()), ids=[n for n, _ in golden_scenes()])
def test_golden_images(name, make):
    Image = pytest.importorskip("PIL.Image")
    got = make().astype(int)
    expected = np.asarray(Image.open(GOLDEN / f"{name}.png")).astype(int)
    assert got.shape == expected.shape
    diff = np.abs(got - expected)
    # Tolerance: rounding of the shading (1 level) anywhere; more only on a few pixels where two
    # surfaces tie in depth. Ties lie along curves one pixel wide (silhouettes, intersections),
    # so the pixels off by more than a level are at most 0.2 % of the image and never fill a
    # 2 x 2 block, which a wrongly shaded or missing region would.
    off = (diff > 1).any(axis=-1)
    assert off.sum() <= 0.002 * off.size, f"{off.sum()} pixels differ by more than one level"
    blocks = off[:-1, :-1] & off[1:, :-1] & off[:-1, 1:] & off[1:, 1:]
    assert not blocks.any(), f"a 2 x 2 block of differing pixels at {np.argwhere(blocks)[0].tolist()}"


# ------------------------------------------------------------------------- bad input, show
def test_bad_input_of_the_algorithms(tetrahedron):
    v, f = tetrahedron
    bad = v.copy()
    bad[3, 0] = np.inf
    cam = Camera(width=8, height=8)
    for algorithm in ALGORITHMS:
        with pytest.raises(ValueError, match="vertex 3"):
            render_mesh((bad, f), cam, algorithm=algorithm)
    with pytest.raises(ValueError, match="algorithm"):
        render_mesh((v, f), cam, algorithm="zbufer")
    with pytest.raises(ValueError, match="near"):
        Camera(near=0.0, far=10)  # the eye on (inside) the near plane
    with pytest.raises(ValueError, match="parallel"):
        Camera(position=(0, 5, 0), target=(0, 0, 0), up=(0, 2, 0))
    with pytest.raises(ValueError, match="width"):
        Camera(width=0)
    with pytest.raises(ValueError):
        _core.render.visible_surface("warnock", np.zeros((3, 4)), np.zeros((1, 3), np.int32), None, None, 0, 8)
    with pytest.raises(ValueError, match="algorithm"):
        _core.render.visible_surface("sorting", np.zeros((3, 4)), np.zeros((1, 3), np.int32), None, None, 8, 8)
    with pytest.raises(ValueError, match="out of range"):
        _core.render.BspTree(v, np.array([[0, 1, 7]], np.int32))


def test_show_displays_inline_or_explains(monkeypatch, tetrahedron):
    img = render_mesh(tetrahedron, Camera(width=16, height=16))
    IPython = pytest.importorskip("IPython")
    import IPython.display as display_module

    shown = []
    monkeypatch.setattr(IPython, "get_ipython", lambda: object())
    monkeypatch.setattr(display_module, "display", lambda obj: shown.append(obj))
    out = shapekit.show(img)
    assert shown == [out] and out.data[:8] == b"\x89PNG\r\n\x1a\n"
    monkeypatch.setattr(IPython, "get_ipython", lambda: None)
    with pytest.raises(RuntimeError, match="save_png"):
        shapekit.show(img)


@pytest.mark.parametrize("cull", [True, False])
def test_abuffer_colours_match_the_numpy_reference(cull):
    v, f = sphere_pair()
    cam = Camera(position=(1.5, 1.2, 3.5), target=(0.3, 0.1, 0), width=48, height=40)
    tris = np.asarray(f, np.int32)
    rng = np.random.default_rng(5)
    rgba = np.c_[rng.uniform(0, 1, (len(v), 3)), rng.uniform(0.2, 0.9, len(v))]
    with shapekit.checked(False):
        got = rasterize(cam, v, tris, None, rgba, cull_backfaces=cull, algorithm="abuffer")
    exp = ref.abuffer(cam.to_clip(v), tris, None, rgba, cam.width, cam.height, cull_backfaces=cull)
    np.testing.assert_allclose(got.rgba, exp["rgba"], atol=1e-5, rtol=0)
    assert got.stats["max_fragments"] >= (2 if cull else 4)
    edge = (got.rgba[..., 3] > 0) & (got.rgba[..., 3] < 1)
    assert edge.sum() > 50  # anti-aliased silhouettes and see-through overlaps


def test_raytraced_analytic_quadric_renders_directly():
    # A cylinder x^2 + y^2 = 0.5^2 along z, clipped to |z| <= 1, seen from the side (+x) by an
    # orthographic camera: its image is a 1 x 2 rectangle (10 px per unit).
    scene = shapekit.RayScene()
    scene.add_quadric([1, 1, 0, 0, 0, 0, 0, 0, 0, -0.25], (-0.5, -0.5, -1), (0.5, 0.5, 1))
    cam = Camera(
        position=(5, 0, 0), target=(0, 0, 0), up=(0, 0, 1), ortho_height=4.0, width=40, height=40, near=1, far=10
    )
    res = render_mesh(scene, cam, algorithm="raytrace", return_buffers=True, dtype=float)
    hit = res.face_id >= 0
    assert abs(hit.sum() - 10 * 20) <= 2 * (10 + 20)  # boundary pixels only
    rows, cols = np.nonzero(hit)
    assert cols.min() >= 14 and cols.max() <= 25 and rows.min() >= 9 and rows.max() <= 30
    # Headlight on the gradient normal: brightest where the normal faces the camera (+x).
    centre = res.image[20, 19:21, 0].mean()
    assert centre > res.image[20, 15, 0] and centre > res.image[20, 24, 0]


def test_csg_tree_ray_casting_matches_the_rasterized_exact_result():
    # The seeds' CSG display by ray casting: no polygons of the result are made. Its image must
    # show the surfaces the z-buffer shows for the exactly evaluated mesh.
    from shapekit import csg

    tree = csg.Tree(
        csg.Primitive("box", size=2.0) - csg.Primitive("cylinder", radius=0.6, height=3.0, resolution=48)
        | csg.Primitive("icosphere", level=3, radius=0.6, center=(0, 0, 1.2))
    )
    camera = shapekit.Camera(position=(2.5, 3.5, 4.0), target=(0, 0, 0.2), width=96, height=72)
    cast = shapekit.render(tree, camera, algorithm="raytrace", return_buffers=True)
    exact = shapekit.render(tree.evaluate(), camera, return_buffers=True)
    cast_hit, exact_hit = cast.face_id >= 0, exact.face_id >= 0
    assert cast_hit.sum() > 0.15 * cast_hit.size
    assert (cast_hit != exact_hit).sum() <= 0.01 * exact_hit.sum()  # silhouette pixels only
    both = cast_hit & exact_hit
    depth_cast = camera.linear_depth(cast.depth[both])
    depth_exact = camera.linear_depth(exact.depth[both])
    assert np.median(np.abs(depth_cast - depth_exact)) < 1e-6
    assert np.mean(np.abs(depth_cast - depth_exact) < 1e-4) > 0.98
    # The drilled hole shows the cylinder's inside: its normals face the viewer.
    normals = cast.normal[cast_hit]
    forward = camera.forward
    assert np.all(normals @ forward <= 1e-9)
    assert np.abs(cast.image.astype(int) - exact.image.astype(int)).mean() < 12
    with pytest.raises(ValueError, match="raytrace"):
        shapekit.render(tree, camera)


@pytest.mark.parametrize(
    "name, value", [("specular", math.nan), ("ambient", -5.0), ("diffuse", math.inf), ("shininess", -1.0)]
)
def test_shading_coefficients_must_be_finite_and_non_negative(name, value):
    from shapekit.primitives import icosphere

    with pytest.raises(ValueError, match=name):
        render_mesh(icosphere(1), Camera(width=8, height=8), **{name: value})


def test_camera_refuses_a_depth_range_without_resolution():
    with pytest.raises(ValueError, match="far / near"):
        Camera(near=1e-300)
    Camera(near=1e-9, far=100.0)  # a ratio of 1e11 is still accepted


# ------------------------------------------------------------------------- the course texts' conventions
def test_phong_reflection_vector_and_blinn_half_vector_by_hand():
    """A square facing +z seen straight down by an orthographic camera, lit from L = (0.6, 0, 0.8):
    R = 2 (N.L) N - L = (-0.6, 0, 0.8), so Phong's (R.V)^2 = 0.8² = 0.64; Blinn's half vector
    H = (0.6, 0, 1.8) / |.|, (N.H)^2 = 1.8² / 3.6 = 0.9."""
    square = (np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float), [[0, 1, 2, 3]])
    cam = Camera(position=(0, 0, 5), target=(0, 0, 0), ortho_height=1.0, width=8, height=8)
    light = DirectionalLight(direction=(-0.6, 0, -0.8))
    for model, expected in (("phong", 0.64), ("blinn", 0.9)):
        for shading in ("flat", "gouraud", "phong"):
            img = render_mesh(
                square,
                cam,
                shading=shading,
                lights=[light],
                ambient=0.0,
                diffuse=0.0,
                specular=1.0,
                shininess=2.0,
                specular_model=model,
                dtype=float,
            )
            np.testing.assert_allclose(img, expected, rtol=1e-6)
    # Beside the mirror direction Phong's highlight falls off faster than Blinn's for the same n.
    n, points = np.array([[0, 0, 1.0]]), np.zeros((1, 3))
    # With V at angle delta from R: (R.V)^8 = cos(delta)^8, (N.H)^8 = cos(delta / 2)^8.
    mirror = math.atan2(0.6, 0.8)
    for delta in (0.3, 0.6):
        v = np.array([-np.sin(mirror + delta), 0, np.cos(mirror + delta)])
        p = ref.shade(np.ones((1, 3)), n, points, None, -v, [light], 0.0, 0.0, 1.0, 8.0, specular_model="phong")
        b = ref.shade(np.ones((1, 3)), n, points, None, -v, [light], 0.0, 0.0, 1.0, 8.0, specular_model="blinn")
        assert p[0, 0] == pytest.approx(np.cos(delta) ** 8) and b[0, 0] == pytest.approx(np.cos(delta / 2) ** 8)
        got = shapekit.rendering._shade(
            np.ones(3), n, points, None, -v, [light], 0.0, 0.0, 1.0, 8.0, specular_model="phong"
        )
        np.testing.assert_allclose(got, p, rtol=1e-12)
    with pytest.raises(ValueError, match="specular_model"):
        render_mesh(square, cam, specular_model="cook-torrance")


def test_phong_model_matches_its_reference_on_a_sphere():
    v, f = icosphere(3)
    cam = Camera(position=(1.5, 1.0, 3.0), target=(0, 0, 0), width=64, height=64)
    lights = [DirectionalLight(direction=(-1, -1, -2)), PointLight(position=(2, 3, 4), intensity=0.5)]
    with shapekit.checked():  # every shading call is compared with reference.rendering.shade
        for shading in ("flat", "gouraud", "phong"):
            phong = render_mesh(
                (v, f),
                cam,
                shading=shading,
                lights=lights,
                specular=0.6,
                shininess=16,
                specular_model="phong",
                dtype=float,
            )
            blinn = render_mesh((v, f), cam, shading=shading, lights=lights, specular=0.6, shininess=16, dtype=float)
            assert np.abs(phong - blinn).max() > 0.05  # the two highlights differ


def test_unit_depth_is_the_texts_zbuffer():
    """The text's depth buffer: cleared to 0 (back), 1 at the front plane, larger wins. Ours in
    NDC (smaller wins) gives the same surfaces, and unit_depth its depths."""
    v, f = sphere_pair()
    cam = Camera(position=(1.5, 1.2, 3.5), target=(0.3, 0.1, 0), width=64, height=48, near=1.0, far=8.0)
    ours = rasterize(cam, v, f)
    text = ref.text_zbuffer(cam.to_clip(v), f, cam.width, cam.height)
    drawn = ours.face >= 0
    np.testing.assert_array_equal(drawn, text["face"] >= 0)
    np.testing.assert_allclose(ours.unit_depth, text["depth"], atol=1e-6)
    assert (ours.face != text["face"]).mean() < 0.002  # only depth ties along the intersection curve
    assert ours.unit_depth[~drawn].max() == 0 and 0 < ours.unit_depth[drawn].min() <= ours.unit_depth.max() < 1
    # The near plane maps to 1 and the far plane to 0.
    on_planes = np.array([[0.3, 0.1, 3.5 - 1.0], [0.3, 0.1, 3.5 - 8.0]])
    flat = Camera(position=(0.3, 0.1, 3.5), target=(0.3, 0.1, 0), width=8, height=8, near=1.0, far=8.0)
    np.testing.assert_allclose(shapekit.rendering.unit_depth(flat.project(on_planes)[:, 2]), [1, 0], atol=1e-6)
    res = render_mesh((v, f), cam, return_buffers=True)
    np.testing.assert_array_equal(res.unit_depth, shapekit.rendering.unit_depth(res.depth))


if __name__ == "__main__" and sys.argv[1:] == ["--regenerate-golden"]:
    regenerate_golden_images()


# ------------------------------------------------------------------------- defaults
def _corner_normals_by_loops(mesh, feature_angle):
    """Reference: for every corner, the area-weighted mean over the faces at its vertex within
    the angle of its own face, by plain loops."""
    v, off, idx = mesh.vertices, mesh.face_offsets, mesh.face_indices
    faces = [idx[off[f] : off[f + 1]] for f in range(len(off) - 1)]
    newell = []
    for face in faces:
        p = v[face] - v[face[0]]
        newell.append(0.5 * sum(np.cross(p[i], p[(i + 1) % len(p)]) for i in range(len(p))))
    unit = [n / np.linalg.norm(n) for n in newell]
    at_vertex = {}
    for f, face in enumerate(faces):
        for c in face:
            at_vertex.setdefault(int(c), []).append(f)
    out = []
    for f, face in enumerate(faces):
        for c in face:
            total = sum(
                newell[g]
                for g in at_vertex[int(c)]
                if np.dot(unit[f], unit[g]) >= math.cos(math.radians(feature_angle)) - 1e-12
            )
            out.append(total / np.linalg.norm(total))
    return np.array(out)


def test_corner_normals_split_at_the_feature_angle():
    box = primitives.box((1.0, 2.0, 0.5))
    np.testing.assert_allclose(
        corner_normals(box, 30.0),
        box.face_normals()[np.repeat(np.arange(box.n_faces), np.diff(box.face_offsets))],
        atol=1e-12,
    )
    part = primitives.cylinder(0.5, 1.0, resolution=12)
    for angle in (0.0, 20.0, 45.0, 120.0, 180.0):
        np.testing.assert_allclose(corner_normals(part, angle), _corner_normals_by_loops(part, angle), atol=1e-12)
    sphere = primitives.icosphere(3)
    np.testing.assert_allclose(
        corner_normals(sphere, 180.0), sphere.vertex_normals("area")[sphere.face_indices], atol=1e-12
    )
    with pytest.raises(ValueError, match="feature_angle"):
        corner_normals(box, 200)
    # Whether any corner leaves its vertex normal (the renderer splits the vertices only then).
    from shapekit.rendering.shading import _corner_normals_and_split

    assert [
        _corner_normals_and_split(m, a)[1] for m, a in ((sphere, 30.0), (sphere, 0.0), (box, 30.0), (box, 180.0))
    ] == [
        False,
        True,
        True,
        False,
    ]


@pytest.mark.parametrize("name", ["fandisk.obj", "spot_quadrangulated.obj", "armadillo.obj"])
def test_corner_normals_match_the_reference_on_shared_meshes(name):
    """The C++ corner normals against the numpy reference's sums (shapekit.reference.mesh) on a
    CAD part with creases, a quad mesh and a scan, at several angles and moved far from the
    origin; the corners whose terms cancel are left out, as checked mode leaves them."""
    from shapekit.reference import mesh as reference

    path = shared_path("meshes", name)
    mesh = shapekit.load(path)
    for offset in (0.0, 1e6):
        moved = shapekit.Mesh(mesh.vertices + offset, mesh.faces)
        faces = (moved.face_offsets, moved.face_indices)
        for angle in (0.0, 30.0, 60.0, 180.0):
            sums, sizes = reference.corner_normal_sums(moved.vertices, faces, angle)
            settled = (sizes == 0) | (np.abs(sums).max(axis=1) > 1e-6 * sizes)
            expected = reference.corner_normals(moved.vertices, faces, angle)
            got = corner_normals(moved, angle)
            assert settled.mean() > 0.999
            np.testing.assert_allclose(got[settled], expected[settled], atol=1e-9, err_msg=f"{name} {offset} {angle}")


def test_phong_keeps_the_edges_of_a_box_hard():
    box = primitives.box()
    cam = Camera(position=(2.0, 1.6, 2.4), width=64, height=64)
    lights = [DirectionalLight(direction=(-0.3, -1.0, -0.5))]
    split = render_mesh(box, cam, shading="phong", lights=lights, return_buffers=True)
    flat = render_mesh(box, cam, shading="flat", lights=lights, return_buffers=True)
    np.testing.assert_array_equal(split.face_id, flat.face_id)
    # Each face of a box is planar and lit by a directional light: one colour per face, as flat.
    for face in np.unique(split.face_id[split.face_id >= 0]):
        colours = split.image[split.face_id == face].astype(int)
        assert np.ptp(colours, axis=0).max() <= 1, face
        np.testing.assert_allclose(split.normal[split.face_id == face], flat.normal[flat.face_id == face], atol=1e-6)
    smooth = render_mesh(box, cam, shading="phong", lights=lights, feature_angle=None, return_buffers=True)
    largest = np.bincount(smooth.face_id[smooth.face_id >= 0]).argmax()
    assert np.ptp(smooth.image[smooth.face_id == largest].astype(int), axis=0).max() > 10  # blurred across edges


def test_default_camera_frames_the_whole_object():
    for mesh in (primitives.box((1.0, 0.6, 0.4), center=(40.0, -7.0, 3.0)), primitives.icosphere(2, radius=1e-3)):
        result = render_mesh(mesh, return_buffers=True)
        covered = result.face_id >= 0
        assert result.image.shape == (256, 256, 3)
        assert covered.mean() > 0.1
        border = np.concatenate([covered[0], covered[-1], covered[:, 0], covered[:, -1]])
        assert not border.any()
    cam = Camera.framing(primitives.box().vertices)
    rig = three_point_lights(cam)
    assert [light.intensity for light in rig] == [0.8, 0.35, 0.45]
    # The key light shines away from the camera, the back light towards it.
    assert np.dot(rig[0].direction, cam.forward) > 0 and np.dot(rig[2].direction, cam.forward) < 0


def test_supersampling_is_the_mean_of_the_fine_render():
    tri = (np.array([[-0.8, -0.7, 0.0], [0.9, -0.5, 0.0], [0.1, 0.8, 0.0]]), [[0, 1, 2]])
    cam = Camera(position=(0, 0, 3), width=40, height=30)
    kwargs = dict(shading="flat", lights=[DirectionalLight(direction=(0, 0, -1))], dtype=float)
    smooth = render_mesh(tri, cam, samples=4, **kwargs)
    fine = render_mesh(tri, Camera(position=(0, 0, 3), width=160, height=120), **kwargs)
    np.testing.assert_allclose(smooth, fine.reshape(30, 4, 40, 4, 3).mean(axis=(1, 3)), atol=1e-6)
    values = np.unique(np.round(smooth[..., 0], 6))
    assert len(values) > 4  # edge pixels between the triangle's colour and the background
    result = render_mesh(tri, cam, samples=3, return_buffers=True, **kwargs)
    centres = render_mesh(tri, cam, return_buffers=True, **kwargs)
    np.testing.assert_array_equal(result.face_id, centres.face_id)  # odd samples: the centre sample
    with pytest.raises(ValueError, match="samples"):
        render_mesh(tri, cam, samples=0)


def test_warnings_name_what_went_wrong():
    box = primitives.box()
    away = Camera(position=(0, 0, 5), target=(0, 0, 10))
    with pytest.warns(RuntimeWarning, match=r"nothing is in view of the camera .*camera=None frames the object"):
        render_mesh(box, away)
    cam = Camera(position=(2, 2, 3))
    with pytest.warns(RuntimeWarning, match="only the ambient term"):
        image = render_mesh(box, cam, lights=[], shading="flat")
    assert len(np.unique(image[render_mesh(box, cam, return_buffers=True).face_id >= 0], axis=0)) == 1
    with pytest.warns(RuntimeWarning, match="renders black"):
        render_mesh(box, cam, lights=[], ambient=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        render_mesh(box, cam)  # nothing to say
    with pytest.raises(TypeError, match="needs a camera"):
        render_mesh(shapekit.RayScene(box))


# ------------------------------------------------------------------------- notebook pictures
def _decoded(png):
    Image = pytest.importorskip("PIL.Image")
    import io

    return np.asarray(Image.open(io.BytesIO(png)))


def test_notebook_pictures_of_each_type():
    from shapekit.rendering import picture, render_points

    box = primitives.box()
    assert box._repr_png_().startswith(b"\x89PNG")
    np.testing.assert_array_equal(_decoded(box._repr_png_()), render_mesh(box, samples=2))
    result = render_mesh(box, return_buffers=True)
    np.testing.assert_array_equal(_decoded(result._repr_png_()), result.image)
    np.testing.assert_array_equal(_decoded(picture((box.vertices, box.faces))), _decoded(box._repr_png_()))
    assert shapekit.Mesh(np.zeros((3, 3)), np.zeros((0, 3), int))._repr_png_() is None
    cloud = shapekit.pointcloud.sample_mesh(primitives.icosphere(3), 3000, seed=1)
    np.testing.assert_array_equal(_decoded(cloud._repr_png_()), render_points(cloud.points, normals=cloud.normals))
    sphere = shapekit.volume.sphere(1.0, voxel_size=0.1)
    np.testing.assert_array_equal(_decoded(sphere._repr_png_()), _decoded(sphere.to_mesh()._repr_png_()))
    with pytest.raises(TypeError, match="cannot picture a object"):
        picture(object())


def test_point_splats_keep_the_nearest_point():
    from shapekit.rendering import render_points

    cam = Camera(position=(0, 0, 5), width=32, height=32, fov_y=math.radians(30))
    near, far = [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]
    image = render_points([far, near], cam, colors=[[0, 0, 255], [255, 0, 0]], point_size=3)
    x, y, _ = cam.project([near])[0]
    block = image[int(y) - 1 : int(y) + 2, int(x) - 1 : int(x) + 2]
    assert block.shape == (3, 3, 3)
    # Nearer is brighter by depth shading; the red point wins every pixel of its splat.
    assert (block[..., 0] > 0).all() and (block[..., 2] == 0).all()
    assert (image.reshape(-1, 3) != 255).any(axis=1).sum() == 9
    with pytest.raises(ValueError, match="points must have shape"):
        render_points(np.zeros((0, 3)))


# ------------------------------------------------------------------------- wireframes
def test_wireframe_hides_exactly_the_edges_between_back_faces():
    from shapekit.rendering import wireframe

    cube = shapekit.Mesh(
        np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float),
        [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [2, 3, 7, 6], [1, 2, 6, 5], [0, 4, 7, 3]],
    )
    cam = Camera(position=(2.6, 2.1, 3.0), target=(0.5, 0.5, 0.5), width=160, height=160)
    image, seen = wireframe(cube, cam, return_visibility=True)
    edges = shapekit.graph.edges(cube)
    # A convex solid: an edge is hidden exactly when both faces along it face away.
    back = back_faces(cube, cam)
    faces = [set(f) for f in cube.faces.tolist()]
    hidden = np.array([all(back[i] for i, f in enumerate(faces) if {int(u), int(w)} <= f) for u, w in edges])
    assert hidden.sum() == 3
    assert (seen[hidden] < 0.2).all() and (seen[~hidden] > 0.97).all()
    midpoints = cam.project(cube.vertices[edges].mean(axis=1))
    ink = (image == 0).all(axis=2)
    drawn = np.array([ink[int(y) - 1 : int(y) + 2, int(x) - 1 : int(x) + 2].any() for x, y, _ in midpoints])
    np.testing.assert_array_equal(drawn, ~hidden)
    everything, seen_all = wireframe(cube, cam, hidden="show", return_visibility=True)
    np.testing.assert_array_equal(seen_all, 1.0)
    assert (everything == 0).all(axis=2).sum() > (image == 0).all(axis=2).sum()
    dashed = wireframe(cube, cam, hidden="dashed", hidden_color=(1.0, 0.0, 0.0))
    assert ((dashed[..., 0] == 255) & (dashed[..., 1] == 0)).any()  # hidden parts in red dashes
    with pytest.raises(ValueError, match="hidden must be"):
        wireframe(cube, cam, hidden="maybe")


def test_wireframe_clips_edges_at_the_near_plane():
    from shapekit.rendering import wireframe

    room = primitives.box((10.0, 10.0, 10.0))
    inside = Camera(position=(0.5, 0.2, 0.3), target=(3.0, 0.0, 0.0), width=64, height=64)
    image, seen = wireframe(room, inside, return_visibility=True)
    assert (image == 0).all(axis=2).sum() > 50
    assert np.isfinite(seen).all()


# ------------------------------------------------------------------------- volumes
def test_volume_surface_rendering_matches_the_analytic_sphere():
    from shapekit.rendering import render_volume

    level_set = shapekit.volume.sphere(1.0, voxel_size=0.04)
    cam = Camera(position=(0.4, 0.9, 3.5), width=96, height=96, fov_y=math.radians(40))
    marched = render_volume(level_set, cam, return_buffers=True)
    scene = shapekit.RayScene()
    scene.add_sphere(1.0)
    exact = render_mesh(scene, cam, algorithm="raytrace", return_buffers=True, shadows=False)
    differ = (marched.face_id >= 0) != (exact.face_id >= 0)
    assert differ.sum() <= 0.01 * differ.size
    both = (marched.face_id >= 0) & (exact.face_id >= 0)
    cosine = np.einsum("ij,ij->i", marched.normal[both], exact.normal[both])
    assert np.median(np.degrees(np.arccos(np.clip(cosine, -1, 1)))) < 1.0
    np.testing.assert_allclose(
        cam.linear_depth(marched.depth[both]), cam.linear_depth(exact.depth[both]), atol=0.04
    )  # a voxel


def test_volume_emission_absorption_of_a_uniform_block():
    from shapekit.rendering import render_volume

    n, h, rho = 10, 0.1, 2.0
    fog = shapekit.volume.Volume.from_dense(np.full((n, n, n), rho), voxel_size=h)
    cam = Camera(
        position=(0.45, 0.45, 5.0), target=(0.45, 0.45, 0.0), ortho_height=0.5, width=9, height=9, near=1.0, far=10.0
    )
    for absorption in (0.5, 1.0, 3.0):
        image = render_volume(fog, cam, color=(0.0, 0.0, 0.0), background=(1.0, 1.0, 1.0), absorption=absorption)
        # Trilinear densities: the n voxel centres span (n - 1) h, and past the outermost ones
        # the density falls linearly to the box's faces, which adds 3/8 h on each side.
        transmitted = math.exp(-absorption * rho * (n - 0.25) * h)
        assert abs(int(image[4, 4, 0]) - 255 * transmitted) <= 1.0
    with pytest.raises(ValueError, match="needs a level set"):
        render_volume(fog, cam, mode="surface")


# ------------------------------------------------------------------------- bilinear quads
def test_bilinear_coordinates_invert_the_patch():
    from shapekit import polygons

    rng = np.random.default_rng(4)
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.0]])
    quads = square[None] + rng.uniform(-0.25, 0.25, size=(500, 4, 3))  # convex-ish, twisted out of plane
    uv = rng.random((500, 2))
    points = polygons.bilinear_point(quads, uv)
    np.testing.assert_allclose(polygons.bilinear_coordinates(quads, points), uv, atol=1e-12)
    # The text's formula, corners p0 = a, p1 = b, p3 = c, p2 = d.
    a, b, c, d = (quads[:, k] for k in range(4))
    u, v = uv[:, :1], uv[:, 1:]
    np.testing.assert_allclose(points, (1 - v) * ((1 - u) * a + u * b) + v * ((1 - u) * d + u * c), atol=1e-15)
    np.testing.assert_allclose(polygons.bilinear_coordinates(square, [[0.25, 0.75, 0.0]]), [[0.25, 0.75]])
    # The C++ solver against the numpy reference, off the patch and in 2D too; a degenerate quad gives NaN.
    from shapekit.reference import polygons as reference_polygons

    off_patch = points + rng.normal(scale=0.05, size=points.shape)
    np.testing.assert_allclose(
        polygons.bilinear_coordinates(quads, off_patch),
        reference_polygons.bilinear_coordinates(quads, off_patch, 8),
        atol=1e-12,
    )
    flat = quads[:, :, :2]
    np.testing.assert_allclose(
        polygons.bilinear_coordinates(flat, off_patch[:, :2], iterations=3),
        reference_polygons.bilinear_coordinates(flat, off_patch[:, :2], 3),
        atol=1e-12,
    )
    assert np.isnan(polygons.bilinear_coordinates(np.zeros((4, 3)), [[0.0, 0.0, 0.0]])).all()


@pytest.mark.parametrize("algorithm", ["zbuffer", "scanline", "warnock", "painter", "bsp", "raytrace", "abuffer"])
def test_bilinear_quads_shade_independently_of_the_starting_corner(algorithm):
    v = np.array([[-1, -1, 0], [1, -1, 0], [1.3, 1.1, 0], [-0.8, 0.9, 0.0]])
    colours = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0], [1.0, 1.0, 1.0]])
    cam = Camera(position=(0, 0, 4), width=48, height=48)
    kwargs = dict(
        shading="gouraud",
        lights=[DirectionalLight(direction=(0, 0, -1))],
        ambient=1.0,
        diffuse=0.0,
        dtype=float,
        return_buffers=True,
        algorithm=algorithm,
    )
    images, covered = {}, None
    for start in range(4):
        order = [(start + k) % 4 for k in range(4)]
        mesh = shapekit.Mesh(v, [order])
        mesh.attributes["vertex_colors"] = colours
        for quads in ("bilinear", "triangles"):
            result = render_mesh(mesh, cam, quads=quads, **kwargs)
            images[start, quads] = result.image[..., :3]
            if covered is None:  # the A-buffer's edge pixels blend with the background: inner ones only
                covered = result.image[..., 3] > 0.999 if algorithm == "abuffer" else result.face_id >= 0
    assert covered.sum() > 300
    for start in range(1, 4):
        np.testing.assert_allclose(images[start, "bilinear"][covered], images[0, "bilinear"][covered], atol=1e-5)
    # Split into triangles, the diagonal shows: the two fans disagree.
    assert np.abs(images[1, "triangles"][covered] - images[0, "triangles"][covered]).max() > 0.1
    # Each pixel: the bilinear weights of its centre's (u, v) on the quad.
    from shapekit import polygons

    rows, cols = np.nonzero(covered)
    ndc = np.stack([(cols + 0.5) / 48 * 2 - 1, 1 - (rows + 0.5) / 48 * 2], axis=1)
    plane = cam.position[2] * np.tan(cam.fov_y / 2)
    centres = np.column_stack([ndc * plane, np.zeros(len(ndc))])
    uv = polygons.bilinear_coordinates(np.broadcast_to(v, (len(centres), 4, 3)), centres)
    expected = polygons.bilinear_interpolate(np.broadcast_to(colours, (len(uv), 4, 3)), uv)
    np.testing.assert_allclose(images[0, "bilinear"][covered], expected, atol=2e-3)


def test_bilinear_quads_in_the_abuffer_match_the_reference_and_blend():
    # A translucent quad with per-vertex opacity over an opaque one: fragments take colour and
    # opacity bilinearly from the quad's corners, as the numpy A-buffer computes them.
    front = np.array([[-1, -1, 0.5], [1, -1, 0.5], [1.2, 1.0, 0.5], [-0.9, 1.1, 0.5]])
    back = np.array([[-1.5, -1.5, 0], [1.5, -1.5, 0], [1.5, 1.5, 0], [-1.5, 1.5, 0.0]])
    mesh = shapekit.Mesh(np.concatenate([front, back]), [[0, 1, 2, 3], [4, 5, 6, 7]])
    mesh.attributes["vertex_colors"] = np.array(
        [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0], [1.0, 1.0, 1.0]] + [[0.2, 0.2, 0.2]] * 4
    )
    opacity = np.array([0.2, 0.9, 0.5, 0.7, 1, 1, 1, 1])
    cam = Camera(position=(0, 0, 4), width=40, height=40)
    with shapekit.checked():  # the C++ A-buffer's colours against reference.rendering.abuffer, within 1e-5
        image = render_mesh(
            mesh,
            cam,
            algorithm="abuffer",
            shading="gouraud",
            opacity=opacity,
            quads="bilinear",
            lights=[DirectionalLight(direction=(0, 0, -1))],
            ambient=1.0,
            diffuse=0.0,
            dtype=float,
        )
    flat = render_mesh(
        mesh,
        cam,
        algorithm="abuffer",
        shading="gouraud",
        opacity=opacity,
        lights=[DirectionalLight(direction=(0, 0, -1))],
        ambient=1.0,
        diffuse=0.0,
        dtype=float,
    )
    assert np.abs(image - flat).max() > 0.05  # the fans' diagonal is gone
    # Pixel (20, 20) (its centre at NDC (0.025, -0.025)) sees the front quad at (u, v) over the grey back one.
    from shapekit import polygons

    reach = (cam.position[2] - 0.5) * np.tan(cam.fov_y / 2)
    uv = polygons.bilinear_coordinates(front, [[0.025 * reach, -0.025 * reach, 0.5]])
    weights = polygons.bilinear_interpolate(np.eye(4)[None], uv)[0]
    rgb = weights @ mesh.attributes["vertex_colors"][:4]
    alpha = weights @ opacity[:4]
    expected = alpha * rgb + (1 - alpha) * 0.2
    np.testing.assert_allclose(image[20, 20, :3], expected, atol=1e-4)
    with pytest.raises(ValueError, match="A-buffer only"):
        rasterize(cam, front, [[0, 1, 2]], quads=(np.zeros(1, np.int32), front[None], np.ones((1, 4, 4))))


RENDERING_LAYERS = [
    "camera", "lights", "material", "helpers", "rasterizer", "images", "shading", "bsp", "raytrace",
    "wireframes", "volume", "points", "mesh", "notebook",
]  # fmt: skip


def test_rendering_modules_import_only_the_layers_below_them():
    import ast

    package = Path(shapekit.rendering.__file__).parent
    modules = sorted(p.stem for p in package.glob("*.py") if p.stem != "__init__")
    assert modules == sorted(RENDERING_LAYERS)
    for name in RENDERING_LAYERS:
        tree = ast.parse((package / f"{name}.py").read_text())
        below = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.level == 1}
        assert below <= set(RENDERING_LAYERS[: RENDERING_LAYERS.index(name)]), (name, sorted(below))


def test_material_equals_the_loose_keywords_it_gathers(cube_quads):
    from shapekit.rendering import Material

    cam = Camera(position=(2.5, 2.0, 3.0), target=(0.5, 0.5, 0.5), width=48, height=40)
    lights = [shapekit.DirectionalLight((-0.4, -1.0, -0.6)), shapekit.PointLight((3, 4, 5))]
    loose = dict(color=(0.9, 0.5, 0.2), ambient=0.1, diffuse=0.7, specular=0.6, shininess=12.0, specular_model="phong")
    for shading in ("flat", "gouraud", "phong"):
        by_keywords = render_mesh(cube_quads, cam, shading=shading, lights=lights, **loose)
        by_material = render_mesh(cube_quads, cam, shading=shading, lights=lights, material=Material(**loose))
        np.testing.assert_array_equal(by_material, by_keywords)
    # The default Material is the defaults of the loose keywords.
    np.testing.assert_array_equal(render_mesh(cube_quads, cam, material=Material()), render_mesh(cube_quads, cam))
    # Opacity is the material's too (the A-buffer blends it).
    half = render_mesh(cube_quads, cam, algorithm="abuffer", shading="flat", material=Material(opacity=0.5))
    np.testing.assert_array_equal(half, render_mesh(cube_quads, cam, algorithm="abuffer", shading="flat", opacity=0.5))
    assert 0 < half[..., 3].max() < 255


def test_a_material_of_pure_ambient_light_paints_its_colour(cube_quads):
    from shapekit.rendering import Material

    cam = Camera(position=(2.5, 2.0, 3.0), target=(0.5, 0.5, 0.5), width=32, height=32)
    flat = Material(color=(0.2, 0.6, 1.0), ambient=1.0, diffuse=0.0)
    result = render_mesh(cube_quads, cam, shading="flat", material=flat, return_buffers=True)
    covered = result.face_id >= 0
    assert covered.sum() > 100
    np.testing.assert_array_equal(
        result.image[covered], np.tile(np.round(np.array([0.2, 0.6, 1.0]) * 255), (covered.sum(), 1))
    )


def test_material_and_loose_keywords_together_raise_naming_them(cube_quads):
    from shapekit.rendering import Material, render_points, render_volume

    cam = Camera(position=(2.5, 2.0, 3.0), target=(0.5, 0.5, 0.5), width=16, height=16)
    with pytest.raises(TypeError, match=r"render: pass either material= or the keywords ambient, specular, not both"):
        render_mesh(cube_quads, cam, material=Material(), specular=0.5, ambient=0.2)
    with pytest.raises(TypeError, match=r"material must be a shapekit\.rendering\.Material, got dict"):
        render_mesh(cube_quads, cam, material={"color": (1, 0, 0)})
    with pytest.raises(TypeError, match="render_points: pass either material= or the keywords color"):
        render_points(np.zeros((1, 3)), cam, material=Material(), color=(1, 0, 0))
    with pytest.raises(TypeError, match="render_volume: pass either material= or the keywords diffuse"):
        render_volume(shapekit.volume.sphere(1.0, voxel_size=0.2), cam, material=Material(), diffuse=0.5)


def test_volume_and_point_renders_take_a_material():
    from shapekit.rendering import Material, render_points, render_volume

    ball = shapekit.volume.sphere(1.0, voxel_size=0.1)
    cam = Camera(position=(0, 0, 4), width=32, height=32)
    look = dict(color=(0.3, 0.8, 0.4), ambient=0.3, diffuse=0.6)
    np.testing.assert_array_equal(render_volume(ball, cam, material=Material(**look)), render_volume(ball, cam, **look))
    points = primitives.icosphere(2).vertices
    np.testing.assert_array_equal(
        render_points(points, cam, normals=points, material=Material(**look)),
        render_points(points, cam, normals=points, **look),
    )
