# Past 800 lines for a reason: one module, shapekit.pointcloud, whose steps (neighbours,
# normals, orientation, outliers, sampling, files, reconstruction) feed each other: the
# reconstruction tests take the scans the sampling and orientation tests check, from shared
# fixtures.
"""Point clouds: neighbours against brute force and scipy, normals against true face normals,
orientation, outliers, simplification, sampling, files and surface reconstruction."""

import math
import warnings

import numpy as np
import pytest
from scipy.spatial import cKDTree

import shapekit
from conftest import run_isolated, shared_path
from shapekit import pointcloud
from shapekit.primitives import box, icosphere
from shapekit.reference import pointcloud as reference


@pytest.fixture(scope="module")
def random_cloud():
    return shapekit.PointCloud(np.random.default_rng(1).random((3000, 3)))


@pytest.fixture(scope="module")
def bunny():
    return shapekit.load(shared_path("meshes", "bunny.off"))


def angles_degrees(a, b):
    return np.degrees(np.arccos(np.clip((a * b).sum(axis=1), -1, 1)))


# ------------------------------------------------------------------ neighbours
def test_knn_equals_brute_force_and_ckdtree(random_cloud):
    queries = np.random.default_rng(2).random((500, 3)) * 1.2 - 0.1
    idx, dist = random_cloud.knn(8, queries)
    ref_idx, ref_dist = reference.knn(random_cloud.points, queries, 8)
    np.testing.assert_allclose(dist, ref_dist, rtol=1e-12, atol=1e-15)
    assert (idx == ref_idx).all()
    scipy_dist, scipy_idx = cKDTree(random_cloud.points).query(queries, 8)
    np.testing.assert_allclose(dist, scipy_dist, rtol=1e-12)
    assert (idx == scipy_idx).all()


def test_knn_of_the_cloud_finds_each_point_first(random_cloud):
    idx, dist = random_cloud.knn(4)
    assert (idx[:, 0] == np.arange(len(random_cloud))).all() and (dist[:, 0] == 0).all()


def test_radius_neighbours_equal_ckdtree(random_cloud):
    queries = random_cloud.points[:300]
    csr, distances = random_cloud.radius_neighbors(0.08, queries)
    expected = cKDTree(random_cloud.points).query_ball_point(queries, 0.08)
    for i, row in enumerate(expected):
        got = csr.row(i)
        assert sorted(got.tolist()) == sorted(row)
        d = distances[csr.offsets[i] : csr.offsets[i + 1]]
        assert (np.diff(d) >= 0).all()
        np.testing.assert_allclose(d, np.linalg.norm(random_cloud.points[got] - queries[i], axis=1), rtol=1e-12)


# ------------------------------------------------------------------ bad input
def test_bad_input_is_named():
    with pytest.raises(ValueError, match="empty"):
        shapekit.PointCloud(np.zeros((0, 3))).knn(1)
    with pytest.raises(ValueError, match="k = 11 is larger than the cloud \\(10 points\\)"):
        shapekit.PointCloud(np.random.default_rng(0).random((10, 3))).knn(11)
    points = np.random.default_rng(0).random((10, 3))
    points[7, 2] = np.nan
    with pytest.raises(ValueError, match="point 7 has a non-finite coordinate"):
        shapekit.PointCloud(points)
    with pytest.raises(ValueError, match="queries: point 1 has a non-finite"):
        shapekit.PointCloud(np.ones((3, 3)) * [1, 2, 3]).knn(1, [[0, 0, 0], [np.inf, 0, 0]])
    with pytest.raises(ValueError, match="need k >= 6"):
        shapekit.PointCloud(np.random.default_rng(0).random((10, 3))).estimate_normals(4, method="jet")
    with pytest.raises(ValueError, match="no normals"):
        shapekit.PointCloud(np.random.default_rng(0).random((10, 3))).orient_normals()
    with pytest.raises(ValueError, match="oriented normals"):
        shapekit.PointCloud(np.random.default_rng(0).random((10, 3))).reconstruct("poisson")


# ------------------------------------------------------------------ normals
def test_pca_normals_equal_the_numpy_reference(random_cloud):
    got = random_cloud.estimate_normals(10).normals
    assert reference.normal_differences(got, reference.pca_normals(random_cloud.points, 10)) == []


@pytest.mark.parametrize("degree", [1, 2, 3])
def test_jet_normals_equal_the_numpy_reference(degree):
    cloud = pointcloud.sample_mesh(icosphere(3), 1500, seed=degree)
    got = cloud.estimate_normals(12, "jet", degree).normals
    assert reference.normal_differences(got, reference.jet_normals(cloud.points, 12, degree)) == []


@pytest.mark.parametrize("name", ["bunny.off", "fertility.off", "rocker-arm.obj"])
@pytest.mark.parametrize("method", ["pca", "jet"])
def test_normals_match_faces_and_point_outward(name, method):
    mesh = shapekit.load(shared_path("meshes", name))
    cloud, faces = pointcloud.sample_mesh(mesh, 100_000, seed=3, return_faces=True)
    true = mesh.face_normals()[faces]
    oriented = cloud.estimate_normals(10, method).orient_normals(10)
    angle = angles_degrees(oriented.normals, true)
    # Unoriented accuracy: the median angle between the lines. The faces' normals jump by a
    # few degrees from face to face and ~10 neighbours span about one face, so 2.5 degrees is
    # what a smooth estimate can reach (measured 1.4 to 2.1).
    assert np.median(np.minimum(angle, 180 - angle)) < 2.5
    # Orientation: (nearly) every normal points outward, as the face it lies on (measured:
    # all but at most 5 in 100000).
    assert (angle < 90).mean() > 0.999


def test_jet_beats_pca_on_a_curved_surface():
    cloud, _faces = pointcloud.sample_mesh(icosphere(6), 20000, "poisson", seed=4, return_faces=True)
    exact = cloud.points / np.linalg.norm(cloud.points, axis=1, keepdims=True)
    errors = {}
    for method in ("pca", "jet"):
        n = cloud.estimate_normals(30, method).orient_normals().normals
        errors[method] = np.median(angles_degrees(n, exact))
    # Against the sphere's exact radial direction (measured: PCA 0.2, jet 0.03 degrees).
    assert errors["jet"] < 0.5 * errors["pca"] and errors["pca"] < 0.5


