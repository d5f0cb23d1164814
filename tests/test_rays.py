# Past 800 lines for a reason: one test file per area, and a RayScene mixes meshes and quadrics:
# first hits, containment, closest points and the far-from-origin cases share its scenes and
# the numpy reference.
"""Ray queries (shapekit.RayScene on Embree) against the numpy reference and analytic values."""

import numpy as np
import pytest

import shapekit
from conftest import icosphere, run_isolated, shared_path
from shapekit._checks.rays import reference_shapes
from shapekit.rays import RayScene, random_rays
from shapekit.reference import rays as ref

MESHES = ["bunny.off", "fertility.off", "cube1.off"]
# Rays per mesh against the brute-force reference (rays x faces ~ 1e8 keeps each under ~3 s).
N_RAYS = {"bunny.off": 20000, "fertility.off": 10000, "cube1.off": 6000}


def ref_scene(mesh):
    return [{"kind": "mesh", "vertices": mesh.vertices, "offsets": mesh.face_offsets, "indices": mesh.face_indices}]


@pytest.fixture(scope="module", params=MESHES)
def shared_mesh(request):
    return request.param, shapekit.load(shared_path("meshes", request.param))


@pytest.fixture(scope="module")
def mesh_and_reference(shared_mesh):
    name, mesh = shared_mesh
    o, d = random_rays(mesh.vertices, N_RAYS[name])
    return mesh, o, d, ref.intersect(ref_scene(mesh), o, d)


# ---------------------------------------------------------------------- first hit vs reference
def test_first_hit_matches_reference(mesh_and_reference):
    mesh, o, d, expected = mesh_and_reference
    hits = RayScene(mesh).intersect(o, d)
    n = len(o)
    hit_ref = np.isfinite(expected["t"])
    both = hits.hit & hit_ref
    differ = (hits.hit != hit_ref) | (both & (hits.face_id != expected["face_id"]))
    # Disagreements only for rays through edges, and few of them.
    assert not np.any(differ & ~expected["near_edge"]), np.flatnonzero(differ & ~expected["near_edge"])[:10]
    assert differ.sum() <= max(1, 1e-4 * n), f"{differ.sum()} of {n} rays disagree (all near edges)"
    assert 0.2 < hits.hit.mean() < 0.999
    same = both & ~differ
    # Float32 geometry: the hit is off the exact one by a few roundings of the vertices (6e-8 of
    # the mesh's size) along the normal, which a grazing ray stretches by 1 / cos along itself.
    size = np.linalg.norm(np.ptp(mesh.vertices, axis=0))
    length = np.linalg.norm(d, axis=1)
    cos = np.abs(np.einsum("ij,ij->i", expected["normal"], d)) / length
    assert np.all(np.abs(hits.t[same] - expected["t"][same]) * (length * cos)[same] <= 1e-6 * size)
    square = same & (cos > 0.1)
    np.testing.assert_allclose(hits.t[square], expected["t"][square], rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(
        hits.point[square], o[square] + expected["t"][square, None] * d[square], rtol=1e-5, atol=1e-4
    )
    assert np.all(np.einsum("ij,ij->i", hits.normal[same], expected["normal"][same]) > 0.999)
    assert np.allclose(np.linalg.norm(hits.normal[hits.hit], axis=1), 1, atol=1e-5)
    # Misses.
    assert np.all(np.isinf(hits.t[~hits.hit])) and np.all(hits.face_id[~hits.hit] == -1)


def test_float32_rays_and_packets_agree(mesh_and_reference):
    mesh, o, d, _ = mesh_and_reference
    scene = RayScene(mesh)
    a = scene.intersect(o, d)
    b = scene.intersect(o.astype(np.float32), d.astype(np.float32))
    assert (a.face_id == b.face_id).mean() > 0.9999
    for packet in (1, 16, -1):
        raw = scene._scene.intersect(o, d, None, None, packet)
        assert (raw.face_id == a.face_id).mean() > 0.9999


@pytest.mark.parametrize("eye_distance", [1.5, 1e4])
def test_camera_rays_from_one_eye_match_reference(shared_mesh, eye_distance):
    """Rays sharing one origin (mapped into the scene's frame once a block) hit as the reference
    does, from an eye near the mesh and from one so far that each ray is moved onto the box."""
    _, mesh = shared_mesh
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    size = np.linalg.norm(hi - lo)
    side = 40
    ys, xs = np.mgrid[-0.4 : 0.4 : side * 1j, -0.4 : 0.4 : side * 1j] / eye_distance
    d = np.stack([xs.ravel(), ys.ravel(), -np.ones(side * side)], 1)
    o = np.broadcast_to((lo + hi) / 2 + [0, 0, eye_distance * size], d.shape).copy()
    for origins, directions in ((o, d), (o.astype(np.float32), d.astype(np.float32))):
        expected = ref.intersect(ref_scene(mesh), origins.astype(float), directions.astype(float))
        hits = RayScene(mesh).intersect(origins, directions)
        ok = ~expected["near_edge"]
        assert 0.1 < hits.hit.mean() and np.array_equal(hits.face_id[ok], expected["face_id"][ok])
        both = ok & hits.hit
        np.testing.assert_allclose(hits.t[both], expected["t"][both], rtol=1e-5 * max(1, eye_distance))
    for k, value, message in (
        (70, 0.0, "ray 70 has a zero-length direction"),
        (71, np.nan, "ray 71 has a non-finite direction"),
    ):
        bad = d.copy()
        bad[k, 0] = value
        bad[k, 1:] *= value
        with pytest.raises(ValueError, match=message):
            RayScene(mesh).intersect(o, bad)


@pytest.mark.parametrize("axis", [(0, 0, 1), (-1, 0, 0), (1, 1, 1), (0.3, -1, 0.2)])
def test_camera_rays_agree_with_rays_mapped_one_by_one(shared_mesh, axis):
    """Camera blocks (one eye mapped once, far eyes moved onto one face plane a block) give the
    same t and faces as the same rays mapped one by one (a tnear array turns that off), from eyes
    inside the scene's frame to 1e6 sizes away, and in blocks that mix two eyes."""
    _, mesh = shared_mesh
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    centre, size = (lo + hi) / 2, np.linalg.norm(hi - lo)
    view = np.asarray(axis, float) / np.linalg.norm(axis)
    across = np.cross(view, [0.0, 0.3, 1.0] if abs(view[1]) < 0.9 else [1.0, 0, 0])
    across /= np.linalg.norm(across)
    up = np.cross(view, across)
    scene = RayScene(mesh)
    side = 48
    for distance in (0.9, 2.0, 3.0, 40.0, 1e6):
        ys, xs = np.mgrid[-0.6 : 0.6 : side * 1j, -0.6 : 0.6 : side * 1j] / distance
        d = -view + xs.reshape(-1, 1) * across + ys.reshape(-1, 1) * up
        o = np.broadcast_to(centre + distance * size * view, d.shape).copy()
        o[side * 7 : side * 9] += 0.01 * size * up  # two eyes within some blocks
        for origins, directions in ((o, d), (o.astype(np.float32), d.astype(np.float32))):
            camera = scene.intersect(origins, directions)
            one_by_one = scene.intersect(origins, directions, tnear=np.zeros(len(d)))
            assert camera.hit.mean() > 0.05, (distance, camera.hit.mean())
            assert np.array_equal(camera.face_id, one_by_one.face_id), distance
            both = camera.hit & one_by_one.hit
            # The two move an origin onto different faces of the box where the ray enters
            # through another: the float32 roundings differ, within the scene's precision.
            assert np.all(np.isinf(camera.t[~both])) and np.all(np.isinf(one_by_one.t[~both]))
            assert np.abs(camera.t[both] - one_by_one.t[both]).max() <= 1e-6 * size, distance
            assert np.array_equal(scene.occluded(origins, directions), camera.hit)
            for packet in (1, -1, -2):  # one by one, stream, coherent stream
                raw = scene._scene.intersect(origins, directions, None, None, packet, ["face_id"])
                assert np.array_equal(raw.face_id, camera.face_id) and np.array_equal(raw.t, camera.t)


def test_occluded_matches_reference(mesh_and_reference):
    mesh, o, d, expected = mesh_and_reference
    scene = RayScene(mesh)
    tfar = np.where(np.arange(len(o)) % 2 == 0, np.inf, 0.5)  # half of the rays stop early
    got = scene.occluded(o, d, tfar=tfar)
    want = np.isfinite(expected["t"]) & (expected["t"] <= tfar)
    differ = got != want
    assert differ.sum() <= 1e-4 * len(o) + 1
    # And occlusion agrees with first hits from the same scene.
    hits = scene.intersect(o, d, tfar=tfar)
    assert (hits.hit == got).mean() > 0.9999


def test_all_hits_sorted_and_even_through_closed_meshes(shared_mesh):
    _, mesh = shared_mesh
    o, d = random_rays(mesh.vertices, 5000, seed=3)
    scene = RayScene(mesh)
    with shapekit.checked(False):  # compared with the reference below
        allh = scene.all_hits(o, d * 10)  # the rays start outside and leave the mesh behind
    counts = allh.counts
    assert (counts % 2 == 1).sum() <= 1e-3 * len(o) + 1
    assert counts.max() >= 4
    for i in np.flatnonzero(counts > 1)[:200]:
        t, mesh_id, _face = allh.ray(i)
        assert np.all(np.diff(t) >= 0) and np.all(mesh_id == 0)
    first = scene.intersect(o, d * 10)
    hit = counts > 0
    assert (hit == first.hit).mean() > 0.9999
    starts = allh.offsets[:-1][hit & first.hit]
    np.testing.assert_allclose(allh.t[starts], first.t[hit & first.hit], rtol=1e-6)
    expected = ref.all_hit_counts(ref_scene(mesh), o[:1000], d[:1000] * 10)
    differ = counts[:1000] != expected["counts"]
    assert not np.any(differ & ~expected["near_edge"])


# ---------------------------------------------------------------------- containment, distances
def test_contains_matches_reference_and_trimesh(shared_mesh):
    _, mesh = shared_mesh
    rng = np.random.default_rng(1)
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    pts = lo + rng.random((3000, 3)) * (hi - lo)
    scene = RayScene(mesh)
    got = scene.contains(pts)
    want = ref.contains(ref_scene(mesh), pts[:400])
    assert (got[:400] != want).sum() <= 1
    assert 0.05 < got.mean() < 0.95
    assert np.array_equal(scene.contains(pts, mesh_id=0), got)
    one = scene.contains(pts, directions=1)
    assert (one != got).mean() < 0.01
    trimesh = pytest.importorskip("trimesh")
    try:
        peer = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False).contains(pts[:500])
    except Exception as error:  # trimesh's contains needs rtree / embreex on some installs
        pytest.skip(f"trimesh.contains failed: {error}")
    assert (peer != got[:500]).mean() < 0.005


