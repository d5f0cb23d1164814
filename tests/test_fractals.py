"""shapekit.fractals: Koch, Sierpinski, pyramid subdivision, terrain and box counting vs known values and the numpy reference."""

import math

import numpy as np
import pytest

import shapekit
from shapekit import fractals
from shapekit.reference import fractals as ref

KOCH_D = math.log(4) / math.log(3)


def shoelace(points):
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def perimeter(points, closed):
    p = np.vstack([points, points[:1]]) if closed else points
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def test_similarity_dimension():
    assert fractals.similarity_dimension(4, 1 / 3) == pytest.approx(KOCH_D)
    assert fractals.similarity_dimension(3, 1 / 2) == pytest.approx(math.log(3) / math.log(2))
    assert fractals.similarity_dimension(4, 1 / 2) == pytest.approx(2.0)
    with pytest.raises(ValueError, match="scale"):
        fractals.similarity_dimension(4, 1.5)


# ------------------------------------------------------------------------------------ Koch
@pytest.mark.parametrize("depth", [0, 1, 2, 5, 7])
def test_koch_curve_counts_length_and_reference(depth):
    curve = fractals.koch_curve(depth)
    assert curve.shape == (4**depth + 1, 2)
    assert perimeter(curve, False) == pytest.approx((4 / 3) ** depth, rel=1e-12)
    np.testing.assert_array_equal(curve[[0, -1]], [[0, 0], [1, 0]])
    np.testing.assert_allclose(curve, ref.koch(np.array([[0.0, 0], [1, 0]]), False, depth), rtol=0, atol=1e-15)
    if depth:
        assert curve[:, 1].min() >= -1e-15 and curve[:, 1].max() == pytest.approx(math.sqrt(3) / 6)


@pytest.mark.parametrize("depth", [0, 1, 3, 6])
def test_snowflake_perimeter_and_area(depth):
    flake = fractals.koch_snowflake(depth, side=2.0)
    assert flake.shape == (3 * 4**depth, 2)
    assert perimeter(flake, True) == pytest.approx(3 * 2.0 * (4 / 3) ** depth, rel=1e-12)
    triangle = math.sqrt(3) / 4 * 2.0**2
    # A_n = A_0 (8/5 - 3/5 (4/9)^n): counter-clockwise, tending to 8/5 of the triangle.
    assert shoelace(flake) == pytest.approx(triangle * (8 / 5 - 3 / 5 * (4 / 9) ** depth), rel=1e-12)
    np.testing.assert_allclose(flake.mean(axis=0), [0, 0], atol=1e-12)


def test_snowflake_area_limit():
    assert shoelace(fractals.koch_snowflake(9)) / (math.sqrt(3) / 4) == pytest.approx(8 / 5, rel=1e-3)


def test_box_counting_koch_curve_gives_its_similarity_dimension():
    curve = fractals.koch_curve(9)
    triadic = fractals.box_counting(curve, 3.0 ** -np.arange(3, 9), polyline=True)
    assert triadic.dimension == pytest.approx(KOCH_D, rel=0.02)
    assert fractals.box_counting(curve, polyline=True).dimension == pytest.approx(KOCH_D, rel=0.025)
    # As a point set (its vertices) at box sizes well above the vertex spacing.
    assert fractals.box_counting(curve, 3.0 ** -np.arange(3, 8)).dimension == pytest.approx(KOCH_D, rel=0.02)


def test_box_counting_known_sets():
    line = np.array([[0.0, 0.0], [1.0, 1.0]])
    result = fractals.box_counting(line, 2.0 ** -np.arange(1, 10), polyline=True)
    assert result.dimension == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_array_equal(result.counts, 2 ** np.arange(1, 10))  # the diagonal crosses corners exactly
    square = np.random.default_rng(0).random((200_000, 2))
    assert fractals.box_counting(square, 2.0 ** -np.arange(1, 7)).dimension == pytest.approx(2.0, abs=0.01)
    cube = np.random.default_rng(1).random((300_000, 3))
    assert fractals.box_counting(cube, 2.0 ** -np.arange(1, 5)).dimension == pytest.approx(3.0, abs=0.02)
    gasket = fractals.sierpinski_triangle(8).vertices[:, :2]
    assert fractals.box_counting(gasket, 2.0 ** -np.arange(2, 8)).dimension == pytest.approx(
        math.log(3) / math.log(2), rel=0.02
    )