@pytest.mark.parametrize("name", ["bunny.off", "fertility.off"])
def test_mst_orientation_equals_the_scipy_reference(name):
    # The same minimum spanning forest (Kruskal in C++, scipy's MST here), roots and flips:
    # every normal points the same way, on a closed scan and on two separate clouds at once.
    mesh = shapekit.load(shared_path("meshes", name))
    cloud = pointcloud.sample_mesh(mesh, 3000, seed=8).estimate_normals(12)
    far = shapekit.PointCloud(
        np.vstack([cloud.points, cloud.points + [0, 0, 10 * np.ptp(cloud.points)]]),
        np.vstack([cloud.normals, -cloud.normals]),
    )
    for scan in (cloud, far):
        got = scan.orient_normals(12).normals
        assert reference.orientation_differences(got, reference.orient_normals_mst(scan.points, scan.normals, 12)) == []
    oriented = far.orient_normals(12).normals
    assert np.array_equal(oriented[:3000], oriented[3000:])  # each part rooted at its own top


def _rotation(rotvec):
    """The rotation matrix of an axis-angle vector (Rodrigues' formula)."""
    angle = np.linalg.norm(rotvec)
    x, y, z = np.asarray(rotvec, float) / angle
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def _oriented_scan(mesh, seed, n=30000):
    """The package's defaults on n uniform samples of mesh: the oriented cloud and the fraction
    of its normals pointing the way of the true outward face normals."""
    cloud, faces = pointcloud.sample_mesh(mesh, n, seed=seed, return_faces=True)
    oriented = cloud.estimate_normals().orient_normals()
    return oriented, ((oriented.normals * mesh.face_normals()[faces]).sum(axis=1) > 0).mean()