def test_closest_point_matches_brute_force(shared_mesh):
    _, mesh = shared_mesh
    rng = np.random.default_rng(2)
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    pts = lo - 0.2 * (hi - lo) + rng.random((200, 3)) * 1.4 * (hi - lo)
    with shapekit.checked(False):  # compared with the reference right here
        got = RayScene(mesh).closest_point(pts)
    want = ref.closest_point(ref_scene(mesh), pts)
    np.testing.assert_allclose(got.distance, want["distance"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(got.point - pts, axis=1), got.distance, rtol=1e-9, atol=1e-12)
    # The face may differ where several tie (closest to a shared vertex or edge); the point lies on it.
    tris, _, _ = ref.fan_triangles(mesh.face_offsets, mesh.face_indices)
    corners = [mesh.vertices[tris[got.face_id, k]] for k in range(3)]
    _, d2 = ref._closest_on_triangles(got.point, *corners)
    assert np.all(np.sqrt(np.diag(d2)) <= 1e-12 * np.linalg.norm(hi - lo) + 1e-15)


def test_signed_distance_on_a_sphere():
    v, f = icosphere(3)
    scene = RayScene((v, f))
    pts = np.array([[0, 0, 0], [0.5, 0.1, 0], [2, 0, 0], [0, -3, 0]], float)
    sd = scene.signed_distance(pts)
    assert sd[0] < 0 and sd[1] < 0 and sd[2] > 0 and sd[3] > 0
    np.testing.assert_allclose(sd, [-1, -0.49, 1, 2], atol=0.02)


# ---------------------------------------------------------------------- meshes: polygons, instances, updates
def test_quads_report_polygon_faces_and_interpolate(cube_quads):
    v, f = cube_quads
    scene = RayScene(shapekit.Mesh(v, f))
    rng = np.random.default_rng(4)
    o = np.c_[rng.random((500, 2)) * 0.98 + 0.01, np.full(500, -1.0)]
    hits = scene.intersect(o, np.tile([0, 0, 1.0], (500, 1)))
    assert np.all(hits.face_id == 0) and set(hits.triangle) <= {0, 1}
    np.testing.assert_allclose(hits.t, 1, atol=1e-6)
    np.testing.assert_allclose(hits.normal, np.tile([0, 0, -1], (500, 1)), atol=1e-6)
    # Interpolating the positions gives back the hit points; colours interpolate linearly.
    np.testing.assert_allclose(scene.interpolate(hits, v), hits.point, atol=1e-6)
    colours = v[:, :1] * 2.0
    np.testing.assert_allclose(scene.interpolate(hits, colours)[:, 0], 2 * hits.point[:, 0], atol=1e-6)
    allh = scene.all_hits(o, np.tile([0, 0, 1.0], (500, 1)))
    assert np.all(allh.counts == 2)  # the diagonal of each quad is not counted twice
    assert np.all(allh.face_id.reshape(-1, 2) == [0, 1])


def test_ray_through_shared_edge_counts_once(tetrahedron):
    cube = (
        np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float),
        np.array(
            [
                [0, 3, 2],
                [0, 2, 1],
                [4, 5, 6],
                [4, 6, 7],
                [0, 1, 5],
                [0, 5, 4],
                [1, 2, 6],
                [1, 6, 5],
                [2, 3, 7],
                [2, 7, 6],
                [3, 0, 4],
                [3, 4, 7],
            ]
        ),
    )
    scene = RayScene(cube)
    # Along the bottom diagonal's vertical plane: enters through edge (0, 2) of faces 0 and 1.
    allh = scene.all_hits([[0.3, 0.3, -1]], [[0, 0, 1.0]])
    assert allh.counts.tolist() == [2]
    assert scene.contains([[0.3, 0.3, 0.5], [0.5, 0.5, 0.5], [1.5, 0.5, 0.5]]).tolist() == [True, True, False]


def test_instances_with_transforms(tetrahedron):
    v, f = icosphere(2)
    from shapekit import transform

    M = transform.compose(transform.translation([3, 0, 0]), transform.rotation_z(0.3), transform.scaling([2, 1, 0.5]))
    S = transform.compose(transform.translation([-3, 1, 0]), transform.scaling([0.5, 0.5, 0.5]))
    scene = RayScene([(v, f), (v, f), (v, f)], transforms=[None, M, S])
    world = [transform.apply(T, v) for T in (np.eye(4), M, S)]
    shapes = [
        {"kind": "mesh", "vertices": w, "offsets": np.arange(0, 3 * len(f) + 1, 3), "indices": f.ravel()} for w in world
    ]
    allv = np.concatenate(world)
    o, d = random_rays(allv, 4000, seed=5)
    hits = scene.intersect(o, d)
    expected = ref.intersect(shapes, o, d)
    ok = ~expected["near_edge"]
    assert np.array_equal(hits.mesh_id[ok], expected["mesh_id"][ok])
    assert np.array_equal(hits.face_id[ok], expected["face_id"][ok])
    both = ok & hits.hit
    np.testing.assert_allclose(hits.t[both], expected["t"][both], rtol=1e-5, atol=1e-5)
    assert np.all(np.einsum("ij,ij->i", hits.normal[both], expected["normal"][both]) > 0.999)
    pts = allv.min(0) + np.random.default_rng(6).random((300, 3)) * (allv.max(0) - allv.min(0))
    cp = scene.closest_point(pts)
    np.testing.assert_allclose(cp.distance, ref.closest_point(shapes, pts)["distance"], rtol=1e-9, atol=1e-12)
    inside = scene.contains(pts)
    assert (inside != ref.contains(shapes, pts)).sum() <= 1
    with pytest.raises(ValueError, match="transforms"):
        RayScene([(v, f)], transforms=[M, S])


def test_update_refits_after_vertex_edits():
    v, f = icosphere(2)
    mesh = shapekit.Mesh(v, f)
    scene = RayScene(mesh)
    o, d = np.array([[0, 0, -5.0]]), np.array([[0, 0, 1.0]])
    assert scene.intersect(o, d).t[0] == pytest.approx(4, abs=1e-2)
    mesh.vertices[:, 2] += 2.0
    scene.update(0)
    assert scene.intersect(o, d).t[0] == pytest.approx(6, abs=1e-2)
    scene.update(0, v * 2)
    assert scene.intersect(o, d).t[0] == pytest.approx(3, abs=2e-2)
    assert scene.closest_point([[0, 0, 0]]).distance[0] == pytest.approx(2, abs=5e-2)  # faces inside the sphere
    with pytest.raises(ValueError, match="vertices"):
        scene.update(0, v[:5])