def test_box_counting_equals_reference():
    rng = np.random.default_rng(4)
    for dim in (2, 3):
        walk = np.cumsum(rng.normal(size=(3000, dim)), axis=0)
        walk[100] = walk[99]  # a zero-length segment
        walk[200:210] = np.round(walk[200:210])  # vertices on grid lines
        sizes = np.array([0.5, 1.0, 2.0, 3.7, 16.0])
        origin = walk.min(axis=0)
        for closed in (False, True):
            got = fractals.box_counting(walk, sizes, polyline=True, closed=closed)
            np.testing.assert_array_equal(got.counts, ref.box_count_polyline(walk, closed, origin, sizes))
        np.testing.assert_array_equal(
            fractals.box_counting(walk, sizes).counts, ref.box_count_points(walk, origin, sizes)
        )


# ------------------------------------------------------------------------------ Sierpinski
@pytest.mark.parametrize("depth", [0, 1, 4, 7])
def test_sierpinski_triangle_counts_and_area(depth):
    mesh = fractals.sierpinski_triangle(depth)
    assert mesh.n_faces == 3**depth
    report = mesh.topology()
    assert report.area == pytest.approx(math.sqrt(3) / 4 * 0.75**depth, rel=1e-12)
    assert report.n_components == 3**depth and report.euler_characteristic == 3**depth
    points, _ = ref.sierpinski_triangle(np.array([[0, 0, 0], [1, 0, 0], [0.5, math.sqrt(3) / 2, 0]]), depth)
    np.testing.assert_array_equal(mesh.vertices, points)
    assert (mesh.face_normals()[:, 2] > 0).all()


@pytest.mark.parametrize("depth", [0, 1, 3])
def test_sierpinski_tetrahedron_topology(depth):
    mesh = fractals.sierpinski_tetrahedron(depth)
    report = mesh.topology()
    n = 4**depth
    assert mesh.n_faces == 4 * n and report.n_components == n
    assert report.is_closed and report.euler_characteristic == 2 * n
    volume = 1 / (6 * math.sqrt(2))  # regular tetrahedron, unit edge
    assert report.signed_volume == pytest.approx(volume * 0.5**depth, rel=1e-12)