# Closed genus-0 scans with thin parts: armadillo's ears, fingers and claws, the horse's legs
# and ears, where k-NN neighbourhoods reach across the part and PCA normals turn sideways. More
# meshes and seeds: benchmarks/cases_pointcloud.py (make bench).
@pytest.mark.slow
@pytest.mark.parametrize("name", ["armadillo.obj", "horse_quad.obj"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_default_orientation_of_thin_parts_reconstructs_the_source(name, seed):
    mesh = shapekit.load(shared_path("meshes", name))
    oriented, outward = _oriented_scan(mesh, seed)
    # Measured 0.9987 to 1.0; the rest are single points or clusters of a few where the part is
    # thinner than the sample spacing, whose PCA normals lie nearly in the tangent plane.
    assert outward > 0.998
    topo = oriented.reconstruct("poisson").topology()
    assert (topo.genus, topo.n_components) == (0, 1) and topo.is_closed
    assert topo.signed_volume > 0


def test_orientation_is_outward_where_the_highest_normal_is_sideways():
    # Armadillo turned so that its highest sample lies on a thin claw whose PCA normal is
    # nearly horizontal: turning that one normal up (the former rule) wound 99.9 % of the
    # cloud inward. The extreme points along 26 directions vote outward.
    mesh = shapekit.load(shared_path("meshes", "armadillo.obj"))
    turned = shapekit.Mesh(mesh.vertices @ _rotation([0.8, -0.9, -2.9]).T, mesh.faces)
    oriented, outward = _oriented_scan(turned, seed=0)
    top = np.argmax(oriented.points[:, 2])
    assert abs(oriented.normals[top, 2]) < 0.3
    assert outward > 0.998
    assert oriented.reconstruct("poisson").topology().signed_volume > 0


def _turning(direction):
    """A 4 x 4 transform whose rotation takes +z to the unit ``direction``."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, direction)
    out = np.eye(4)
    if np.linalg.norm(axis) < 1e-12:
        out[:3, :3] = np.eye(3) if direction @ z > 0 else np.diag([1.0, -1.0, -1.0])
    else:
        out[:3, :3] = _rotation(axis / np.linalg.norm(axis) * math.acos(np.clip(direction @ z, -1, 1)))
    return out


def _urchin(radius=0.1, length=1.6):
    """A unit sphere with six thin cones along the axes, their tips at 2.1 from the centre."""
    from shapekit import csg
    from shapekit.primitives import cone

    solid = icosphere(4)
    for direction in np.vstack([np.eye(3), -np.eye(3)]):
        place = _turning(direction)
        place[:3, 3] = direction * (length / 2 + 0.5)
        solid = csg.union(solid, cone(radius, length, 24, transform=place))
    return solid


def test_orientation_is_outward_where_every_extreme_is_a_thin_tip():
    # Every direction's farthest points lie on a cone's tip, where PCA normals turn sideways: the
    # extreme points' vote alone wound seeds 1 and 2 inward (1.4 % and 1.3 % outward). The
    # enclosed volume, to which every point contributes, decides first.
    mesh = _urchin()
    for seed in range(4):
        oriented, outward = _oriented_scan(mesh, seed, n=10000)
        assert outward > 0.98  # measured 0.985 to 0.989; the rest at the tips, sideways
        assert oriented.reconstruct("poisson", depth=7).topology().signed_volume > 0


def _thin_shapes():
    from shapekit.primitives import box, torus

    return {
        "plate 1 x 1 x 0.03": box((1.0, 1.0, 0.03), resolution=8),
        "torus with a tube of radius 0.06": torus(1.0, 0.06, 64),
    }


@pytest.mark.parametrize("name", sorted(_thin_shapes()))
def test_default_orientation_of_generated_thin_shapes_reconstructs_them(name):
    # Thin parts where neighbourhoods span both sides: each sampling's oriented normals
    # reconstruct the source's genus in one closed, outward component, as the true normals do.
    mesh = _thin_shapes()[name]
    source = mesh.topology()
    for seed in range(2):
        oriented, outward = _oriented_scan(mesh, seed)
        assert outward > 0.999
        topo = oriented.reconstruct("poisson").topology()
        assert (topo.genus, topo.n_components, topo.is_closed) == (source.genus, 1, True)
        assert topo.signed_volume > 0


def test_local_vote_turns_the_clusters_the_walk_leaves_flipped_on_a_thin_plate():
    # A 1 x 1 x 0.02 plate under 30k samples (spacing about 0.008): neighbourhoods reach across
    # it, and the walk left 44 to 75 normals flipped on seeds 0-5 (seed 0 reconstructed with a
    # second component); the vote of each point's k-NN edges leaves 20 to 37, all outward parts.
    mesh = box((1.0, 1.0, 0.02), resolution=8)
    for seed in range(3):
        oriented, outward = _oriented_scan(mesh, seed)
        assert outward > 0.998
        topo = oriented.reconstruct("poisson").topology()
        assert (topo.genus, topo.n_components, topo.is_closed) == (0, 1, True)
        assert topo.signed_volume > 0


# Samplings whose walk left clusters flipped in thin parts (homer's hands, armadillo's claws),
# which Poisson closed into a spurious handle: 23, 17 and 25 normals inward before the local
# vote, 2, 2 and 21 after.
@pytest.mark.parametrize(("name", "seed"), [("homer.obj", 6), ("homer.obj", 9), ("armadillo.obj", 7)])
def test_local_vote_removes_the_spurious_handles_of_flipped_clusters(name, seed):
    mesh = shapekit.load(shared_path("meshes", name))
    oriented, outward = _oriented_scan(mesh, seed)
    assert outward > 0.999
    topo = oriented.reconstruct("poisson").topology()
    assert (topo.genus, topo.n_components, topo.is_closed) == (0, 1, True)
    assert topo.signed_volume > 0


@pytest.mark.parametrize("method", ["pca", "jet"])
def test_normals_and_orientation_from_one_search_equal_the_two_calls(method):
    cloud = pointcloud.sample_mesh(_thin_shapes()["torus with a tube of radius 0.06"], 8000, seed=3)
    two_calls = cloud.estimate_normals(12, method).orient_normals(12).normals
    one_search = cloud.estimate_normals(12, method, orient=True).normals
    assert np.array_equal(one_search, two_calls)
    with shapekit.checked():  # compared with the numpy reference
        small = cloud.select(np.arange(1500))
        assert np.array_equal(
            small.estimate_normals(12, method, orient=True).normals,
            small.estimate_normals(12, method).orient_normals(12).normals,
        )


def test_orientation_of_open_sheets_points_up():
    # No outward side to vote for: a flat patch and a saddle keep their mean normal up (+z),
    # whichever way the estimates started.
    xy = np.random.default_rng(6).random((3000, 2)) * 2 - 1
    for z in (np.zeros(len(xy)), 0.3 * (xy[:, 0] ** 2 - xy[:, 1] ** 2)):
        cloud = shapekit.PointCloud(np.column_stack([xy, z])).estimate_normals(12)
        for start in (cloud, cloud.with_normals(-cloud.normals)):
            normals = start.orient_normals(12).normals
            assert (normals[:, 2] > 0).all()


def test_orientation_towards_a_viewpoint():
    cloud = pointcloud.sample_mesh(icosphere(3), 2000, seed=5).estimate_normals(12)
    inward = cloud.orient_normals(viewpoint=[0, 0, 0]).normals
    assert ((inward * cloud.points).sum(axis=1) <= 0).all()


# ------------------------------------------------------------------ outliers, simplification
def test_outlier_removal_drops_far_points():
    rng = np.random.default_rng(6)
    surface = pointcloud.sample_mesh(icosphere(3), 5000, seed=6).points
    far = rng.normal(size=(50, 3)) * 3 + 6
    cloud = shapekit.PointCloud(np.concatenate([surface, far]))
    _, kept = cloud.remove_statistical_outliers(16, 2.0)
    assert not np.isin(np.arange(5000, 5050), kept).any() and np.isin(np.arange(5000), kept).mean() > 0.97
    _, kept = cloud.remove_radius_outliers(0.15, 5)
    assert not np.isin(np.arange(5000, 5050), kept).any() and np.isin(np.arange(5000), kept).all()


def test_voxel_downsample_matches_numpy():
    rng = np.random.default_rng(7)
    points = rng.random((4000, 3))
    normals = np.tile([0.0, 0.0, 1.0], (4000, 1))
    cloud = shapekit.PointCloud(points, normals, rng.integers(0, 256, (4000, 3), dtype=np.uint8))
    down = cloud.voxel_downsample(0.25)
    cells = np.floor((points - points.min(axis=0)) / 0.25).astype(int)
    unique, inverse = np.unique(cells, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    expected = np.stack([np.bincount(inverse, points[:, d]) for d in range(3)], 1) / np.bincount(inverse)[:, None]
    assert len(down) == len(unique)
    np.testing.assert_allclose(np.sort(down.points, axis=0), np.sort(expected, axis=0), rtol=1e-12)
    assert np.allclose(down.normals, [0, 0, 1]) and down.colors.shape == (len(unique), 3)


def test_the_callers_arrays_stay_writable_and_unshared():
    points = np.random.default_rng(0).random((50, 3))
    cloud = shapekit.PointCloud(points)
    before = cloud.knn(2)[1].copy()
    points[:] = 0
    assert points.flags.writeable and (cloud.knn(2)[1] == before).all()


def test_random_downsample_is_seeded(random_cloud):
    a, b = random_cloud.random_downsample(100, seed=1), random_cloud.random_downsample(100, seed=1)
    assert len(a) == 100 and (a.points == b.points).all()
    with pytest.raises(ValueError, match="larger than the cloud"):
        random_cloud.random_downsample(5000)


# ------------------------------------------------------------------ sampling
def test_uniform_sampling_lies_on_the_mesh_and_follows_area():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [3, 0, 0], [3, 3, 0]], float)
    mesh = shapekit.Mesh(vertices, [[0, 1, 2], [1, 3, 4, 2]])  # areas 0.5 and 5.5 (a quad)
    cloud, faces = pointcloud.sample_mesh(mesh, 20000, seed=8, return_faces=True)
    assert np.allclose(cloud.points[:, 2], 0) and np.allclose(cloud.normals, [0, 0, 1])
    assert abs((faces == 0).mean() - 0.5 / 6) < 0.01
    again = pointcloud.sample_mesh(mesh, 20000, seed=8)
    assert (again.points == cloud.points).all()


def test_poisson_disk_sampling_is_evenly_spaced():
    sphere = icosphere(4)
    poisson = pointcloud.sample_mesh(sphere, 2000, "poisson", seed=9)
    uniform = pointcloud.sample_mesh(sphere, 2000, seed=9)
    d_poisson = poisson.knn(2)[1][:, 1]
    d_uniform = uniform.knn(2)[1][:, 1]
    assert len(poisson) == 2000
    # Densest packing radius for 2000 points on area 4 pi: r_max = sqrt(A / (2 sqrt 3 N)).
    r_max = math.sqrt(4 * math.pi / (2 * math.sqrt(3) * 2000))
    assert d_poisson.min() > 0.5 * r_max > d_uniform.min()
    assert d_poisson.std() / d_poisson.mean() < 0.5 * d_uniform.std() / d_uniform.mean()


# ------------------------------------------------------------------ files
@pytest.mark.parametrize("name,binary", [("c.ply", True), ("c.ply", False), ("c.xyz", False)])
def test_file_round_trips(tmp_path, name, binary):
    rng = np.random.default_rng(10)
    colors = rng.integers(0, 256, (100, 3), dtype=np.uint8) if name.endswith(".ply") else None
    normals = rng.normal(size=(100, 3))
    cloud = shapekit.PointCloud(rng.random((100, 3)) * 1e3, normals / np.linalg.norm(normals, axis=1)[:, None], colors)
    cloud.save(tmp_path / name, binary=binary)
    again = pointcloud.load(tmp_path / name)
    assert (again.points == cloud.points).all() and (again.normals == cloud.normals).all()
    if colors is not None:
        assert (again.colors == colors).all()


def test_xyz_errors_name_the_line(tmp_path):
    path = tmp_path / "bad.xyz"
    path.write_text("# scan\n0 0 0\n1 2 3\n1 2 x\n")
    with pytest.raises(shapekit.MeshFormatError, match=r"bad.xyz:4 .*'x'"):
        pointcloud.load(path)
    path.write_text("0 0 0\n1 2 3 0 0 1\n")
    with pytest.raises(shapekit.MeshFormatError, match=r":2 .*6 values but the first line has 3"):
        pointcloud.load(path)


def test_a_mesh_ply_reads_as_its_vertices():
    path = shared_path("meshes", "cube-minimal.ply")
    with pytest.warns(shapekit.io.MeshFormatWarning, match="ignored 6 faces"):
        cloud = pointcloud.load(path)
    assert len(cloud) == 8


# ------------------------------------------------------------------ reconstruction
def _check_reconstruction(source, mesh, bound):
    topo = mesh.topology()
    assert topo.is_closed and topo.genus == source.topology().genus and topo.n_components == 1
    hausdorff, mean = pointcloud.hausdorff_distance(source, mesh, samples=20000)
    assert hausdorff < bound, (hausdorff, mean)
    return hausdorff, mean


@pytest.fixture(scope="module")
def sphere_scan():
    sphere = icosphere(5)
    cloud = pointcloud.sample_mesh(sphere, 20000, "poisson", seed=11).estimate_normals(16).orient_normals()
    return (
        sphere,
        cloud,
        {
            mesher: cloud.reconstruct("poisson", solver="cgal", mesher=mesher)
            for mesher in ("marching_cubes", "surface_mesher")
        },
    )


@pytest.fixture(scope="module")
def bunny_scan(bunny):
    cloud = pointcloud.sample_mesh(bunny, 30000, "poisson", seed=12).estimate_normals(16, "jet").orient_normals()
    return cloud, {
        mesher: cloud.reconstruct("poisson", solver="cgal", mesher=mesher)
        for mesher in ("marching_cubes", "surface_mesher")
    }


def _check_outward(source, mesh, tolerance):
    """Positive signed volume (triangles wound outward) within ``tolerance`` of the source's."""
    volume, expected = mesh.topology().signed_volume, source.topology().signed_volume
    assert volume > 0 and abs(volume - expected) < tolerance * expected, (volume, expected)


def test_cgal_poisson_reconstruction_of_a_sphere(sphere_scan):
    sphere, _, meshes = sphere_scan
    # Marching cubes on voxels of the point spacing (~0.025): bound 1 % of the radius, mean
    # 0.15 % (measured 0.53 % and 0.064 %, 67k triangles); volume within 0.5 % (measured 0.002 %).
    _, mean = _check_reconstruction(sphere, meshes["marching_cubes"], 0.01)
    assert mean < 0.0015
    _check_outward(sphere, meshes["marching_cubes"], 0.005)
    # CGAL's surface mesher, default criteria (distance 0.375 x the spacing, ~1000 triangles): bound
    # 1.5 % of the radius, mean 0.6 % (measured 1.0 % and 0.42 %); volume within 2 % (measured
    # 1.3 % low: ~500 vertices cut the sphere with chords).
    _hausdorff, mean = _check_reconstruction(sphere, meshes["surface_mesher"], 0.015)
    assert mean < 0.006
    _check_outward(sphere, meshes["surface_mesher"], 0.02)


def test_cgal_poisson_reconstruction_of_the_bunny(bunny, bunny_scan):
    _, meshes = bunny_scan
    diagonal = float(np.linalg.norm(np.ptp(bunny.vertices, axis=0)))
    # Bound: 1.5 % of the bounding-box diagonal for both meshers (the ears' thin tips are where it
    # is reached; measured 0.79 % with marching cubes, 0.70 % with CGAL's mesher); volume within 2 %.
    for mesh in meshes.values():
        _check_reconstruction(bunny, mesh, 0.015 * diagonal)
        _check_outward(bunny, mesh, 0.02)


def test_cgal_poisson_meshers_agree(sphere_scan, bunny, bunny_scan):
    # Both contour the same implicit function: they differ by the surface mesher's chords, which
    # may lie 0.375 x the spacing from the zero set (measured: sphere Hausdorff 0.011, mean 0.0042,
    # radius 1; bunny 0.67 % and 0.07 % of the diagonal).
    _, _, sphere_meshes = sphere_scan
    hausdorff, mean = pointcloud.hausdorff_distance(*sphere_meshes.values(), samples=20000)
    assert hausdorff < 0.02 and mean < 0.006
    diagonal = float(np.linalg.norm(np.ptp(bunny.vertices, axis=0)))
    hausdorff, mean = pointcloud.hausdorff_distance(*bunny_scan[1].values(), samples=20000)
    assert hausdorff < 0.01 * diagonal and mean < 0.001 * diagonal


def test_cgal_poisson_voxel_size_and_solver_tolerance(sphere_scan):
    sphere, cloud, meshes = sphere_scan
    timings = {}
    # Coarser voxels: fewer triangles, still closed and close (bound 2 % of the radius, twice
    # the error at the default voxel).
    coarse = cloud.reconstruct("poisson", solver="cgal", voxel_size=0.05, solver_tolerance=1e-10, timings=timings)
    assert coarse.n_faces < meshes["marching_cubes"].n_faces / 3
    _check_reconstruction(sphere, coarse, 0.02)
    assert set(timings) >= {"spacing", "refinement", "assembly", "solve", "contouring", "solver_iterations"}
    assert all(timings[phase] >= 0 for phase in ("refinement", "assembly", "solve", "contouring"))
    # A tighter tolerance than the default 1e-6 needs more iterations for the same surface
    # (measured: within 3e-9 of the radius).
    default = {}
    loose = cloud.reconstruct("poisson", solver="cgal", voxel_size=0.05, timings=default)
    assert timings["solver_iterations"] > default["solver_iterations"]
    assert pointcloud.hausdorff_distance(coarse, loose, samples=5000)[0] < 1e-6
    with pytest.raises(ValueError, match="mesher must be"):
        cloud.reconstruct("poisson", solver="cgal", mesher="dual_contouring")
    with pytest.raises(ValueError, match="voxel_size 1e-07 is too small"):
        cloud.reconstruct("poisson", solver="cgal", voxel_size=1e-7)


# ------------------------------------------------------------------ screened Poisson (shapekit's solver)
def test_screened_poisson_of_a_sphere(sphere_scan):
    sphere, cloud, _ = sphere_scan
    timings = {}
    mesh = cloud.reconstruct("poisson", timings=timings)  # solver="screened", depth 8
    topo = mesh.topology()
    assert topo.is_closed and topo.genus == 0 and topo.n_components == 1
    # Radius within 1 % everywhere (measured 0.9987 to 1.0010), Hausdorff 0.5 % of the radius
    # (measured 0.13 %; CGAL 0.53 %), volume within 0.1 % (measured 0.001 %), wound outward.
    radius = np.linalg.norm(mesh.vertices, axis=1)
    assert radius.min() > 0.99 and radius.max() < 1.01, (radius.min(), radius.max())
    _check_reconstruction(sphere, mesh, 0.005)
    _check_outward(sphere, mesh, 0.001)
    assert set(timings) >= {"density", "system", "solve", "contouring", "isovalue", "unknowns", "iterations"}
    assert len(timings["unknowns"]) == len(timings["iterations"]) and all(timings[p] >= 0 for p in ("system", "solve"))


def test_screened_poisson_drops_components_narrower_than_min_component_cells():
    # A unit sphere and one of radius 0.15, 3 apart: at depth 6 the cubes are 1.1 x 4.15 / 64 =
    # 0.071 across, so the small sphere spans 4.2 of them: kept by the default (2), dropped at 5.
    big = pointcloud.sample_mesh(icosphere(4), 6000, seed=30)
    small = pointcloud.sample_mesh(icosphere(3, radius=0.15, center=(3.0, 0.0, 0.0)), 1500, seed=31)
    both = pointcloud.PointCloud(np.vstack([big.points, small.points]), np.vstack([big.normals, small.normals]))
    cell = 1.1 * np.ptp(both.points, axis=0).max() / 64
    kept = both.reconstruct("poisson", depth=6)
    assert kept.topology().n_components == 2
    assert 4 * cell < np.ptp(kept.vertices[kept.vertices[:, 0] > 2], axis=0).min() < 5 * cell
    dropped = both.reconstruct("poisson", depth=6, min_component_cells=5)
    assert dropped.topology().n_components == 1 and dropped.vertices[:, 0].max() < 1.01
    assert dropped.n_faces == kept.n_faces - int((kept.vertices[kept.faces[:, 0], 0] > 2).sum())
    assert np.array_equal(np.unique(dropped.faces), np.arange(dropped.n_vertices))  # no unused vertex
    with pytest.raises(ValueError, match="min_component_cells must be a finite number >= 0"):
        both.reconstruct("poisson", min_component_cells=-1)


@pytest.mark.slow
def test_screened_poisson_drops_the_speck_of_a_lone_grid_node():
    # Armadillo's sampling seed 4 on the defaults: marching cubes closed an 8-triangle surface
    # about one depth-8 cube across around a grid node beside the ear; the source has one
    # component of genus 0.
    mesh = shapekit.load(shared_path("meshes", "armadillo.obj"))
    oriented, _ = _oriented_scan(mesh, seed=4)
    everything = oriented.reconstruct("poisson", min_component_cells=0).split_components()
    assert sorted(m.n_faces for m in everything)[0] == 8
    topo = oriented.reconstruct("poisson").topology()
    assert (topo.genus, topo.n_components) == (0, 1) and topo.is_closed


def test_screened_poisson_implicit_equals_the_numpy_reference():
    # Depth 5 is solved on the whole grid: the C++ conjugate gradients and the numpy ones reach
    # the same function of the same discretisation (measured within 1e-8 of its range).
    cloud = pointcloud.sample_mesh(icosphere(3), 1500, seed=21).estimate_normals(12).orient_normals()
    for depth, options in (
        (5, {}),
        (3, {"screening": 0.0, "density_weights": False, "scale": 1.5}),
        (4, {"smoothing": 2}),
    ):
        got = shapekit._core.pointcloud.screened_poisson_implicit(cloud.points, cloud.normals, depth, **options)
        expected = reference.screened_poisson_implicit(cloud.points, cloud.normals, depth, **options)
        assert reference.implicit_differences(got, expected, tolerance=1e-6) == []
        # f increases outward: negative inside, positive at the cube's corners.
        values, _, _, isovalue = got
        centre = (values.shape[0] - 1) // 2
        assert values[centre, centre, centre] < isovalue < values[0, 0, 0]


def test_screened_poisson_in_checked_mode():
    cloud = pointcloud.sample_mesh(icosphere(3), 2000, seed=22)
    with shapekit.checked():
        mesh = cloud.reconstruct("poisson", depth=6)
    assert mesh.topology().is_closed


def test_screened_poisson_of_the_bunny(bunny, bunny_scan):
    cloud, cgal_meshes = bunny_scan
    diagonal = float(np.linalg.norm(np.ptp(bunny.vertices, axis=0)))
    mesh = cloud.reconstruct("poisson")
    # Bound: 0.6 % of the bounding-box diagonal (measured 0.34 %, mean 0.012 %; CGAL 0.79 % and
    # 0.024 %); closed over the holes in the base, genus 0, wound outward, volume within 0.5 %
    # (measured 0.01 %).
    hausdorff, mean = _check_reconstruction(bunny, mesh, 0.006 * diagonal)
    assert mean < 0.0003 * diagonal
    _check_outward(bunny, mesh, 0.005)
    cgal_hausdorff, _ = pointcloud.hausdorff_distance(bunny, cgal_meshes["marching_cubes"], samples=20000)
    assert hausdorff < cgal_hausdorff


def test_screened_poisson_against_open3d(bunny, bunny_scan):
    o3d = pytest.importorskip("open3d")
    cloud, _ = bunny_scan
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.array(cloud.points)))
    pcd.normals = o3d.utility.Vector3dVector(np.array(cloud.normals))
    surface, _ = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(pcd, depth=8)
    theirs = shapekit.Mesh(np.asarray(surface.vertices), np.asarray(surface.triangles))
    ours = cloud.reconstruct("poisson", depth=8)
    ours_h, ours_mean = pointcloud.hausdorff_distance(bunny, ours, samples=20000)
    theirs_h, theirs_mean = pointcloud.hausdorff_distance(bunny, theirs, samples=20000)
    # Same depth, better quality (measured: ours 0.34 % / mean 0.012 % of the diagonal, Open3D's
    # 0.41 % / 0.019 %).
    assert ours_h <= theirs_h and ours_mean <= theirs_mean, (ours_h, theirs_h, ours_mean, theirs_mean)
    assert ours.topology().is_closed