# ---------------------------------------------------------------------- quadrics
def test_sphere_hits_are_analytic():
    scene = RayScene()
    sid = scene.add_sphere(2.0, center=[1, 2, 3])
    rng = np.random.default_rng(7)
    o = rng.normal(size=(2000, 3)) * 5
    d = rng.normal(size=(2000, 3))
    hits = scene.intersect(o, d)
    expected = ref.intersect(reference_shapes(scene), o, d)
    assert np.array_equal(hits.hit, np.isfinite(expected["t"]))
    np.testing.assert_allclose(hits.t[hits.hit], expected["t"][hits.hit], rtol=1e-5)
    c = np.array([1, 2, 3])
    np.testing.assert_allclose(np.linalg.norm(hits.point[hits.hit] - c, axis=1), 2, rtol=1e-5)
    np.testing.assert_allclose(hits.normal[hits.hit], (hits.point[hits.hit] - c) / 2, atol=1e-4)
    assert np.all(hits.mesh_id[hits.hit] == sid)
    # From inside: the far root; behind the origin: a miss.
    h = scene.intersect([[1, 2, 3], [1, 2, 10]], [[1, 0, 0], [0, 0, 1]])
    assert h.t[0] == pytest.approx(2) and not h.hit[1]
    assert scene.all_hits([[1, 2, -10]], [[0, 0, 1]]).t.tolist() == pytest.approx([11, 15])
    assert scene.contains([[1, 2, 3], [1, 2, 5.5]]).tolist() == [True, False]
    assert scene.closest_point([[1, 2, 10]]).distance[0] == pytest.approx(5)


def test_quadric_coefficients_follow_the_text_order():
    """A..J is A x² + B y² + C z² + D xy + E xz + F yz + G x + H y + I z + J: E multiplies xz and
    F multiplies yz. The saddle x z = 1 (E = 1) is met by a vertical ray at x = 2 where z = 1/2,
    with the gradient (z, 0, x) as its normal; y z = 1 (F = 1) is met at y = 4, z = 1/4."""
    scene = RayScene()
    xz = scene.add_quadric([0, 0, 0, 0, 1, 0, 0, 0, 0, -1], [0.1, -1, 0.1], [5, 1, 5])
    yz = scene.add_quadric(
        [0, 0, 0, 0, 0, 1, 0, 0, 0, -1],
        [-1, 0.1, 0.1],
        [1, 5, 5],
        transform=np.array([[1, 0, 0, 20], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]]),
    )
    h = scene.intersect([[2, 0, 10], [20, 4, 10]], [[0, 0, -1], [0, 0, -1]])
    assert h.mesh_id.tolist() == [xz, yz]
    np.testing.assert_allclose(h.point, [[2, 0, 0.5], [20, 4, 0.25]], atol=1e-9)
    g = np.array([0.5, 0, 2.0])
    np.testing.assert_allclose(np.abs(h.normal[0]), g / np.linalg.norm(g), atol=1e-6)  # float32 normals
    g = np.array([0, 0.25, 4.0])
    np.testing.assert_allclose(np.abs(h.normal[1]), g / np.linalg.norm(g), atol=1e-6)
    # The numpy reference reads the coefficients in the same order.
    expected = ref.intersect(reference_shapes(scene), [[2, 0, 10], [20, 4, 10]], [[0, 0, -1], [0, 0, -1]])
    np.testing.assert_allclose(expected["t"], h.t, atol=1e-9)
    assert shapekit.implicit.quadric([0, 0, 0, 0, 1, 0, 0, 0, 0, -1])(2.0, 0.0, 0.5) == pytest.approx(0)
    assert shapekit.implicit.quadric([0, 0, 0, 0, 0, 1, 0, 0, 0, -1])(0.0, 4.0, 0.25) == pytest.approx(0)


def test_general_quadric_cylinder_and_hyperboloid():
    scene = RayScene()
    # x^2 + y^2 - 1 = 0 for |z| <= 1: an open cylinder.
    cyl = scene.add_quadric([1, 1, 0, 0, 0, 0, 0, 0, 0, -1], [-1, -1, -1], [1, 1, 1])
    # x^2 + y^2 - z^2 - 1 = 0 (one-sheet hyperboloid) around (10, 0, 0), |z| <= 2.
    hyp = scene.add_quadric([1, 1, -1, 0, 0, 0, -20, 0, 0, 99], [7, -3, -2], [13, 3, 2])
    h = scene.intersect(
        [[-5, 0, 0.5], [-5, 0, 1.5], [10, -10, 1.0], [0, 0, 0]], [[1, 0, 0], [1, 0, 0], [0, 1, 0], [0, 1, 0]]
    )
    # Ray 1 passes above the cylinder's box and meets the hyperboloid: (x - 10)^2 = 1 + 1.5^2.
    assert h.mesh_id.tolist() == [cyl, hyp, hyp, cyl]
    assert h.t[0] == pytest.approx(4) and h.t[3] == pytest.approx(1)
    assert h.t[1] == pytest.approx(15 - np.sqrt(3.25))
    assert h.t[2] == pytest.approx(10 - np.sqrt(2))
    np.testing.assert_allclose(h.normal[0], [-1, 0, 0], atol=1e-6)
    n = np.array([0, -np.sqrt(2), -1.0])
    np.testing.assert_allclose(h.normal[2], n / np.linalg.norm(n), atol=1e-5)
    rng = np.random.default_rng(8)
    o, d = rng.normal(size=(3000, 3)) * 6 + [5, 0, 0], rng.normal(size=(3000, 3))
    got = scene.intersect(o, d)
    expected = ref.intersect(reference_shapes(scene), o, d)
    assert np.array_equal(got.mesh_id, expected["mesh_id"])
    np.testing.assert_allclose(got.t[got.hit], expected["t"][got.hit], rtol=1e-5, atol=1e-6)
    assert np.array_equal(scene.all_hits(o, d).counts, ref.all_hit_counts(reference_shapes(scene), o, d)["counts"])


def test_placed_quadrics_are_intersected_in_their_own_frame():
    from shapekit import transform as T

    scene = RayScene()
    # The unit sphere scaled to semi-axes (3, 1, 1), turned 90 degrees about z, moved to (0, 0, 5):
    # an ellipsoid whose long axis is y.
    place = T.compose(T.translation([0, 0, 5]), T.rotation_z(np.pi / 2), T.scaling([3, 1, 1]))
    ell = scene.add_quadric([1, 1, 1, 0, 0, 0, 0, 0, 0, -1], [-1, -1, -1], [1, 1, 1], transform=place)
    # An open cylinder x^2 + y^2 = 1, |z| <= 1, laid along x by a turn about y, moved to (0, 0, -5).
    lay = T.compose(T.translation([0, 0, -5]), T.rotation_y(np.pi / 2))
    cyl = scene.add_quadric([1, 1, 0, 0, 0, 0, 0, 0, 0, -1], [-1, -1, -1], [1, 1, 1], transform=lay)
    o = np.array([[0, -10, 5], [-10, 0, 5], [0.5, 0, 0], [1.5, 0, 0], [0, 0, 0]], float)
    d = np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1], [0, 0, -1], [0, 0, 1]], float)
    h = scene.intersect(o, d)
    assert h.mesh_id.tolist() == [ell, ell, cyl, -1, ell]
    np.testing.assert_allclose(h.t[:3], [10 - 3, 10 - 1, 4], atol=1e-9)  # long axis 3 along y, 1 along x
    assert h.t[4] == pytest.approx(4)
    np.testing.assert_allclose(h.normal[0], [0, -1, 0], atol=1e-6)
    np.testing.assert_allclose(h.normal[2], [0, 0, 1], atol=1e-6)  # the cylinder's top, seen from above
    # Random rays against the reference, which maps the rays into each quadric's frame instead.
    rng = np.random.default_rng(4)
    o, d = rng.normal(size=(4000, 3)) * 5, rng.normal(size=(4000, 3))
    got = scene.intersect(o, d)
    expected = ref.intersect(reference_shapes(scene), o, d)
    assert np.array_equal(got.mesh_id, expected["mesh_id"])
    np.testing.assert_allclose(got.t[got.hit], expected["t"][got.hit], rtol=1e-6, atol=1e-6)
    assert np.all(np.einsum("ij,ij->i", got.normal[got.hit], expected["normal"][got.hit]) > 1 - 1e-5)
    assert np.array_equal(scene.all_hits(o, d).counts, ref.all_hit_counts(reference_shapes(scene), o, d)["counts"])
    with pytest.raises(ValueError, match="singular"):
        scene.add_quadric([1, 1, 1, 0, 0, 0, 0, 0, 0, -1], [-1] * 3, [1] * 3, transform=np.diag([1.0, 0, 1, 1]))