@pytest.mark.parametrize("depth", [0, 1, 2, 4])
def test_pyramid_subdivision_stays_closed_genus_zero(depth):
    mesh = fractals.pyramid_subdivision(depth)
    report = mesh.topology()
    assert mesh.n_faces == 4 * 6**depth
    assert report.is_closed and report.euler_characteristic == 2 and report.genus == 0
    assert report.is_consistently_oriented and len(report.nonmanifold_edges) == 0
    assert report.signed_volume > 0
    points, triangles = ref.pyramid_subdivision(
        fractals.regular_tetrahedron(), np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]]), depth, 1.0
    )
    np.testing.assert_allclose(mesh.vertices, points, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(mesh.face_indices.reshape(-1, 3), triangles)


def test_pyramid_subdivision_of_a_sphere():
    sphere = shapekit.primitives.icosphere(1)
    before = sphere.topology()
    mesh = fractals.pyramid_subdivision(2, sphere, height=0.5)
    report = mesh.topology()
    assert report.is_closed and report.euler_characteristic == before.euler_characteristic
    assert report.n_vertices == mesh.n_vertices and mesh.n_faces == sphere.n_faces * 36
    assert report.signed_volume > before.signed_volume  # pyramids point outwards
    flat = fractals.pyramid_subdivision(1, sphere, height=0.0).topology()
    assert flat.signed_volume == pytest.approx(before.signed_volume, rel=1e-9)


# ----------------------------------------------------------------------------------- terrain
def test_gaussians_match_reference_and_are_standard():
    index = np.arange(200_000, dtype=np.uint64)
    values = shapekit._core.fractals.gaussian(42, index)
    np.testing.assert_allclose(values, ref.gaussian(42, index), rtol=1e-13, atol=1e-15)
    assert abs(values.mean()) < 0.01 and abs(values.std() - 1) < 0.01


def test_midpoint_profile_scaling_and_reference():
    for hurst in (0.3, 0.5, 0.8):
        profiles = np.array([fractals.midpoint_displacement(14, hurst=hurst, seed=s) for s in range(12)])
        lags = 2 ** np.arange(0, 7)
        variance = [np.mean((profiles[:, lag:] - profiles[:, :-lag]) ** 2) for lag in lags]
        slope = np.polyfit(np.log(lags), np.log(variance), 1)[0]
        assert slope / 2 == pytest.approx(hurst, abs=0.06)
    np.testing.assert_allclose(
        fractals.midpoint_displacement(12, hurst=0.7, sigma=2.0, seed=9),
        ref.midpoint_displacement_1d(12, 0.7, 2.0, 9),
        rtol=1e-12,
        atol=1e-12,
    )


@pytest.mark.parametrize("method", ["diamond-square", "midpoint"])
def test_terrain_scaling_seeds_and_reference(method):
    for hurst in (0.3, 0.8):
        z = np.array([fractals.terrain(8, hurst=hurst, seed=s, method=method) for s in range(6)])
        assert z.shape == (6, 257, 257)
        lags = 2 ** np.arange(0, 6)
        variance = [
            np.mean((z[:, :, lag:] - z[:, :, :-lag]) ** 2) + np.mean((z[:, lag:] - z[:, :-lag]) ** 2) for lag in lags
        ]
        slope = np.polyfit(np.log(lags), np.log(variance), 1)[0]
        assert slope / 2 == pytest.approx(hurst, abs=0.12)
    a = fractals.terrain(7, seed=123, method=method)
    np.testing.assert_array_equal(a, fractals.terrain(7, seed=123, method=method))
    assert not np.array_equal(a, fractals.terrain(7, seed=124, method=method))
    np.testing.assert_allclose(a, ref.terrain(7, 0.8, 1.0, 123, method == "diamond-square"), rtol=1e-12, atol=1e-12)


def test_diamond_square_and_midpoint_differ_only_on_edge_midpoints():
    ds, mp = fractals.terrain(1, seed=3), fractals.terrain(1, seed=3, method="midpoint")
    same = np.ones((3, 3), bool)
    same[[0, 1, 1, 2], [1, 0, 2, 1]] = False  # the four edge midpoints
    np.testing.assert_array_equal(ds[same], mp[same])
    assert (ds[~same] != mp[~same]).all()


def test_heightfield_mesh():
    z = fractals.terrain(5, seed=1)
    mesh = fractals.heightfield_mesh(z, size=10.0)
    report = mesh.topology()
    assert mesh.n_vertices == 33 * 33 and mesh.n_faces == 2 * 32 * 32
    assert report.euler_characteristic == 1 and report.n_boundary_loops == 1 and report.is_consistently_oriented
    assert (mesh.face_normals()[:, 2] > 0).all()
    np.testing.assert_allclose(mesh.vertices[:, 2], z.ravel())


# --------------------------------------------------------------------------------- refusals
def test_depth_that_does_not_fit_is_refused_with_an_estimate():
    with pytest.raises(ValueError, match=r"Koch curve would need about .* MiB"):
        fractals.koch_curve(25)
    with pytest.raises(ValueError, match="terrain would need about"):
        fractals.terrain(20)
    with pytest.raises(ValueError, match="pyramid subdivision would need"):
        fractals.pyramid_subdivision(14)
    with pytest.raises(ValueError, match="Sierpinski"):
        fractals.sierpinski_triangle(30)
    with pytest.raises(ValueError, match="MiB"):
        fractals.midpoint_displacement(12, max_bytes=1000)


def test_bad_input():
    with pytest.raises(ValueError, match="depth"):
        fractals.koch_curve(-1)
    with pytest.raises(ValueError, match="roughness"):
        fractals.terrain(3, hurst=1.5)
    with pytest.raises(ValueError, match="not finite"):
        fractals.koch(np.array([[0, 0], [np.nan, 1]]), 2)
    with pytest.raises(ValueError, match="method"):
        fractals.terrain(3, method="perlin")
    with pytest.raises(ValueError, match="seed"):
        fractals.terrain(3, seed=-1)
    with pytest.raises(ValueError, match="point 1 is not finite"):
        fractals.box_counting(np.array([[0, 0], [np.inf, 1]]))
    with pytest.raises(ValueError, match="box size"):
        fractals.box_counting(np.array([[0, 0], [1, 1]]), [0.5, -1])
    with pytest.raises(ValueError, match="positively oriented"):
        fractals.sierpinski_tetrahedron(1, fractals.regular_tetrahedron()[[1, 0, 2, 3]])
    with pytest.raises(ValueError, match="corners"):
        fractals.pyramid_subdivision(1, shapekit.Mesh(np.eye(4, 3), [[0, 1, 2, 3]]))


def test_checked_mode_runs_the_reference():
    with shapekit.checked():
        fractals.koch_snowflake(4)
        fractals.sierpinski_tetrahedron(2)
        fractals.pyramid_subdivision(2)
        fractals.terrain(5, seed=2)
        fractals.box_counting(fractals.koch_curve(5), polyline=True)


# ------------------------------------------------------------------- the text's pyramid fractal
@pytest.mark.parametrize("depth", [0, 1, 2, 5])
def test_pyramid_fractal_inserts_one_point_per_triangle_per_step(depth):
    mesh = fractals.pyramid_fractal(depth)
    faces, vertices = 1, 3
    for _ in range(depth):  # V' = V + F (one point per triangle), F' = 3F
        vertices, faces = vertices + faces, 3 * faces
    assert (mesh.n_vertices, mesh.n_faces) == (vertices, faces)
    points, triangles = ref.pyramid_fractal(fractals._FLAT_TRIANGLE, np.array([[0, 1, 2]]), depth, 1.0, 0.0, 0.0, 0)
    np.testing.assert_allclose(mesh.vertices, points, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(mesh.face_indices.reshape(-1, 3), triangles)
    # the area vectors of a surface sum to those of its boundary: the base triangle's, (0, 0, sqrt(3)/4)
    p = mesh.vertices[mesh.face_indices.reshape(-1, 3)]
    area_vector = 0.5 * np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]).sum(axis=0)
    np.testing.assert_allclose(area_vector, [0, 0, math.sqrt(3) / 4], atol=1e-12)