@pytest.fixture(scope="module")
def noisy_bunny_scan(bunny):
    """50k points of bunny moved by Gaussian noise of 0.2 % of the diagonal per coordinate, PCA
    normals over 16 neighbours, oriented."""
    diagonal = float(np.linalg.norm(np.ptp(bunny.vertices, axis=0)))
    points = pointcloud.sample_mesh(bunny, 50000, seed=3).points
    noisy = points + np.random.default_rng(4).normal(scale=0.002 * diagonal, size=points.shape)
    return shapekit.PointCloud(noisy).estimate_normals(16).orient_normals(16), diagonal


def test_screened_poisson_of_a_noisy_bunny(bunny, noisy_bunny_scan):
    cloud, diagonal = noisy_bunny_scan
    timings = {}
    mesh = cloud.reconstruct("poisson", timings=timings)  # depth 8
    # The samples scatter 0.4 depth-8 cells around the depth-7 surface (noise_cells 0.35): the
    # cascade stops at depth 7 (levels 3 to 7), no spurious handles or bubbles. Bound 0.6 % of
    # the diagonal, mean 0.07 % (measured 0.47 % and 0.057 %; Open3D's depth 8 0.52 % and
    # 0.062 %, 72 components; solved to depth 8, noise_cells=math.inf: 0.62 % and 0.080 %, 7
    # components).
    assert len(timings["unknowns"]) == 5
    hausdorff, mean = _check_reconstruction(bunny, mesh, 0.006 * diagonal)
    assert mean < 0.0007 * diagonal
    _check_outward(bunny, mesh, 0.01)
    # Solved to depth 8 anyway, one pass of the low-pass filter smooth the fitted noise out: one
    # component, mean within 0.07 % (measured 0.51 % and 0.066 %; unfiltered 0.62 % and 0.080 %).
    smoothed = cloud.reconstruct("poisson", noise_cells=math.inf, smoothing=1)
    _, smoothed_mean = _check_reconstruction(bunny, smoothed, 0.006 * diagonal)
    assert smoothed_mean < 0.0007 * diagonal
    o3d = pytest.importorskip("open3d")
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.array(cloud.points)))
    pcd.normals = o3d.utility.Vector3dVector(np.array(cloud.normals))
    surface, _ = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(pcd, depth=8)
    with warnings.catch_warnings():  # Open3D's surface has non-manifold vertices here: split
        warnings.simplefilter("ignore")
        theirs = shapekit.Mesh(np.asarray(surface.vertices), np.asarray(surface.triangles))
    theirs_h, theirs_mean = pointcloud.hausdorff_distance(bunny, theirs, samples=20000)
    assert hausdorff <= theirs_h and mean <= theirs_mean, (hausdorff, theirs_h, mean, theirs_mean)