def test_winding_number_is_one_inside_zero_outside_and_fractional_at_holes(shared_mesh):
    _name, mesh = shared_mesh
    scene = RayScene(mesh)
    rng = np.random.default_rng(2)
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    pts = lo + rng.random((300, 3)) * (hi - lo)
    w = scene.winding_number(pts)
    inside = scene.contains(pts, method="vote")
    far = scene.closest_point(pts).distance > 1e-3 * np.linalg.norm(hi - lo)
    np.testing.assert_allclose(w[far & inside], 1.0, atol=1e-6)
    np.testing.assert_allclose(w[far & ~inside], 0.0, atol=1e-6)
    np.testing.assert_allclose(w[:40], ref.winding_number(ref_scene(mesh), pts[:40]), atol=1e-9)


def _sphere_with_holes_on_rays(directions):
    """An icosphere with the faces removed that the rays from its centre along ``directions``
    leave through: parity along those directions says 'outside' for the centre."""
    v, f = icosphere(3)
    exits = RayScene((v, f)).intersect(np.zeros((len(directions), 3)), directions).face_id
    keep = np.setdiff1d(np.arange(len(f)), exits)
    return v, f[keep], exits


def test_split_votes_fall_back_to_the_winding_number():
    # The centre's first and third vote directions leave through holes: votes go outside,
    # inside, outside. The vote alone says outside; the winding number (nearly 1) says inside.
    v, f, _removed = _sphere_with_holes_on_rays(ref.CONTAINS_DIRECTIONS[[0, 2]])
    scene = RayScene((v, f))
    centre = np.zeros((1, 3))
    assert not scene.contains(centre, method="vote")[0]
    assert scene.contains(centre)[0]  # default "vote+winding"
    assert scene.contains(centre, method="winding")[0]
    w = scene.winding_number(centre)[0]
    assert 0.95 < w < 1
    assert w == pytest.approx(
        ref.winding_number(
            [{"kind": "mesh", "vertices": v, "offsets": 3 * np.arange(len(f) + 1), "indices": f.ravel()}], centre
        )[0],
        abs=1e-12,
    )
    with shapekit.checked():  # the reference follows the same vote-then-winding rule
        for method in ("vote", "vote+winding", "winding"):
            scene.contains(np.array([[0, 0, 0], [0.3, 0.1, -0.2], [2, 0, 0]]), method=method)
    # An open hemisphere: winding number 1/2 at the centre of its rim's disc.
    keep = f[v[f].mean(axis=1)[:, 2] > 0]
    half = RayScene((v, keep)).winding_number(np.array([[0, 0, 1e-3], [0, 0, 5.0]]))
    assert half[0] == pytest.approx(0.5, abs=0.02) and abs(half[1]) < 0.01
    with pytest.raises(ValueError, match="method must be"):
        scene.contains(centre, method="parity")
    quadrics = RayScene()
    quadrics.add_sphere(1)
    with pytest.raises(ValueError, match="meshes only"):
        quadrics.contains(centre, method="winding")


def test_contains_near_and_far_from_a_closed_surface_is_the_side_the_point_lies_on():
    """Points moved off an icosphere's faces along their normals by 1e-5 to 0.1 (the sphere's
    radius is 1) are inside exactly when moved inward (it is convex), as the winding number says
    too; where one ray's crossings are clear, that ray decides, elsewhere the vote does."""
    v, f = icosphere(4)
    scene = RayScene((v, f))
    rng = np.random.default_rng(11)
    face = rng.integers(len(f), size=6000)
    corners = v[f[face]]
    on = np.einsum("ij,ijk->ik", rng.dirichlet([1, 1, 1], size=len(face)), corners)
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    offset = rng.choice([-1.0, 1.0], size=len(face)) * 10 ** rng.uniform(-5, -1, size=len(face))
    pts = on + offset[:, None] * normal
    for method in ("vote", "vote+winding"):
        np.testing.assert_array_equal(scene.contains(pts, method=method), offset < 0)
    np.testing.assert_array_equal(scene.winding_number(pts) > 0.5, offset < 0)


def test_contains_on_closed_non_manifold_and_unwelded_meshes(tetrahedron, cube_quads):
    v, f = tetrahedron
    # Two tetrahedra (one turned half a turn about z) sharing only the edge from the origin to
    # (0, 0, 1): four faces meet there, every edge is used twice or four times (closed mod 2).
    turned = v * [-1, -1, 1]
    pair = (np.vstack([v, turned[1:3]]), np.vstack([f, np.where(f == 1, 4, np.where(f == 2, 5, f))]))
    pts = [[0.25, 0.25, 0.25], [-0.25, -0.25, 0.25], [0.25, -0.25, 0.25], [1, 1, 1], [0.2, 0.1, 0.5]]
    assert RayScene(pair).contains(pts).tolist() == [True, True, False, False, True]
    # A cube whose quads have vertices of their own: open by its indices, the vote decides.
    cv, cf = cube_quads
    unwelded = (cv[cf.ravel()], np.arange(cf.size).reshape(cf.shape))
    centres = [[0.5, 0.5, 0.5], [0.1, 0.9, 0.3], [1.5, 0.5, 0.5], [0.5, 0.5, -0.01]]
    assert RayScene(unwelded).contains(centres).tolist() == [True, True, False, False]
    assert RayScene(cube_quads).contains(centres).tolist() == [True, True, False, False]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["bunny.off", "cube1.off"])
def test_100k_random_rays_match_the_reference(name):
    mesh = shapekit.load(shared_path("meshes", name))
    o, d = random_rays(mesh.vertices, 100_000, seed=5)
    expected = ref.intersect(ref_scene(mesh), o, d)
    hits = RayScene(mesh).intersect(o, d)
    hit_ref = np.isfinite(expected["t"])
    differ = (hits.hit != hit_ref) | (hits.hit & hit_ref & (hits.face_id != expected["face_id"]))
    assert not np.any(differ & ~expected["near_edge"])
    assert differ.sum() <= 10, f"{differ.sum()} of 100000 rays disagree (all through edges)"  # under 0.01%
    same = hits.hit & hit_ref & ~differ
    # float32 traversal: a ray grazing its triangle at a shallow angle may carry ~1e-4 in t.
    np.testing.assert_allclose(hits.t[same], expected["t"][same], rtol=1e-4, atol=1e-5)


def test_mixed_scene_in_checked_mode():
    v, f = icosphere(2)
    scene = RayScene([(v, f)], transforms=[np.diag([1.0, 1, 1, 1])])
    scene.add_sphere(1, center=[4, 0, 0])
    scene.add_quadric([1, 1, 0, 0, 0, 0, 0, 0, 0, -1], [-9, -9, 3], [9, 9, 5])
    o, d = random_rays(np.array([[-2, -2, -2], [6, 2, 6]], float), 500, seed=9)
    with shapekit.checked():
        hits = scene.intersect(o, d)
        scene.occluded(o, d)
        scene.all_hits(o, d)
        scene.closest_point(o[:50])
        scene.contains(o[:100] * 0.3)
    assert set(np.unique(hits.mesh_id)) >= {-1, 0, 1}


def test_coincident_faces_tie_in_the_reference_and_pass_checked_mode():
    # The box's face 3 stored twice (as face 12): a ray through it hits both copies at t = 2.5 and
    # either is a right first hit; the reference marks the ray tied and checked mode accepts it.
    box = shapekit.primitives.box()
    triangles = box.face_indices.reshape(-1, 3)
    scene = RayScene([(box.vertices, np.vstack([triangles, triangles[3]]))])
    o = np.array([[3.0, -0.2, 0.3], [3.0, 0.2, -0.3], [0.0, 0.1, 3.0]])
    d = np.array([[-1.0, 0, 0], [-1.0, 0, 0], [0, 0, -1.0]])
    expected = ref.intersect(reference_shapes(scene), o, d)
    assert expected["face_id"].tolist() == [3, 2, 11] and expected["tied"].tolist() == [True, False, False]
    np.testing.assert_allclose(expected["t"], 2.5)
    with shapekit.checked():
        hits = scene.intersect(o, d)
    assert hits.face_id[0] in (3, 12) and hits.face_id[1:].tolist() == [2, 11]
    # A sphere (another shape) through the same point ties across shapes.
    scene.add_sphere(0.5, center=[0.0, -0.2, 0.3])
    expected = ref.intersect(reference_shapes(scene), o[:1], d[:1])
    assert expected["tied"].tolist() == [True] and expected["t"][0] == pytest.approx(2.5)
    with shapekit.checked():
        hits = scene.intersect(o[:1], d[:1])
    assert hits.t[0] == pytest.approx(2.5, rel=1e-6)