def test_pyramid_fractal_first_step_raises_a_regular_tetrahedron():
    mesh = fractals.pyramid_fractal(1)
    apex = mesh.vertices[3]
    np.testing.assert_allclose(apex[:2], [0.5, math.sqrt(3) / 6], atol=1e-15)  # over the centroid
    np.testing.assert_allclose(np.linalg.norm(mesh.vertices[:3] - apex, axis=1), 1.0, rtol=1e-12)
    flat = fractals.pyramid_fractal(3, height=0.0)
    assert np.abs(flat.vertices[:, 2]).max() == 0 and flat.topology().area == pytest.approx(math.sqrt(3) / 4, rel=1e-12)


def test_pyramid_fractal_on_a_closed_mesh_stays_closed():
    tetra = shapekit.Mesh(fractals.regular_tetrahedron(), [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
    mesh = fractals.pyramid_fractal(3, tetra, height=0.3)
    report = mesh.topology()
    assert report.is_closed and report.euler_characteristic == 2 and report.is_consistently_oriented
    assert mesh.n_faces == 4 * 27 and mesh.n_vertices == 4 + 4 * (1 + 3 + 9)
    assert report.signed_volume > tetra.topology().signed_volume  # the points go outwards


def test_random_mountain_reproduces_for_a_seed_and_stays_inside_its_triangles():
    a, b = fractals.mountain(4, seed=3), fractals.mountain(4, seed=3)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    assert not np.array_equal(a.vertices, fractals.mountain(4, seed=4).vertices)
    args = (fractals._FLAT_TRIANGLE, np.array([[0, 1, 2]]), 4, 0.6, 0.35, 0.4, 3)
    np.testing.assert_allclose(a.vertices, ref.pyramid_fractal(*args)[0], rtol=1e-11, atol=1e-13)
    # first step: the point projects strictly inside the base triangle, not at its centroid
    one = fractals.pyramid_fractal(1, roughness=0.0, position=1.0, seed=5)
    p = one.vertices[3, :2]
    corners = fractals._FLAT_TRIANGLE[:, :2]
    weights = np.linalg.solve(np.vstack([corners.T, np.ones(3)]), np.append(p, 1.0))
    assert (weights > 0).all() and not np.allclose(weights, 1 / 3)
    rough = fractals.pyramid_fractal(1, roughness=0.5, seed=9).vertices[3]
    np.testing.assert_allclose(rough[:2], [0.5, math.sqrt(3) / 6], atol=1e-15)  # position = 0: over the centroid
    assert rough[2] != pytest.approx(math.sqrt(2 / 3))  # ...at a random height


# ----------------------------------------------------------------------- initiator, generator
@pytest.mark.parametrize("depth", [0, 1, 2, 6])
def test_koch_generator_gives_the_koch_curve_and_the_texts_lengths(depth):
    curve = fractals.generator_curve([[0, 0], [1, 0]], fractals.KOCH_GENERATOR, depth)
    np.testing.assert_allclose(curve, fractals.koch_curve(depth), atol=1e-14)
    assert perimeter(curve, False) == pytest.approx((4 / 3) ** depth, rel=1e-12)  # 1, 4/3, 16/9, ...
    segments = np.linalg.norm(np.diff(curve, axis=0), axis=1)
    np.testing.assert_allclose(segments, 3.0**-depth, rtol=1e-12)  # 1, 1/3, 1/9, ...


def test_generator_dimension_and_any_generator():
    assert fractals.generator_dimension(fractals.KOCH_GENERATOR) == pytest.approx(1.2619, abs=1e-4)
    # the quadratic Koch (Minkowski) generator: 8 segments of a quarter, dimension 3/2
    minkowski = np.array([[0, 0], [1, 0], [1, 1], [2, 1], [2, 0], [2, -1], [3, -1], [3, 0], [4, 0]]) / 4
    assert fractals.generator_dimension(minkowski) == pytest.approx(1.5, rel=1e-12)
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    out = fractals.generator_curve(square, minkowski, 2, closed=True)
    assert out.shape == (4 * 8**2, 2)
    assert abs(shoelace(out)) == pytest.approx(1.0, rel=1e-12)  # area-preserving generator
    np.testing.assert_allclose(out, ref.generator_curve(square, True, minkowski, 2), atol=1e-14)
    assert fractals.self_similar_dimension([0.5, 0.25, 0.25]) == pytest.approx(1.0, rel=1e-9)  # 1/2 + 1/4 + 1/4 = 1
    with pytest.raises(ValueError, match=r"from \(0, 0\) to \(1, 0\)"):
        fractals.generator_curve([[0, 0], [1, 0]], [[0, 0], [0.5, 0.5]], 1)


# ----------------------------------------------------------------- iterated function systems
def test_ifs_sierpinski_points_counts_reference_and_dimension():
    corners = np.array([[0, 0], [1, 0], [0.5, math.sqrt(3) / 2]])
    points = fractals.ifs(fractals.SIERPINSKI_IFS, 6, corners)
    assert points.shape == (3**6 * 3, 2)
    np.testing.assert_allclose(points, ref.ifs_points(corners, fractals.SIERPINSKI_IFS, 6), atol=1e-15)
    # the corners of the depth-6 Sierpinski triangle, which the triangle construction also makes
    tri = fractals.sierpinski_triangle(6).vertices[:, :2]
    assert len(np.unique(np.round(points, 12), axis=0)) == len(np.unique(np.round(tri, 12), axis=0))
    assert fractals.ifs_dimension(fractals.SIERPINSKI_IFS) == pytest.approx(math.log(3) / math.log(2))
    with pytest.raises(ValueError, match="map 0 is not a similarity"):
        fractals.ifs_dimension(fractals.BARNSLEY_FERN)


def test_ifs_recursion_of_a_user_transformation_in_3d():
    rotate = (
        shapekit.transform.rotation_z(math.pi / 2)[:3] * np.array([0.5, 0.5, 0.5, 1])[None, :]
    )  # scale the linear part
    maps = np.stack([rotate, fractals.affine_map(0.5 * np.eye(3), [0, 0, 1])])
    start = np.array([[1.0, 0, 0]])
    points = fractals.ifs(maps, 3, start)
    assert points.shape == (8, 3)
    np.testing.assert_allclose(points[0], [0, -0.125, 0], atol=1e-15)  # three quarter turns at 1/2 scale
    np.testing.assert_allclose(points, ref.ifs_points(start, maps, 3), atol=1e-15)


def test_chaos_game_reference_and_the_attractors_shape():
    points = fractals.chaos_game(fractals.SIERPINSKI_IFS, 20_000, seed=1)
    np.testing.assert_array_equal(
        points, ref.chaos_game(fractals.SIERPINSKI_IFS, np.full(3, 1 / 3), np.zeros(2), 20_000, 20, fractals._seed(1))
    )
    corners = np.array([[0, 0], [1, 0], [0.5, math.sqrt(3) / 2]])
    bary = np.linalg.solve(np.vstack([corners.T, np.ones(3)]), np.vstack([points.T, np.ones(len(points))])).T
    assert (bary > -1e-9).all()  # inside the triangle
    assert (bary.max(axis=1) >= 0.5 - 1e-9).all()  # never in the middle hole
    assert (bary.max(axis=1) < 0.75 - 1e-9).sum() > 0  # ...but everywhere else
    fern = fractals.chaos_game(fractals.BARNSLEY_FERN, 50_000, probabilities=[0.01, 0.85, 0.07, 0.07], seed=2)
    assert fern[:, 0].min() > -2.2 and fern[:, 0].max() < 2.7 and fern[:, 1].min() >= 0 and fern[:, 1].max() < 10
    assert fern[:, 1].max() > 9.5


# ------------------------------------------------------------------------- Mandelbrot, Julia
def at(c, max_iter=200, julia_c=None):
    """The escape count at the single point c (a 1x1 grid centred on it)."""
    b = (c.real - 0.5, c.real + 0.5, c.imag - 0.5, c.imag + 0.5)
    grid = (
        fractals.mandelbrot(1, b, max_iter=max_iter)
        if julia_c is None
        else fractals.julia(julia_c, 1, b, max_iter=max_iter)
    )
    return int(grid[0, 0])


def test_known_points_inside_and_outside_the_mandelbrot_set():
    for inside in (0, -1, -2, 1j, -1j, 0.25, -0.75, -0.1 + 0.1j, -1.75):
        assert at(complex(inside)) == 200, inside
    assert at(1 + 0j) == 3  # 0, 1, 2, 5: |z_3| > 2
    assert at(0.5 + 0j) == 5  # 0, .5, .75, 1.0625, 1.6289, 3.153
    assert at(2 + 2j) == 1 and at(-2.1 + 0j) == 1
    assert at(0.26 + 0j, max_iter=1000) < 1000  # just right of the cusp


def test_mandelbrot_grid_reference_symmetry_and_area():
    counts = fractals.mandelbrot((64, 96), max_iter=50)
    assert counts.shape == (64, 96) and counts.dtype == np.int32
    np.testing.assert_array_equal(counts, ref.escape_time(-2.0, 1.0, -1.5, 1.5, 64, 96, 50, 2.0))
    np.testing.assert_array_equal(counts, counts[::-1])  # conjugate symmetry
    grid = fractals.mandelbrot(600, (-2.0, 0.5, -1.25, 1.25), max_iter=400)
    area = (grid == 400).mean() * 2.5 * 2.5
    assert area == pytest.approx(1.5066, abs=0.02)  # the set's area, ~1.50659


def test_julia_sets():
    disk = fractals.julia(0, 400, (-1.5, 1.5, -1.5, 1.5), max_iter=300)  # z -> z^2: the unit disk
    assert (disk == 300).mean() * 9 == pytest.approx(math.pi, rel=0.02)
    assert at(0j, julia_c=-1) == 200  # 0 -> -1 -> 0 ...
    # the real axis of z^2 - 1 stays bounded on [-phi, phi], phi the golden ratio 1.618...
    assert at(1.6 + 0j, julia_c=-1) == 200 and at(1.7 + 0j, julia_c=-1) == 2  # 1.7 -> 1.89 -> 2.57
    counts = fractals.julia(-0.8 + 0.156j, (60, 80), max_iter=80)
    np.testing.assert_array_equal(counts, counts[::-1, ::-1])  # z and -z have the same orbit
    np.testing.assert_array_equal(counts, ref.escape_time(-1.6, 1.6, -1.6, 1.6, 60, 80, 80, 2.0, -0.8 + 0.156j))


def test_new_systems_refuse_bad_input():
    with pytest.raises(ValueError, match="maps must have shape"):
        fractals.ifs(np.zeros((2, 2, 2)), 1)
    with pytest.raises(ValueError, match="map 1 has a value that is not finite"):
        fractals.ifs(np.stack([fractals.affine_map(), fractals.affine_map(offset=[np.nan, 0])]), 1)
    with pytest.raises(ValueError, match="probability"):
        fractals.chaos_game(fractals.SIERPINSKI_IFS, 10, probabilities=[1, -1, 1])
    with pytest.raises(ValueError, match="one probability per map"):
        fractals.chaos_game(fractals.SIERPINSKI_IFS, 10, probabilities=[1, 1])
    with pytest.raises(ValueError, match="IFS point set would need"):
        fractals.ifs(fractals.SIERPINSKI_IFS, 40)
    with pytest.raises(ValueError, match="x0 < x1"):
        fractals.mandelbrot(10, (1, -1, -1, 1))
    with pytest.raises(ValueError, match="max_iter"):
        fractals.mandelbrot(10, max_iter=0)
    with pytest.raises(ValueError, match="corners"):
        fractals.pyramid_fractal(1, shapekit.Mesh(np.eye(4, 3), [[0, 1, 2, 3]]))
    with pytest.raises(ValueError, match="height must be finite"):
        fractals.pyramid_fractal(1, height=np.inf)
    with pytest.raises(ValueError, match="pyramid fractal would need"):
        fractals.pyramid_fractal(25)


def test_checked_mode_runs_the_new_references():
    with shapekit.checked():
        fractals.mountain(3, seed=1)
        fractals.generator_curve([[0, 0], [1, 0]], fractals.KOCH_GENERATOR, 3)
        fractals.ifs(fractals.SIERPINSKI_IFS, 4)
        fractals.chaos_game(fractals.BARNSLEY_FERN, 1000)
        fractals.mandelbrot(32, max_iter=30)
        fractals.julia(0.3j, 32)