def test_screened_poisson_options_and_bad_input(sphere_scan):
    _, cloud, _ = sphere_scan
    for bad, message in (
        ({"depth": 0}, "depth must be an integer from 1 to 10"),
        ({"depth": 11}, "depth must be"),
        ({"depth": 6.5}, "depth must be"),
        ({"screening": -1}, "screening must be a finite"),
        ({"screening": float("nan")}, "screening"),
        ({"scale": 0.5}, "scale must be"),
        ({"samples_per_node": float("inf")}, "samples_per_node"),
        ({"noise_cells": -1}, "noise_cells"),
        ({"smoothing": 17}, "smoothing must be"),
        ({"smoothing": 1.5}, "smoothing must be"),
        ({"noise_cells": float("nan")}, "noise_cells"),
        ({"solver": "pcg"}, "solver must be 'screened' or 'cgal'"),
    ):
        with pytest.raises(ValueError, match=message):
            cloud.reconstruct("poisson", **bad)
    with pytest.raises(TypeError, match="unknown options"):
        cloud.reconstruct("poisson", mesher="surface_mesher")  # a CGAL option
    normals = np.array(cloud.normals[:100])
    normals[5] = 0
    with pytest.raises(ValueError, match="normal 5 is zero"):
        shapekit.PointCloud(cloud.points[:100], normals).reconstruct("poisson")
    normals[5] = [np.nan, 0, 1]
    with pytest.raises(ValueError, match="normals: point 5 has a non-finite"):
        shapekit.PointCloud(cloud.points[:100], normals)
    with pytest.raises(ValueError, match="at least 4 points"):
        shapekit.PointCloud(cloud.points[:3], cloud.normals[:3]).reconstruct("poisson")
    with pytest.raises(ValueError, match="all points are equal"):
        shapekit.PointCloud(np.ones((10, 3)), cloud.normals[:10]).reconstruct("poisson")
    # A coarser grid and plain Poisson (no screening) still give a closed sphere (measured radius
    # 0.9975 to 1.0028).
    coarse = cloud.reconstruct("poisson", depth=5, screening=0.0)
    assert coarse.topology().is_closed and coarse.topology().genus == 0
    radius = np.linalg.norm(coarse.vertices, axis=1)
    assert radius.min() > 0.99 and radius.max() < 1.01