# ---------------------------------------------------------------------- bad input, empty scenes
def test_bad_rays_raise_naming_the_ray(tetrahedron):
    scene = RayScene(tetrahedron)
    o = np.zeros((5, 3))
    d = np.tile([0, 0, 1.0], (5, 1))
    bad = d.copy()
    bad[3] = [np.nan, 0, 1]
    with pytest.raises(ValueError, match="ray 3 has a non-finite direction"):
        scene.intersect(o, bad)
    bad_o = o.copy()
    bad_o[2, 1] = np.inf
    with pytest.raises(ValueError, match="ray 2 has a non-finite origin"):
        scene.occluded(bad_o, d)
    zero = d.copy()
    zero[4] = 0
    with pytest.raises(ValueError, match="ray 4 has a zero-length direction"):
        scene.all_hits(o, zero)
    with pytest.raises(ValueError, match="ray 1 has tnear"):
        scene.intersect(o, d, tnear=[0, 2, 0, 0, 0], tfar=1.0)
    with pytest.raises(ValueError, match="directions has 4"):
        scene.intersect(o, d[:4])
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        scene.intersect(o[:, :2], d[:, :2])
    with pytest.raises(ValueError, match="tfar must be a scalar or have shape"):
        scene.intersect(o, d, tfar=[1, 2])
    with pytest.raises(ValueError, match="points must have shape"):
        scene.contains(np.zeros(3))
    with pytest.raises(ValueError, match="quality"):
        RayScene(tetrahedron, quality="best")
    with pytest.raises(ValueError, match="radius"):
        scene.add_sphere(-1)
    with pytest.raises(ValueError, match="10 coefficients"):
        scene.add_quadric([1, 2, 3], [0, 0, 0], [1, 1, 1])
    with pytest.raises(ValueError, match="singular"):
        RayScene(tetrahedron, transforms=[np.zeros((4, 4)) + np.diag([0, 0, 0, 1.0])])
    with pytest.raises(ValueError, match="refers to vertex"):
        RayScene([(tetrahedron[0], [[0, 1, 9]])])


def test_empty_scene_misses_everything():
    scene = RayScene()
    o, d = np.zeros((3, 3)), np.tile([0, 0, 1.0], (3, 1))
    hits = scene.intersect(o, d)
    assert np.all(np.isinf(hits.t)) and np.all(hits.mesh_id == -1) and np.all(np.isnan(hits.point))
    assert not scene.occluded(o, d).any()
    assert scene.all_hits(o, d).counts.tolist() == [0, 0, 0]
    assert not scene.contains(o).any()
    cp = scene.closest_point(o)
    assert np.all(np.isinf(cp.distance)) and np.all(cp.face_id == -1)
    empty = scene.intersect(np.zeros((0, 3)), np.zeros((0, 3)))
    assert len(empty) == 0


def test_depth_image_of_a_sphere():
    v, f = icosphere(3)
    scene = RayScene(shapekit.Mesh(v, f), quality="high")
    ys, xs = np.mgrid[-1.2:1.2:64j, -1.2:1.2:64j]
    o = np.c_[xs.ravel(), ys.ravel(), np.full(xs.size, 5.0)]
    depth = scene.intersect(o, np.tile([0, 0, -1.0], (len(o), 1))).t.reshape(64, 64)
    r2 = xs**2 + ys**2
    inside = r2 < 0.95
    np.testing.assert_allclose(depth[inside], 5 - np.sqrt(1 - r2[inside]), atol=0.03)  # chords of the icosphere
    assert np.all(np.isinf(depth[r2 > 1.01]))


def test_concurrent_queries_share_one_scene():
    from concurrent.futures import ThreadPoolExecutor

    v, f = icosphere(3)
    scene = RayScene((v, f))  # not committed yet: the first queries race to build it
    o, d = random_rays(v, 8000, seed=11)
    with shapekit.checked(False), ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda _: scene.intersect(o, d).face_id, range(4)))
    for r in results[1:]:
        assert np.array_equal(r, results[0])


# ---------------------------------------------------------------------- closest points on general quadrics
SPHERE_Q = [1, 1, 1, 0, 0, 0, 0, 0, 0, -1]


def quadric_scene(q, lo, hi, transform=None):
    scene = RayScene()
    scene.add_quadric(q, lo, hi, transform=transform)
    return scene


def assert_matches_reference(scene, pts, rtol=1e-9):
    with shapekit.checked(False):  # compared with the reference right here
        got = scene.closest_point(pts)
    want = ref.closest_point(reference_shapes(scene), pts)
    np.testing.assert_allclose(got.distance, want["distance"], rtol=rtol, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(got.point - pts, axis=1), got.distance, rtol=1e-12, atol=1e-12)
    return got


def on_quadric(scene, got, shape=0):
    """|f| / |grad f| at the closest points in the quadric's own frame, and the local points."""
    s = reference_shapes(scene)[shape]
    A, b, c, N = ref.world_quadric(s)
    x = got.point
    f = np.einsum("ni,ij,nj->n", x, A, x) + x @ b + c
    return np.abs(f) / np.linalg.norm(2 * x @ A + b, axis=1), x @ N[:, :3].T + N[:, 3]


def test_closest_point_on_quadric_spheres_and_ellipsoids():
    rng = np.random.default_rng(20)
    # The unit sphere as a general quadric, and moved to (1, -2, 0.5) with radius 2: closed form.
    scene = quadric_scene(SPHERE_Q, [-1] * 3, [1] * 3)
    moved = quadric_scene([1, 1, 1, 0, 0, 0, -2, 4, -1, 1 + 4 + 0.25 - 4], [-1, -4, -1.5], [3, 0, 2.5])
    pts = rng.normal(size=(400, 3)) * 2
    got = scene.closest_point(pts)
    r = np.linalg.norm(pts, axis=1)
    np.testing.assert_allclose(got.distance, np.abs(r - 1), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(got.point, pts / r[:, None], atol=1e-12)
    assert np.all(got.mesh_id == 0) and np.all(got.face_id == 0)
    c = np.array([1, -2, 0.5])
    np.testing.assert_allclose(
        moved.closest_point(pts + c).distance, np.abs(np.linalg.norm(pts, axis=1) - 2), atol=1e-12
    )
    # The centre: every point is nearest; a point on the sphere: itself.
    np.testing.assert_allclose(scene.closest_point([[0, 0, 0], [0.6, 0, 0.8]]).distance, [1, 0], atol=1e-12)
    # An ellipsoid x^2 / 4 + y^2 + z^2 / 0.25 = 1, against the reference and on the surface.
    ell = quadric_scene([0.25, 1, 4, 0, 0, 0, 0, 0, 0, -1], [-2, -1, -0.5], [2, 1, 0.5])
    pts = rng.normal(size=(300, 3)) * [2, 1, 0.6]
    got = assert_matches_reference(ell, pts)
    residual, _ = on_quadric(ell, got)
    assert residual.max() < 1e-12
    # Points on the symmetry planes, where a pole's numerator vanishes: inside, on the major
    # axis, the nearest points form a circle-like pair at lambda = -1/2 (x = 0.3 / 0.75).
    round_ = quadric_scene([0.25, 1, 1, 0, 0, 0, 0, 0, 0, -1], [-2, -1, -1], [2, 1, 1])
    d = round_.closest_point([[0.3, 0, 0], [0, 0, 0], [3, 0, 0], [0, 0, 0.5]]).distance
    np.testing.assert_allclose(d, [np.sqrt(0.01 + 0.96), 1, 1, 0.5], atol=1e-12)


def test_closest_point_on_a_clipped_cylinder_is_on_the_rim_beyond_its_ends():
    scene = quadric_scene([1, 1, 0, 0, 0, 0, 0, 0, 0, -1], [-1, -1, -1], [1, 1, 1])  # x^2 + y^2 = 1, |z| <= 1
    rng = np.random.default_rng(21)
    phi = rng.random(500) * 2 * np.pi
    rho = rng.random(500) * 3
    z = rng.uniform(-4, 4, 500)
    pts = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=1)
    got = scene.closest_point(pts)
    beyond = np.abs(z) > 1
    want = np.where(beyond, np.hypot(rho - 1, np.abs(z) - 1), np.abs(rho - 1))
    np.testing.assert_allclose(got.distance, want, rtol=1e-12, atol=1e-12)
    rim = got.point[beyond]
    np.testing.assert_allclose(np.abs(rim[:, 2]), 1, atol=1e-12)  # on the rim circle
    np.testing.assert_allclose(np.hypot(rim[:, 0], rim[:, 1]), 1, atol=1e-12)
    np.testing.assert_allclose(np.arctan2(rim[:, 1], rim[:, 0]) % (2 * np.pi), phi[beyond], atol=1e-9)
    # On the axis (every direction ties) and at the rim itself.
    np.testing.assert_allclose(
        scene.closest_point([[0, 0, 0], [0, 0, 3], [1, 0, 1]]).distance, [1, np.sqrt(5), 0], atol=1e-12
    )
    assert_matches_reference(scene, pts[:300])