def test_screened_poisson_stops_refining_where_samples_are_sparse():
    # 3000 points on a sphere fill a depth-6 grid (about one sample per 3 cell faces); deeper
    # grids would leave cells without samples (holes, handles), so depths 7 to 10 stop there.
    sphere = icosphere(3)
    cloud = pointcloud.sample_mesh(sphere, 3000, seed=5)
    meshes = {}
    for depth in (6, 8, 10):
        timings = {}
        meshes[depth] = cloud.reconstruct("poisson", depth=depth, timings=timings)
        assert len(timings["unknowns"]) == 4  # depths 3 to 6
        assert meshes[depth].topology().genus == 0 and meshes[depth].topology().is_closed
    assert np.array_equal(meshes[6].vertices, meshes[10].vertices)
    _check_reconstruction(sphere, meshes[8], 0.01)  # measured 0.60 % of the radius


def test_screened_poisson_of_uneven_sampling():
    # The upper hemisphere sampled 10x more densely than the lower one: the area weights keep
    # the sparse half's normals as strong as the dense half's (measured Hausdorff 0.55 % of the
    # radius, 2.4 % with equal weights), the sparse half is solved on coarser levels.
    sphere = icosphere(5)
    dense = pointcloud.sample_mesh(sphere, 40000, seed=31)
    cloud = dense.select((dense.points[:, 2] > 0) | (np.random.default_rng(32).random(len(dense)) < 0.1))
    weighted = cloud.reconstruct("poisson")
    hausdorff, _ = _check_reconstruction(sphere, weighted, 0.01)
    equal, _ = pointcloud.hausdorff_distance(sphere, cloud.reconstruct("poisson", density_weights=False), samples=20000)
    assert hausdorff < 0.6 * equal


def test_screened_poisson_of_an_open_patch_is_closed():
    # A square patch (an open scan): the surface is capped where it reaches the cube.
    rng = np.random.default_rng(23)
    points = np.column_stack([rng.random((4000, 2)), 0.01 * rng.random(4000)])
    normals = np.tile([0.0, 0.0, 1.0], (4000, 1))
    mesh = shapekit.PointCloud(points, normals).reconstruct("poisson", depth=6)
    topo = mesh.topology()
    assert topo.is_closed and topo.n_components >= 1 and topo.signed_volume > 0
    # The patch itself is on the surface: every sample within a cell of it (measured 0.4 cells).
    distances = shapekit.RayScene(mesh).closest_point(points).distance
    assert distances.max() < 1.1 / 64


def test_level_set_reconstruction_of_a_sphere():
    sphere = icosphere(4)
    cloud = pointcloud.sample_mesh(sphere, 20000, "poisson", seed=13)
    mesh = cloud.reconstruct("level_set", radius=0.06, voxel_size=0.02)
    _check_reconstruction(sphere, mesh, 0.03)


def test_advancing_front_interpolates_the_points():
    sphere = icosphere(3)
    cloud = pointcloud.sample_mesh(sphere, 3000, "poisson", seed=14)
    mesh = cloud.reconstruct("advancing_front")
    topo = mesh.topology()
    assert topo.is_closed and topo.genus == 0 and mesh.n_vertices == 3000
    hausdorff, _ = pointcloud.hausdorff_distance(sphere, mesh, samples=5000)
    assert hausdorff < 0.05
    # Outward, as the sphere's own faces: its volume, not minus it.
    assert mesh.volume == pytest.approx(sphere.volume, rel=0.02)


def test_advancing_front_gives_the_same_triangles_in_the_same_order_on_every_run():
    # The front's own output order and winding follow where the allocator put its cells, so
    # two runs in one process differed (the winding was flipped as a whole in about one run in
    # ten).
    cloud = pointcloud.sample_mesh(icosphere(4), 8000, "poisson", seed=3)
    runs = [cloud.reconstruct("advancing_front") for _ in range(4)]
    for mesh in runs[1:]:
        np.testing.assert_array_equal(mesh.face_indices, runs[0].face_indices)
        np.testing.assert_array_equal(mesh.vertices, runs[0].vertices)


@pytest.mark.parametrize("method, options", [("poisson", {"solver": "cgal"}), ("advancing_front", {})])
def test_cgal_reconstructions_refuse_flat_and_collinear_scans(method, options):
    # A flat scan once segfaulted CGAL's Poisson; the advancing front printed "not 3D" to stdout
    # and returned an empty mesh.
    out = run_isolated(f"""
        import numpy as np
        from shapekit import pointcloud
        rng = np.random.default_rng(0)
        flat = np.column_stack([rng.random((200, 2)), np.zeros(200)])
        line = np.column_stack([rng.random(200), np.full(200, 2.0), np.zeros(200)])
        for points in (flat, line):
            cloud = pointcloud.PointCloud(points, np.tile([0.0, 0.0, 1.0], (200, 1)))
            try:
                pointcloud.reconstruct(cloud, {method!r}, **{options!r})
            except ValueError as error:
                print(error)
    """)
    lines = out.strip().splitlines()
    assert len(lines) == 2, out
    assert "lie on one plane" in lines[0] and "lie on one line" in lines[1], out
    assert "not 3D" not in out


def test_screened_poisson_refuses_a_solve_beyond_max_memory_before_any_work():
    import time

    p = np.random.default_rng(0).normal(size=(20000, 3))
    p /= np.linalg.norm(p, axis=1)[:, None]
    cloud = pointcloud.PointCloud(p, p)
    start = time.perf_counter()
    with pytest.raises(MemoryError, match=r"depth 10 of 20000 points would take about \S+ GiB, beyond the limit of"):
        pointcloud.reconstruct(cloud, depth=10, max_memory=2**28)
    assert time.perf_counter() - start < 5  # the solve alone takes a minute
    assert pointcloud.reconstruct(cloud, depth=5, max_memory=2**28).n_faces > 1000  # small depths still run


@pytest.mark.slow
def test_screened_poisson_memory_estimate_follows_the_peak():
    # The estimate against the peak resident memory of the solve, in a fresh interpreter that
    # computes nothing else.
    cloud = (
        "import numpy as np\n"
        "from shapekit import pointcloud\n"
        "p = np.random.default_rng(0).normal(size=(60000, 3))\n"
        "p /= np.linalg.norm(p, axis=1)[:, None]\n"
    )
    estimate = float(run_isolated(cloud + "print(pointcloud._poisson_memory_estimate(p, 8))", checked=False))
    # The peak from /proc/self/status after resetting it (clear_refs 5): ru_maxrss would start at
    # the RSS of the forked pytest process, which may already be above the solve's peak.
    solve = (
        "def status(key):\n"
        "    line = next(l for l in open('/proc/self/status') if l.startswith(key))\n"
        "    return int(line.split()[1]) * 1024\n"
        "open('/proc/self/clear_refs', 'w').write('5')\n"
        "before = status('VmRSS:')\n"
        "pointcloud.reconstruct(pointcloud.PointCloud(p, p), depth=8)\n"
        "print(status('VmHWM:') - before)\n"
    )
    peak = float(run_isolated(cloud + solve, checked=False, timeout=600))
    assert 0.9 < estimate / peak < 1.6, (estimate, peak)  # measured 1.08