def test_closest_point_on_hyperboloid_and_paraboloid():
    # x^2 + y^2 - z^2 = 1 (one sheet), |z| <= 2: from the axis point (0, 0, h) the nearest points
    # are the circle at z = h / 2 (distance^2 = 1 + h^2 / 2); from (1.5, 0, 0) the waist.
    hyp = quadric_scene([1, 1, -1, 0, 0, 0, 0, 0, 0, -1], [-3, -3, -2], [3, 3, 2])
    d = hyp.closest_point([[0, 0, 1.0], [0, 0, -2.0], [1.5, 0, 0]]).distance
    np.testing.assert_allclose(d, [np.sqrt(1.5), np.sqrt(3), 0.5], atol=1e-12)
    # Two sheets x^2 + y^2 - z^2 = -1 and the paraboloid z = x^2 + y^2 (a singular A).
    two = quadric_scene([1, 1, -1, 0, 0, 0, 0, 0, 0, 1], [-2, -2, -2], [2, 2, 2])
    par = quadric_scene([1, 1, 0, 0, 0, 0, 0, 0, -1, 0], [-1.5, -1.5, -1], [1.5, 1.5, 2])
    # On the axis: (0, 0, h) with h > 1/2 is sqrt(h - 1/4) away, below that the vertex, h.
    d = par.closest_point([[0, 0, 1.0], [0, 0, 0.3], [0, 0, -0.5]]).distance
    np.testing.assert_allclose(d, [np.sqrt(0.75), 0.3, 0.5], atol=1e-12)
    rng = np.random.default_rng(22)
    for scene in (hyp, two, par):
        pts = rng.normal(size=(300, 3)) * 1.5
        got = assert_matches_reference(scene, pts)
        residual, local = on_quadric(scene, got)
        assert residual.max() < 1e-10
        lo, hi = reference_shapes(scene)[0]["lo"], reference_shapes(scene)[0]["hi"]
        assert np.all((local >= lo - 1e-9) & (local <= hi + 1e-9))


def test_closest_point_on_placed_quadrics():
    from shapekit import transform as T

    # The unit sphere scaled to semi-axes (3, 1, 0.5), turned and moved: a non-rigid placement,
    # solved in world space. From 2 units beyond the end of its long axis: distance 2.
    place = T.compose(T.translation([1, -1, 2]), T.rotation_z(0.7), T.rotation_x(0.4), T.scaling([3, 1, 0.5]))
    scene = quadric_scene(SPHERE_Q, [-1] * 3, [1] * 3, transform=place)
    tip = (place @ [5 / 3, 0, 0, 1])[:3]
    got = scene.closest_point([tip])
    assert got.distance[0] == pytest.approx(2, abs=1e-12)
    np.testing.assert_allclose(got.point[0], (place @ [1, 0, 0, 1])[:3], atol=1e-12)
    rng = np.random.default_rng(23)
    pts = (rng.normal(size=(300, 3)) * 2.5) + [1, -1, 2]
    assert_matches_reference(scene, pts)
    # A sheared cylinder cut by its (placed) box: faces are parallelograms in the world.
    shear = T.compose(T.rotation_y(0.5), np.array([[1, 0.5, 0, 0], [0, 1, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1.0]]))
    cyl = quadric_scene([1, 1, 0, 0, 0, 0, 0, 0, 0, -1], [-1, -1, -1], [1, 1, 1], transform=shear)
    assert_matches_reference(cyl, rng.normal(size=(300, 3)) * 2)


def test_closest_point_random_points_on_general_quadrics_vs_reference():
    rng = np.random.default_rng(24)
    quadrics = [
        ([1, 2, -0.5, 0.3, 0.2, -0.4, 0.1, 0.2, 0.3, -1], [-1.2, -1, -0.8], [1, 1.1, 0.9]),  # tilted hyperboloid
        ([1, -1, 0, 0, 0, 0, 0, 0, -1, 0], [-1.5] * 3, [1.5] * 3),  # saddle z = x^2 - y^2
        ([1, 1, -1, 0, 0, 0, 0, 0, 0, 0], [-1, -1, 0], [1, 1, 1]),  # cone, apex on a face
        ([0, 0, 0, 0, 0, 0, 1, 1, 1, -0.5], [-1] * 3, [1] * 3),  # a plane
        ([1, 0, 0, 0, 0, 0, 0, 1, 0, 0], [-1] * 3, [1] * 3),  # parabolic cylinder
    ]
    for q, lo, hi in quadrics:
        scene = quadric_scene(q, lo, hi)
        assert_matches_reference(scene, rng.normal(size=(300, 3)) * 1.5)
    # The cone's apex is the nearest point from below.
    cone = quadric_scene(*quadrics[2][:3])
    assert cone.closest_point([[0.2, 0.1, -1.0]]).distance[0] == pytest.approx(np.sqrt(1.05), abs=1e-12)
    # A box missing the surface: no closest point on it.
    empty = quadric_scene(SPHERE_Q, [2, 2, 2], [3, 3, 3])
    got = empty.closest_point([[0, 0, 0]])
    assert got.mesh_id[0] == -1 and np.isinf(got.distance[0])