def test_points_to_level_set_with_spheres_above_100_voxels():
    # OpenVDB's particle rasterizer skips spheres wider than 100 voxels unless told otherwise.
    from shapekit import volume

    vol = volume.points_to_level_set([[0.0, 0.0, 0.0]], 150.0, 1.0)
    assert vol.active_voxel_count > 0
    assert vol.enclosed_volume() == pytest.approx(4 / 3 * math.pi * 150.0**3, rel=0.01)
    with pytest.raises(MemoryError, match=r"GiB.*limit"):
        volume.points_to_level_set([[0.0, 0.0, 0.0]], 1e6, 0.1)


# ------------------------------------------------------------------ simulated scans
def test_lidar_scan_of_a_sphere_sees_its_near_cap():
    scene = shapekit.RayScene()
    scene.add_sphere(1.0)
    eye = np.array([0.0, 0.0, 4.0])
    cloud = pointcloud.scan(scene, eye, resolution=(64, 48), fov=(40, 30))
    radius = np.linalg.norm(cloud.points, axis=1)
    np.testing.assert_allclose(radius, 1.0, atol=1e-5)
    # Only the side facing the scanner, and every normal the outward one (it faces the scanner).
    assert (cloud.points @ eye > 0).all()
    np.testing.assert_allclose(cloud.normals, cloud.points / radius[:, None], atol=1e-5)
    # Beams that reach the sphere: those within asin(1/4) of the axis.
    az = np.radians(((np.arange(64) + 0.5) / 64 - 0.5) * 40)
    el = np.radians((0.5 - (np.arange(48) + 0.5) / 48) * 30)
    a, e = np.meshgrid(az, el)
    off_axis = np.arccos(np.cos(e) * np.cos(a))
    assert len(cloud) == int((off_axis < np.arcsin(0.25)).sum())


def test_scan_noise_is_along_the_beam_with_the_given_spread():
    mesh = icosphere(4)
    eye = np.array([0.0, 3.0, 0.5])
    clean = pointcloud.scan(mesh, eye, resolution=(80, 80), fov=(50, 50))
    noisy = pointcloud.scan(mesh, eye, resolution=(80, 80), fov=(50, 50), noise=0.01, seed=3)
    assert len(clean) == len(noisy) > 1000
    offset = noisy.points - clean.points
    beams = clean.points - eye
    beams /= np.linalg.norm(beams, axis=1, keepdims=True)
    np.testing.assert_allclose(np.cross(offset, beams), 0.0, atol=1e-9)  # along each beam
    assert np.std(np.einsum("ij,ij->i", offset, beams)) == pytest.approx(0.01, rel=0.1)
    again = pointcloud.scan(mesh, eye, resolution=(80, 80), fov=(50, 50), noise=0.01, seed=3)
    np.testing.assert_array_equal(again.points, noisy.points)


def test_structured_light_keeps_what_both_see():
    ground = shapekit.Mesh(np.array([[-3, 0, -3], [3, 0, -3], [3, 0, 3], [-3, 0, 3.0]]), [[0, 3, 2, 1]])
    block = shapekit.primitives.box((0.6, 1.0, 0.6), center=(0.0, 0.5, 0.0))
    scene = shapekit.RayScene([ground, block])
    eye = np.array([0.0, 4.0, 0.01])
    lidar = pointcloud.scan(scene, eye, up=(0, 0, -1), resolution=(96, 96), fov=(70, 70))
    light = pointcloud.scan(
        scene, eye, up=(0, 0, -1), kind="structured_light", baseline=1.5, resolution=(96, 96), fov=(70, 70)
    )
    assert 0 < len(light) < len(lidar)
    # Every structured-light point is unoccluded from the camera, and the ones dropped are not.
    camera = eye + 1.5 * np.cross((-eye) / np.linalg.norm(eye), (0, 0, -1.0)) / np.linalg.norm(
        np.cross((-eye) / np.linalg.norm(eye), (0, 0, -1.0))
    )

    def blocked(points):
        return scene.occluded(
            np.broadcast_to(camera, points.shape),
            points - camera,
            np.zeros(len(points)),
            np.full(len(points), 1.0 - 1e-4),
        )

    assert not blocked(light.points).any()
    kept = {tuple(p) for p in np.round(light.points, 9)}
    dropped = np.array([p for p in lidar.points if tuple(np.round(p, 9)) not in kept])
    assert len(dropped) > 0 and blocked(dropped).mean() > 0.95
    with pytest.raises(ValueError, match="kind must be"):
        pointcloud.scan(scene, eye, kind="sonar")


def test_poisson_bindings_return_typed_results():
    """The solvers' bindings return result classes: the surface arrays and the report's fields,
    a unit sphere's points within 3 % of radius 1 from a coarse solve."""
    from shapekit import _core

    cloud = pointcloud.sample_mesh(icosphere(3), 3000, seed=5).estimate_normals(12).orient_normals()
    screened = _core.pointcloud.screened_poisson_reconstruction(cloud.points, cloud.normals, depth=6)
    assert type(screened).__name__ == "ScreenedPoissonResult"
    assert [phase for phase, _ in screened.seconds] == ["density", "system", "solve", "contouring"]
    assert screened.triangles.dtype == np.int32 and screened.triangles.max() < len(screened.points)
    assert len(screened.unknowns) == len(screened.iterations) >= 1 and all(n > 0 for n in screened.unknowns)
    assert np.abs(np.linalg.norm(screened.points, axis=1) - 1).max() < 0.03
    cgal = pytest.importorskip("shapekit._cgal")
    for mesher in ("marching_cubes", "surface_mesher"):
        solved = cgal.reconstruction.poisson_reconstruction(cloud.points, cloud.normals, mesher=mesher)
        assert type(solved).__name__ == "PoissonResult"
        assert [p for p, _ in solved.seconds] == ["spacing", "refinement", "assembly", "solve", "contouring"]
        assert solved.face_offsets[-1] == len(solved.face_indices) and solved.face_indices.max() < len(solved.points)
        assert solved.solver_iterations > 0 and solved.triangulation_vertices >= len(cloud.points)
        assert 0 < solved.average_spacing < 0.2
        assert (solved.voxel_size is None) == (mesher == "surface_mesher")
        assert np.abs(np.linalg.norm(solved.points, axis=1) - 1).max() < 0.03