def test_signed_distance_of_a_closed_ellipsoid():
    scene = quadric_scene([0.25, 1, 4, 0, 0, 0, 0, 0, 0, -1], [-2.5, -1.5, -1], [2.5, 1.5, 1])
    rng = np.random.default_rng(25)
    pts = rng.normal(size=(300, 3)) * [1.5, 0.8, 0.4]
    inside = pts[:, 0] ** 2 / 4 + pts[:, 1] ** 2 + 4 * pts[:, 2] ** 2 < 1
    assert 0.2 < inside.mean() < 0.8
    sd = scene.signed_distance(pts)
    assert np.array_equal(sd < 0, inside)
    want = ref.closest_point(reference_shapes(scene), pts)["distance"]
    np.testing.assert_allclose(np.abs(sd), want, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(scene.signed_distance([[0, 0, 0], [0, 0, 1]]), [-0.5, 0.5], atol=1e-12)


def test_closest_point_mixed_scene_in_checked_mode():
    from shapekit import transform as T

    v, f = icosphere(2)
    scene = RayScene([(v, f)], transforms=[T.translation([-3, 0, 0])])
    scene.add_sphere(1, center=[3, 0, 0])
    cyl = scene.add_quadric(
        [1, 1, 0, 0, 0, 0, 0, 0, 0, -1], [-1, -1, -1], [1, 1, 1], transform=T.translation([0, 3, 0])
    )
    hyp = scene.add_quadric(
        [1, 1, -1, 0, 0, 0, 0, 0, 0, -1],
        [-2, -2, -1],
        [2, 2, 1],
        transform=T.compose(T.translation([0, -3, 0]), T.scaling([0.5, 0.5, 1])),
    )
    rng = np.random.default_rng(26)
    pts = rng.normal(size=(200, 3)) * 3
    with shapekit.checked():
        got = scene.closest_point(pts)
        scene.signed_distance(pts[:50])
    assert set(np.unique(got.mesh_id)) == {0, 1, cyl, hyp}
    want = ref.closest_point(reference_shapes(scene), pts)
    np.testing.assert_allclose(got.distance, want["distance"], rtol=1e-9)
    assert np.array_equal(got.mesh_id, want["mesh_id"])
    # Checked mode reports a wrong answer (here: a tampered core result).
    real = scene._scene.closest_point

    class Tampered:
        def __getattr__(self, name):
            return getattr(scene._scene_real, name)

        def closest_point(self, p):
            point, mesh_id, face_id, distance = real(p)
            return point, mesh_id, face_id, distance * 1.01

    scene._scene_real, scene._scene = scene._scene, Tampered()
    with shapekit.checked(), pytest.raises(Exception, match="closest_point"):
        scene.closest_point(pts[:20])


def test_huge_ray_origins_are_traced_not_aborted():
    # Embree asserts on origins beyond 1.844e18: these once killed the interpreter through every
    # entry point. A far ray is clipped to the scene's box; its t is still the caller's t.
    out = run_isolated("""
        import numpy as np
        from shapekit import primitives, rendering
        from shapekit.rays import RayScene
        sphere = primitives.icosphere(2)
        scene = RayScene(sphere)
        hits = scene.intersect([[0, 0, 1e19]], [[0, 0, -1]])
        assert abs(hits.t[0] - (1e19 - 1)) <= 1e19 * 1e-15, hits.t
        assert hits.hit.tolist() == [True] and hits.normal[0, 2] > 0.9, hits.normal
        assert scene.occluded([[0, 0, -3e20]], [[0, 0, 1]]).tolist() == [True]
        assert scene.occluded([[5, 0, -3e20]], [[0, 0, 1]]).tolist() == [False]
        counts = scene.all_hits([[0, 0, 1e30], [1e25, 0, 0]], [[0, 0, -1], [-1, 0, 0]]).counts
        assert counts.tolist() == [2, 2], counts
        assert scene.contains([[0, 0, 1e19], [0, 0, 0]]).tolist() == [False, True]
        d = scene.signed_distance([[0, 0, 1e19]])
        assert abs(d[0] - 1e19) <= 1e4, d
        print("ok")
    """)
    assert out.strip() == "ok"


def test_huge_ray_origins_through_csg_surfaces_and_renderer():
    out = run_isolated(
        """
        import numpy as np
        from shapekit import csg, primitives, rendering, surfaces
        tree = csg.Tree(csg.Union(csg.Primitive("icosphere"), csg.Primitive("box")))
        t, leaf = tree.ray_cast([[0, 0, 1e19]], [[0, 0, -1]])
        assert np.isfinite(t[0]) and leaf[0] >= 0, (t, leaf)
        hits = surfaces.sphere(1.0).intersect_rays([[0, 0, 1e19]], [[0, 0, -1]])
        assert np.isfinite(hits.t[0]), hits
        camera = rendering.Camera(position=(0, 0, 1e19), near=1e18, far=2e19, fov_y=1e-18, width=8, height=8)
        rendering.render_mesh(primitives.icosphere(2), camera, algorithm="raytrace")
        print("ok")
    """,
        checked=False,
    )  # the references trace in double from 1e19: thousands of units off
    assert out.strip() == "ok"


def test_scene_coordinates_beyond_the_embree_limit_are_refused():
    v, f = icosphere(1)
    with pytest.raises(ValueError, match=r"2e\+?18.*1e\+?18|beyond \+-1e18"):
        RayScene((v * 2e18, f))
    with pytest.raises(ValueError, match="beyond"):
        RayScene().add_sphere(1.0, center=[3e18, 0, 0])


def test_tiny_and_huge_ray_directions_hit_what_they_point_at():
    scene = RayScene(icosphere(3))
    o = np.array([[0.0, 0.0, 5.0]] * 3)
    d = np.array([[0, 0, -1e-20], [0, 0, -1e20], [0, 0, -1]])
    hits = scene.intersect(o, d)
    # t is in units of the given direction: the same hit point for every scale.
    assert np.allclose(hits.point, [[0, 0, 1]] * 3, atol=1e-3)
    assert np.allclose(hits.t * np.abs(d[:, 2]), hits.t[2], rtol=1e-6)
    assert scene.all_hits(o, d).counts.tolist() == [2, 2, 2]


def test_updates_and_additions_wait_for_concurrent_queries():
    # RayScene.update() / add_mesh() while other threads queried the scene once aborted (Embree
    # buffers changed under a traversal). Each query must see one whole state of the scene.
    out = run_isolated(
        """
        import threading
        import numpy as np
        from shapekit import primitives
        from shapekit.rays import RayScene
        sphere = primitives.icosphere(3)
        small, large = sphere.vertices.copy(), sphere.vertices * 2.0
        scene = RayScene(sphere)
        n = 4096
        origins = np.tile([0.0, 0.0, 3.0], (n, 1))
        directions = np.tile([0.0, 0.0, -1.0], (n, 1))
        stop = threading.Event()
        seen, errors = set(), []

        def query():
            while not stop.is_set():
                try:
                    t = scene.intersect(origins, directions).t
                    scene.contains([[0.0, 0.0, 0.0]])
                except Exception as error:  # recorded: the test fails on any
                    errors.append(repr(error))
                    return
                values = np.unique(np.round(t, 4))
                if len(values) != 1:  # a torn state: some rays saw the old mesh, some the new
                    errors.append(f"mixed hit distances {values}")
                seen.add(float(values[0]))

        threads = [threading.Thread(target=query) for _ in range(3)]
        for thread in threads:
            thread.start()
        for k in range(60):
            scene.update(0, large if k % 2 == 0 else small)
            if k % 20 == 0:
                scene.add_mesh(primitives.icosphere(1, center=(10.0, 0.0, 0.0)))
        stop.set()
        for thread in threads:
            thread.join()
        assert not errors, errors[:3]
        assert 1 <= len(seen) <= 2, seen
        print("ok")
    """,
        timeout=300,
    )
    assert out.strip() == "ok"


def test_random_rays_start_on_the_sphere_and_aim_into_the_box():
    mesh = shapekit.primitives.icosphere(2, radius=2.0, center=(1, -1, 3))
    origins, directions = random_rays(mesh, 5000, seed=3)
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    radius = np.linalg.norm(hi - lo)
    np.testing.assert_allclose(np.linalg.norm(origins - (lo + hi) / 2, axis=1), radius)
    targets = origins + directions
    assert np.all((targets >= lo) & (targets <= hi))
    # Uniform on the sphere: the mean direction from the centre is near zero.
    assert np.linalg.norm((origins - (lo + hi) / 2).mean(0)) < 0.05 * radius
    again, _ = random_rays(mesh.vertices, 5000, seed=3)
    np.testing.assert_array_equal(origins, again)
    with pytest.raises(ValueError, match="at least one point"):
        random_rays(np.zeros((0, 3)), 4)


def test_interpolation_on_quads_is_bilinear():
    from shapekit import polygons

    v = np.array([[-1, -1, 0], [1, -1, 0.2], [1.2, 1, 0], [-1, 0.9, -0.1]])
    values = np.array([0.0, 1.0, 5.0, 2.0])
    scene = RayScene(shapekit.Mesh(v, [[0, 1, 2, 3]]))
    rng = np.random.default_rng(2)
    targets = polygons.bilinear_point(np.broadcast_to(v, (400, 4, 3)), rng.uniform(0.05, 0.95, (400, 2)))
    origins = targets + [0.0, 0.0, 3.0]
    hits = scene.intersect(origins, targets - origins)
    assert hits.hit.all()
    uv = polygons.bilinear_coordinates(np.broadcast_to(v, (400, 4, 3)), hits.point)
    expected = polygons.bilinear_interpolate(np.broadcast_to(values, (400, 4)), uv)
    np.testing.assert_allclose(scene.interpolate(hits, values, quads="bilinear"), expected, atol=1e-9)
    # The triangle fan gives other values off the diagonal's triangles.
    assert np.abs(scene.interpolate(hits, values) - expected).max() > 0.1


# ---------------------------------------------------------------------- far from the origin, tiny
def _far_case(offset, size=10.0, n=3000, seed=0):
    """An icosphere of radius `size` moved by `offset` along a skew axis, rays from around it
    into its box, points in its box, and its centre C."""
    v, f = icosphere(2, size)
    v = v + offset * np.array([1.0, -0.5, 0.25])
    rng = np.random.default_rng(seed)
    lo, hi = v.min(0), v.max(0)
    c = (lo + hi) / 2
    g = rng.normal(size=(n, 3))
    o = c + 3 * size * g / np.linalg.norm(g, axis=1, keepdims=True)
    d = lo + rng.random((n, 3)) * (hi - lo) - o
    pts = lo + rng.random((n, 3)) * (hi - lo)
    return (v, f), o, d, pts, c


def _ref_shapes(v, f):
    return [{"kind": "mesh", "vertices": v, "offsets": np.arange(0, 3 * len(f) + 1, 3), "indices": f.ravel()}]


@pytest.mark.parametrize("offset", [0.0, 1e6, 1e12, 1e15])
def test_far_from_the_origin_matches_reference(offset):
    """Embree traces in float32 in a frame at the scene's centre: a mesh 1e15 away answers as
    precisely, relative to its size, as one at the origin (float32 world coordinates there are
    1.3e8 apart). The reference runs on the same problem moved by -C (exact in double: every
    coordinate is within a factor 2 of C's), where its own double arithmetic does not cancel."""
    (v, f), o, d, pts, C = _far_case(offset)
    size = np.linalg.norm(np.ptp(v, axis=0))
    ulp = 4e-16 * offset  # the rounding of a double coordinate out there
    shapes = _ref_shapes(v - C, f)
    scene = RayScene(shapekit.Mesh(v, f))
    expected = ref.intersect(shapes, o - C, d)
    hits = scene.intersect(o, d)
    hit_ref = np.isfinite(expected["t"])
    differ = (hits.hit != hit_ref) | (hits.hit & hit_ref & (hits.face_id != expected["face_id"]))
    assert not np.any(differ & ~expected["near_edge"])
    assert differ.sum() <= 3 and 0.3 < hits.hit.mean() < 0.9
    same = hits.hit & ~differ
    length = np.linalg.norm(d, axis=1)
    np.testing.assert_allclose(hits.t[same] * length[same], expected["t"][same] * length[same], atol=2e-6 * size)
    assert np.all(np.einsum("ij,ij->i", hits.normal[same], expected["normal"][same]) > 0.9999)
    # Hit points: origin + t * direction in double, in the caller's frame.
    np.testing.assert_allclose(
        hits.point[same] - C, (o - C)[same] + expected["t"][same, None] * d[same], atol=2e-6 * size + ulp
    )
    assert np.array_equal(scene.occluded(o, d), hits.hit)
    counts = scene.all_hits(o, d).counts
    want = ref.all_hit_counts(shapes, o - C, d)
    ok = ~want["near_edge"]
    assert np.array_equal(counts[ok], want["counts"][ok]) and np.all(counts[hits.hit & ok] == 2)
    # Containment and distances (closest points in double, relative to the query point).
    inside = scene.contains(pts)
    np.testing.assert_array_equal(inside, ref.contains(shapes, pts - C))
    assert 0.2 < inside.mean() < 0.8
    cp = scene.closest_point(pts[:500])
    want = ref.closest_point(shapes, pts[:500] - C)
    np.testing.assert_allclose(cp.distance, want["distance"], rtol=1e-9, atol=1e-12 * size)
    np.testing.assert_allclose(cp.point - C, want["point"], atol=1e-9 * size + ulp)
    sd = scene.signed_distance(pts[:500])
    np.testing.assert_allclose(sd, np.where(inside[:500], -1, 1) * want["distance"], rtol=1e-9, atol=1e-12 * size)


@pytest.mark.parametrize("offset", [1e6, 1e12, 1e15])
@shapekit.checked(False)  # rays 1e15 long are only defined to 0.1 in double: no face-exact reference
def test_far_from_the_origin_rays_from_the_world_origin(offset):
    """Rays from (0, 0, 0) to a sphere far away: the origin is moved along the ray, in double,
    to where it enters the scene's box; the hit lies on the sphere (up to its facets and to the
    rounding of a double ray that long, 1e-16 of the distance) and t is in the caller's units."""
    (v, f), _, _, _, C = _far_case(offset)
    scene = RayScene(shapekit.Mesh(v, f))
    rng = np.random.default_rng(1)
    targets = C + rng.uniform(-3, 3, (200, 3))
    o = np.zeros_like(targets)
    hits = scene.intersect(o, targets)
    assert hits.hit.all()
    r = np.linalg.norm(hits.point - C, axis=1)
    slack = 2e-5 + 4e-16 * offset
    assert np.all((r > 10 * np.cos(0.32) - slack) & (r < 10 + slack))  # level-2 facets: within 0.32 rad
    # The same lines from nearby: the same faces, the same points.
    unit = targets / np.linalg.norm(targets, axis=1, keepdims=True)
    near = scene.intersect(targets - 30 * unit, unit)
    assert (near.face_id == hits.face_id).mean() > 0.95
    assert np.all(np.linalg.norm(near.point - hits.point, axis=1) < 1e-4 + 1e-15 * offset)


@pytest.mark.parametrize("scale", [1e-12, 1e-20, 1e-30])
def test_tiny_scenes_match_reference(scale):
    """A sphere of radius 1e-29 at 1e-24 from the origin: the Embree frame is scaled to the
    scene's size too (float32 products of its coordinates would underflow)."""
    (v, f), o, d, pts, C = _far_case(1e5)
    v, o, d, pts, C = (x * scale for x in (v, o, d, pts, C))
    size = np.linalg.norm(np.ptp(v, axis=0))
    shapes = _ref_shapes(v - C, f)
    scene = RayScene(shapekit.Mesh(v, f))
    expected = ref.intersect(shapes, o - C, d)
    hits = scene.intersect(o, d)
    differ = (hits.hit != np.isfinite(expected["t"])) | (hits.hit & (hits.face_id != expected["face_id"]))
    assert not np.any(differ & ~expected["near_edge"]) and 0.3 < hits.hit.mean() < 0.9
    same = hits.hit & ~differ
    np.testing.assert_allclose(hits.t[same], expected["t"][same], rtol=1e-4)
    np.testing.assert_array_equal(scene.contains(pts), ref.contains(shapes, pts - C))
    want = ref.closest_point(shapes, pts[:300] - C)
    np.testing.assert_allclose(scene.closest_point(pts[:300]).distance, want["distance"], rtol=1e-9, atol=1e-12 * size)


@shapekit.checked(False)  # the double reference still resolves some of these hits, which the scene frame cannot
def test_a_scene_below_the_rays_own_precision_is_missed_not_a_crash():
    """A 1e-28 triangle seen from 10 away: the rays' origins carry 1e-15 of rounding, far more
    than the scene, so where one lands after being moved onto the scene's box is noise. Such a
    ray is a miss (Embree asserted on its frame origin, killing the interpreter)."""
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float) * 1e-28
    scene = RayScene(shapekit.Mesh(v, [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]]))
    d = np.random.default_rng(7).normal(size=(64, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    hits = scene.intersect(10 * d, -d)
    assert np.all(np.isinf(hits.t[~hits.hit])) and np.all(np.abs(hits.t[hits.hit] - 10) < 1e-6)
    assert not scene.contains(10 * d).any()


@shapekit.checked(False)  # the reference intersects quadrics with world coefficients, which cancel at 1e15
def test_far_placed_meshes_and_spheres():
    """Instances and analytic spheres far out: an instance moved 1e12 by its transform, a sphere
    of radius 2 centred at 1e15 (its coefficients are rebuilt in the scene's frame)."""
    v, f = icosphere(2, 1.0)
    xf = np.eye(4)
    xf[:3, 3] = [1e12, 2e12, -1e12]
    xf[:3, :3] *= 3
    scene = RayScene()
    mid = scene.add_mesh((v, f), transform=xf)
    hits = scene.intersect([[1e12, 2e12, -1e12 + 10]], [[0, 0, -1.0]])
    assert hits.mesh_id[0] == mid and hits.t[0] == pytest.approx(7, abs=1e-4)  # the pole at z = +3
    assert scene.contains([[1e12, 2e12, -1e12 + 2.9], [1e12, 2e12, -1e12 + 3.1]]).tolist() == [True, False]
    c = np.array([1e15, 0, 0])
    sphere = RayScene()
    sid = sphere.add_sphere(2.0, center=c)
    h = sphere.intersect(c + [[0, 0, 10], [0.5, 0, 10]], [[0, 0, -1.0], [0, 0, -1]])
    assert h.mesh_id.tolist() == [sid, sid]
    np.testing.assert_allclose(h.t, [8, 10 - np.sqrt(4 - 0.25)], atol=1e-5)
    np.testing.assert_allclose(h.normal[1], [0.25, 0, np.sqrt(4 - 0.25) / 2], atol=1e-6)
    assert sphere.contains(c + [[0, 0, 1.9], [0, 0, 2.1]]).tolist() == [True, False]
    assert sphere.closest_point(c + [[0, 0, 5.0]]).distance[0] == pytest.approx(3, abs=1e-9)


def test_intersect_fields_and_float32_as_is(mesh_and_reference):
    """Only the asked-for outputs are computed (the rest None) and they equal the full call's;
    float32 rays reach the core unconverted and give the float64 copy's results exactly."""
    mesh, o, d, _ = mesh_and_reference
    scene = RayScene(mesh)
    full = scene.intersect(o, d)
    few = scene.intersect(o, d, fields=("face_id",))
    assert few.mesh_id is None and few.normal is None and few.u is None
    np.testing.assert_array_equal(few.t, full.t)
    np.testing.assert_array_equal(few.face_id, full.face_id)
    np.testing.assert_array_equal(few.hit, full.hit)
    np.testing.assert_array_equal(scene.intersect(o, d, fields=()).t, full.t)
    o32, d32 = o.astype(np.float32), d.astype(np.float32)
    a, b = scene.intersect(o32, d32), scene.intersect(o32.astype(float), d32.astype(float))
    assert a.t.dtype == np.float64 and a.t is not None
    np.testing.assert_array_equal(a.t, b.t)
    np.testing.assert_array_equal(a.face_id, b.face_id)
    assert scene.intersect(o32, d32).point.dtype == np.float64
    with pytest.raises(ValueError, match="unknown hit fields"):
        scene.intersect(o, d, fields=("colour",))
    with pytest.raises(ValueError, match="interpolate needs hits with"):
        scene.interpolate(few, mesh.vertices)
