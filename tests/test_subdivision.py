"""Subdivision: OpenSubdiv against the numpy reference rules, invariants, limit surface, curves."""

import warnings

import numpy as np
import pytest

import shapekit
from conftest import run_isolated, shared_files, shared_path
from shapekit import subdivision as sd
from shapekit._checks.subdivision import reference_args as _reference_args
from shapekit.reference import subdivision as ref
from shapekit.subdivision import _Options, _resolve

OSD_SHAPES = shared_files("osd-shapes", (".obj",))

# Shapes the reference rules do not cover, and why.
NOT_COVERED = {
    "catmark_fan.obj": "non-manifold edges (the reference is for manifold meshes)",
    "catmark_nonman_edges.obj": "non-manifold edges and degenerate faces",
}


def load(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return shapekit.load(path)


def scheme_of(name):
    return name.split("_")[0].replace("catmark", "catmull-clark")


def cube(size=1.0):
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float) * size
    f = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]])
    return shapekit.Mesh(v, f)


def icosahedron():
    return shapekit.primitives.icosphere(0)


# ---------------------------------------------------------------------- OpenSubdiv vs reference
@pytest.mark.parametrize("path", OSD_SHAPES, ids=[p.name for p in OSD_SHAPES])
@pytest.mark.parametrize("levels", [1, 2])
def test_osd_shapes_match_reference(path, levels):
    if path.name in NOT_COVERED:
        pytest.skip(NOT_COVERED[path.name])
    mesh = load(path)
    scheme = scheme_of(path.name)
    args = _resolve(mesh, scheme, levels, _Options())
    assert ref.covers(args)
    result = shapekit.subdivide(mesh, scheme, levels)
    expected = ref.subdivide_arrays(**_reference_args(args))
    assert ref.mesh_differences(result.vertices, result.stored_faces(), *expected, rtol=1e-9) == []


@pytest.mark.parametrize("scheme", ["catmull-clark", "loop"])
@pytest.mark.parametrize("seed", range(4))
def test_random_semi_sharp_creases_and_corners_match_reference(scheme, seed):
    rng = np.random.default_rng(seed)
    mesh = cube() if scheme == "catmull-clark" else icosahedron()
    edges = mesh.edges
    pick = rng.choice(len(edges), size=4, replace=False)
    # Sharpness below, between and above the level count, and infinite.
    sharpness = rng.choice([0.3, 0.8, 1.0, 1.5, 2.7, 10.0], size=4)
    corners = rng.choice(mesh.n_vertices, size=2, replace=False)
    corner_sharpness = rng.choice([0.4, 1.6, 10.0], size=2)
    for levels in (1, 2, 3):
        options = dict(creases=(edges[pick], sharpness), corners=(corners, corner_sharpness))
        args = _resolve(mesh, scheme, levels, _Options(creases=options["creases"], corners=options["corners"]))
        assert ref.covers(args)
        got = shapekit.subdivide(mesh, scheme, levels, **options)
        expected = ref.subdivide_arrays(**_reference_args(args))
        # OpenSubdiv weighs fractional sharpness in single precision: agreement to ~1e-8.
        assert ref.mesh_differences(got.vertices, got.stored_faces(), *expected, rtol=1e-6) == [], (levels, sharpness)


def test_tags_are_read_and_can_be_ignored():
    mesh = load(shared_path("osd-shapes", "catmark_torus_creases0.obj"))
    assert any(t.startswith("t crease") for t in mesh.attributes["tags"])
    tagged = shapekit.subdivide(mesh, "catmull-clark", 1)
    untagged = shapekit.subdivide(mesh, "catmull-clark", 1, tags=None)
    assert not np.allclose(tagged.vertices, untagged.vertices)
    tags = sd.parse_tags(mesh.attributes["tags"])
    explicit = shapekit.subdivide(
        mesh, "catmull-clark", 1, tags=None, creases=(tags.crease_vertices, tags.crease_sharpness)
    )
    np.testing.assert_array_equal(explicit.vertices, tagged.vertices)


def test_parse_tags():
    t = sd.parse_tags(
        [
            "t crease 3/1/0 0 1 2 10.0",
            "t corner 1/1/0 4 2.5",
            "t hole 2/0/0 3 5",
            "t interpolateboundary 1/0/0 1",
            "t creasemethod 0/0/1 chaikin",
        ]
    )
    assert t.crease_vertices.tolist() == [[0, 1], [1, 2]] and t.crease_sharpness.tolist() == [10.0, 10.0]
    assert t.corner_vertices.tolist() == [4] and t.holes.tolist() == [3, 5]
    assert t.boundary == "edge-only" and t.crease_method == "chaikin"
    with pytest.raises(ValueError, match="bad OpenSubdiv tag"):
        sd.parse_tags(["t crease 2/1/0 0"])


def test_sharp_creases_keep_the_cube_edges_straight():
    box = cube()
    edges = box.edges
    sharp = shapekit.subdivide(box, "catmull-clark", 3, creases=(edges, 10.0))
    # With every edge infinitely sharp the cube keeps its corners and stays a cube.
    assert np.allclose(sharp.vertices.min(0), 0) and np.allclose(sharp.vertices.max(0), 1)
    assert (np.isclose(sharp.vertices, 0) | np.isclose(sharp.vertices, 1)).any(1).all()
    args = _resolve(box, "catmull-clark", 3, _Options(creases=(edges, 10.0)))
    assert (
        ref.mesh_differences(sharp.vertices, sharp.stored_faces(), *ref.subdivide_arrays(**_reference_args(args))) == []
    )


# ---------------------------------------------------------------------- invariants
@pytest.mark.parametrize("path", OSD_SHAPES, ids=[p.name for p in OSD_SHAPES])
def test_face_counts_and_euler_characteristic(path):
    mesh = load(path)
    scheme = scheme_of(path.name)
    holes = sd.parse_tags(mesh.attributes.get("tags", [])).holes
    faces = mesh.n_faces
    chi = mesh.topology().euler_characteristic
    level1 = int(mesh.face_sizes.sum()) if scheme != "loop" else 4 * faces
    for levels in (1, 2):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # non-manifold shapes' results are split again
            result = shapekit.subdivide(mesh, scheme, levels)
        expected = level1 * 4 ** (levels - 1)
        if len(holes) == 0:
            assert result.n_faces == expected
            if not mesh.split:
                assert result.topology().euler_characteristic == chi
        else:
            assert result.n_faces < expected


@pytest.mark.parametrize("scheme", ["catmull-clark", "bilinear", "loop"])
def test_a_vertex_no_face_uses_stays_where_it_is(scheme):
    # A 2 x 2 grid of triangle pairs without the face at corner (2, 0): vertex 2 is on no face.
    v = np.array([[x, y, 0.0] for y in range(3) for x in range(3)])
    f = np.array([[0, 1, 4], [0, 4, 3], [1, 5, 4], [3, 4, 7], [3, 7, 6], [4, 5, 8], [4, 8, 7]])
    mesh = shapekit.Mesh(v, f)
    args = _resolve(mesh, scheme, 1, _Options())
    expected = ref.subdivide_arrays(**_reference_args(args))
    assert expected[0][2].tolist() == [2.0, 0.0, 0.0]
    with shapekit.checked(False):  # compared with the reference right here
        result = shapekit.subdivide(mesh, scheme, 1)
    assert ref.mesh_differences(result.vertices, result.stored_faces(), *expected, rtol=1e-9) == []


def test_catmull_clark_of_a_cube_stays_in_its_hull():
    box = cube()
    for levels in (1, 2, 3):
        v = shapekit.subdivide(box, "catmull-clark", levels).vertices
        assert v.min() >= 0 and v.max() <= 1  # level-1 face points lie on the faces
        if levels > 1:
            assert v.min() > 0 and v.max() < 1
    assert shapekit.subdivide(box, "catmull-clark", 3).n_faces == 6 * 4**3


def test_loop_of_an_icosahedron_converges_toward_a_sphere():
    # The icosahedron's vertices start on the unit sphere, so the spread of the vertex radii alone
    # grows from 0 toward the limit surface's own (~1.1%: Loop's limit is not a sphere). The
    # spread of the piecewise-linear surface (vertices and face centroids) is what falls.
    mesh = icosahedron()
    spreads = []
    for levels in range(5):
        out = shapekit.subdivide(mesh, "loop", levels)
        points = np.concatenate([out.vertices, out.vertices[out.faces].mean(1)])
        r = np.linalg.norm(points, axis=1)
        spreads.append((r.max() - r.min()) / r.mean())
    assert all(a > b for a, b in zip(spreads, spreads[1:])), spreads
    assert spreads[-1] < 0.02 < 0.2 < spreads[0]


def test_unwelded_soups_are_compared_over_coincident_positions():
    # A soup (STL without welding) subdivides each triangle on its own: vertices of neighbouring
    # triangles coincide, so the comparison cannot pair vertices by position one to one.
    welded = icosahedron()
    corners = welded.face_indices.reshape(-1, 3)
    soup = shapekit.Mesh(welded.vertices[corners.reshape(-1)], np.arange(corners.size).reshape(-1, 3))
    for scheme in ("loop", "catmull-clark", "bilinear"):
        with shapekit.checked():
            ours = shapekit.subdivide(soup, scheme, 2)
        expected = ref.subdivide_arrays(**_reference_args(_resolve(soup, scheme, 2, _Options())))
        assert ref.mesh_differences(ours.vertices, ours.stored_faces(), *expected) == [], scheme
    offsets, indices = ours.stored_faces()
    welded_corner = np.array(indices)
    twins = np.flatnonzero(np.all(ours.vertices == ours.vertices[welded_corner[0]], axis=1))
    assert len(twins) > 1
    welded_corner[welded_corner == twins[1]] = twins[0]  # one vertex replaced by its twin: welds two parts
    assert ref.mesh_differences(ours.vertices, (offsets, welded_corner), *expected) != []
    moved = np.array(ours.vertices)
    moved[twins[0]] += 0.1
    assert ref.mesh_differences(moved, (offsets, indices), *expected) != []


def test_loop_matches_trimesh_on_closed_meshes():
    pytest.importorskip("trimesh")
    from trimesh.remesh import subdivide_loop

    # trimesh uses Loop's original weights, as OpenSubdiv does: positions agree exactly (as sets;
    # the vertex numbering differs).
    mesh = icosahedron()
    for levels in (1, 2):
        ours = shapekit.subdivide(mesh, "loop", levels)
        v, f = subdivide_loop(mesh.vertices, mesh.faces, iterations=levels)
        assert ref.mesh_differences(ours.vertices, ours.stored_faces(), v, f) == []
    knight = load(shared_path("meshes", "decimated-knight.off"))
    ours = shapekit.subdivide(knight, "loop", 1)
    v, f = subdivide_loop(knight.vertices, knight.faces, iterations=1)
    assert ref.mesh_differences(ours.vertices, ours.stored_faces(), v, f) == []


def test_vertex_attributes_and_uvs_follow():
    box = cube()
    box.attributes["vertex_colors"] = (np.arange(24).reshape(8, 3) * 10).astype(np.uint8)
    out = shapekit.subdivide(box, "catmull-clark", 2, attributes={"copy": box.vertices.copy()})
    np.testing.assert_allclose(out.attributes["copy"], out.vertices, atol=1e-12)
    assert out.attributes["vertex_colors"].dtype == np.uint8 and out.attributes["vertex_colors"].shape == (
        out.n_vertices,
        3,
    )

    # Bilinear positions are linear, so UVs equal to (x, y) interpolated linearly match them.
    xs, ys = np.meshgrid(np.arange(3.0), np.arange(3.0), indexing="ij")
    v = np.stack([xs.ravel(), ys.ravel(), np.zeros(9)], 1)
    idx = np.arange(9).reshape(3, 3)
    quads = np.stack([idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()], 1)
    grid = shapekit.Mesh(
        v, quads, attributes={"texcoords": v[:, :2].copy(), "corner_texcoords": quads.ravel().astype(np.int32)}
    )
    out = shapekit.subdivide(grid, "bilinear", 2, face_varying="all")
    uv = out.attributes["texcoords"][out.attributes["corner_texcoords"]]
    np.testing.assert_allclose(uv, out.vertices[out.face_indices, :2], atol=1e-12)


def test_face_varying_uvs_on_an_osd_shape():
    mesh = load(shared_path("osd-shapes", "catmark_cube.obj"))
    out = shapekit.subdivide(mesh, "catmull-clark", 2)
    uv, corner = out.attributes["texcoords"], out.attributes["corner_texcoords"]
    assert len(corner) == len(out.face_indices) and corner.min() >= 0 and corner.max() < len(uv)
    t = mesh.attributes["texcoords"]
    assert uv.min() >= t.min() - 1e-12 and uv.max() <= t.max() + 1e-12


# ---------------------------------------------------------------------- bad input
def test_bad_input():
    with pytest.raises(ValueError, match="triangulate"):
        shapekit.subdivide(cube(), "loop")
    with pytest.raises(ValueError, match=">= 0"):
        shapekit.subdivide(cube(), "catmull-clark", -1)
    with pytest.raises(MemoryError, match="faces"):
        shapekit.subdivide(cube(), "catmull-clark", 15)
    with pytest.raises(ValueError, match="scheme"):
        shapekit.subdivide(cube(), "sqrt5")
    with pytest.raises(ValueError, match="not an edge"):
        shapekit.subdivide(cube(), creases=([[0, 6]], 1.0))
    with pytest.raises(ValueError, match="boundary"):
        shapekit.subdivide(cube(), boundary="smooth")
    with pytest.raises(ValueError, match="sharpness"):
        shapekit.subdivide(cube(), corners=([0], -1.0))


def test_non_manifold_input_is_subdivided_or_refused_clearly():
    path = shared_path("osd-shapes", "catmark_nonman_edges.obj")
    mesh = load(path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = shapekit.subdivide(mesh, "catmull-clark", 1)
    assert out.n_faces == int(mesh.face_sizes.sum())


def test_checked_mode_runs_the_reference():
    with shapekit.checked():
        shapekit.subdivide(icosahedron(), "loop", 2)
        shapekit.subdivide(cube(), "catmull-clark", 2, creases=(cube().edges[:3], 10.0))


# ---------------------------------------------------------------------- limit surface
def test_limit_points_agree_with_patch_evaluation():
    box = cube()
    res = sd.limit_positions(box, "catmull-clark", 1)
    refined = res.mesh
    # Vertex points of the first level sit at the base faces' corners, face points at their
    # centres: the limit there is the patch table's limit at (u, v) = corner / (0.5, 0.5).
    corner_uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    faces, uv, expected = [], [], []
    V0 = ref.subdivide_arrays(box.vertices, box.stored_faces(), "catmull-clark", 1)[0]
    from scipy.spatial import cKDTree

    tree = cKDTree(refined.vertices)
    for f, row in enumerate(box.faces):
        for k, v in enumerate(row):
            faces.append(f)
            uv.append(corner_uv[k])
            expected.append(res.positions[tree.query(V0[v])[1]])
        faces.append(f)
        uv.append([0.5, 0.5])
        expected.append(res.positions[tree.query(V0[8 + f])[1]])
    sample = sd.evaluate_limit(box, "catmull-clark", faces, uv)
    np.testing.assert_allclose(sample.positions, np.array(expected), atol=1e-12)
    # Normals point outward, and the limit of a cube stays inside it.
    centre = np.full(3, 0.5)
    assert np.all(np.einsum("ij,ij->i", res.normals, res.positions - centre) > 0)
    assert res.positions.min() > 0 and res.positions.max() < 1


def test_limit_of_a_refined_mesh_is_on_the_same_surface():
    mesh = icosahedron()
    coarse = sd.limit_positions(mesh, "loop", 1).positions
    finer = sd.limit_positions(mesh, "loop", 2)
    # The vertex points of level 1 are vertices of level 2 too: same limit points.
    from scipy.spatial import cKDTree

    dist, _ = cKDTree(finer.positions).query(coarse)
    assert dist.max() < 1e-12
    tri = sd.evaluate_limit(mesh, "loop", [0, 0, 0], [[0, 0], [1, 0], [0, 1]])
    dist, _ = cKDTree(coarse).query(tri.positions)
    assert dist.max() < 1e-9


def pentagonal_prism():
    angle = np.arange(5) * 2 * np.pi / 5
    ring = np.c_[np.cos(angle), np.sin(angle), np.zeros(5)]
    faces = [[4, 3, 2, 1, 0], [5, 6, 7, 8, 9]] + [[i, (i + 1) % 5, (i + 1) % 5 + 5, i + 5] for i in range(5)]
    return shapekit.Mesh(np.vstack([ring, ring + [0, 0, 1]]), faces)


def test_limit_on_n_gons_through_their_corner_sub_quads():
    prism = pentagonal_prism()
    res = sd.limit_positions(prism, "catmull-clark", 1)
    from scipy.spatial import cKDTree

    tree = cKDTree(res.mesh.vertices)
    V1 = ref.subdivide_arrays(prism.vertices, prism.stored_faces(), "catmull-clark", 1)[0]
    top = prism.face_indices[prism.face_offsets[1] : prism.face_offsets[2]]
    k = np.repeat(np.arange(5), 3)
    uv = np.tile([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0]], (5, 1))
    sample = sd.evaluate_limit(prism, "catmull-clark", np.ones(15, int), uv, subfaces=k)
    P = sample.positions.reshape(5, 3, 3)
    # (0, 0) of sub-quad k: the limit of corner k; (1, 1): the limit of the face point, the same
    # for every k. (1, 0) of sub-quad k is (0, 1) of sub-quad k + 1: the shared edge midpoint.
    np.testing.assert_allclose(P[:, 0], res.positions[tree.query(V1[top])[1]], atol=1e-12)
    face_point = tree.query(prism.vertices[top].mean(axis=0))[1]
    np.testing.assert_allclose(P[:, 1], np.broadcast_to(res.positions[face_point], (5, 3)), atol=1e-12)
    v_end = sd.evaluate_limit(
        prism, "catmull-clark", np.ones(5, int), np.tile([0.0, 1.0], (5, 1)), subfaces=np.arange(5)
    ).positions
    np.testing.assert_allclose(P[:, 2], np.roll(v_end, -1, axis=0), atol=1e-12)
    # The quads of the same mesh need no sub-face.
    assert np.all(np.isfinite(sd.evaluate_limit(prism, "catmull-clark", [2, 3], [[0.5, 0.5]] * 2).positions))


def _same_point_sets(a, b, atol=1e-9):
    from scipy.spatial import cKDTree

    assert len(a) == len(b)
    assert cKDTree(b).query(a)[0].max() < atol and cKDTree(a).query(b)[0].max() < atol


@pytest.mark.parametrize(
    "mesh_of, scheme, resolution, levels",
    [
        (cube, "catmull-clark", 4, 2),
        (cube, "catmull-clark", 1, 0),
        (icosahedron, "loop", 2, 1),
        (icosahedron, "loop", 4, 2),
        (pentagonal_prism, "catmull-clark", 2, 1),
        (pentagonal_prism, "catmull-clark", 4, 2),
    ],
)
def test_limit_tessellation_samples_the_limit_surface(mesh_of, scheme, resolution, levels):
    mesh = mesh_of()
    tess = sd.tessellate_limit(mesh, scheme, resolution)
    topo = tess.topology()
    assert topo.is_closed and topo.genus == 0 and topo.n_components == 1
    assert topo.signed_volume > 0  # wound outward, as the input
    if levels == 0:
        expected = sd.limit_positions(mesh, scheme, 1).positions[: mesh.n_vertices]
        _same_point_sets(tess.vertices, expected)
    else:
        # A grid of 2^k steps per domain meets the vertices of k levels of refinement, and the
        # limit position of a refined vertex is the limit surface at its parameters.
        _same_point_sets(tess.vertices, sd.limit_positions(mesh, scheme, levels).positions)
    n = tess.vertex_normals()
    np.testing.assert_allclose(np.einsum("ij,ij->i", n, tess.attributes["vertex_normals"]) > 0.95, True)


def test_limit_tessellation_error_falls_with_resolution():
    # The chord error of a tessellation of a smooth surface falls as O(h^2).
    mesh = icosahedron()
    errors = []
    for r in (2, 4, 8):
        tess = sd.tessellate_limit(mesh, "loop", r)
        fine = sd.tessellate_limit(mesh, "loop", 4 * r)
        errors.append(abs(fine.topology().signed_volume - tess.topology().signed_volume))
    assert errors[0] / errors[1] > 3 and errors[1] / errors[2] > 3
    with pytest.raises(ValueError, match="resolution"):
        sd.tessellate_limit(mesh, "loop", 0)
    with pytest.raises(ValueError, match="even"):
        sd.tessellate_limit(pentagonal_prism(), "catmull-clark", 3)


def test_evaluate_limit_bad_input():
    with pytest.raises(ValueError, match="sub-quad"):
        sd.evaluate_limit(shapekit.Mesh(np.eye(3), [[0, 1, 2]]), "catmull-clark", [0], [[0.2, 0.2]])
    with pytest.raises(ValueError, match="sub-face 5 of face 1"):
        sd.evaluate_limit(pentagonal_prism(), "catmull-clark", [1], [[0.2, 0.2]], subfaces=[5])
    with pytest.raises(ValueError, match="needs a triangle mesh"):
        sd.evaluate_limit(cube(), "loop", [0], [[0.2, 0.2]])
    with pytest.raises(ValueError, match="outside"):
        sd.evaluate_limit(cube(), "catmull-clark", [0], [[1.5, 0.2]])


# ---------------------------------------------------------------------- curves
@pytest.mark.parametrize("dim", [2, 3])
def test_chaikin_matches_the_rules_and_the_quadratic_bspline(dim):
    rng = np.random.default_rng(dim)
    p = rng.normal(size=(7, dim))
    for closed in (True, False):
        np.testing.assert_allclose(sd.chaikin(p, 3, closed=closed), ref.chaikin(p, 3, closed=closed), atol=1e-14)
    # A closed Chaikin polygon is the control polygon of the same quadratic B-spline (knots halved).
    refined = sd.chaikin(p, 2, closed=True)
    t = np.linspace(0, len(p), 50, endpoint=False)
    np.testing.assert_allclose(ref.quadratic_bspline(refined, 4 * t), ref.quadratic_bspline(p, t), atol=1e-12)
    # And it converges to it: the level-8 points are within 1e-4 of the curve.
    dense = sd.chaikin(p, 8, closed=True)
    curve = ref.quadratic_bspline(p, np.linspace(0, len(p), 20000, endpoint=False))
    from scipy.spatial import cKDTree

    assert cKDTree(curve).query(dense)[0].max() < 1e-3 * np.ptp(p)


def test_cubic_bspline_curve_subdivision():
    rng = np.random.default_rng(1)
    p = rng.normal(size=(6, 3))
    refined = sd.bspline_curve(p, 2, closed=True)
    t = np.linspace(0, len(p), 40, endpoint=False)
    np.testing.assert_allclose(ref.cubic_bspline(refined, 4 * t), ref.cubic_bspline(p, t), atol=1e-12)
    open_curve = sd.bspline_curve(p, 3)
    assert len(open_curve) == 8 * (len(p) - 1) + 1
    np.testing.assert_array_equal(open_curve[[0, -1]], p[[0, -1]])
    with pytest.raises(ValueError):
        sd.chaikin(np.zeros((1, 2)))


# ---------------------------------------------------------------------- OpenMesh and our own schemes
def test_midpoint_and_doo_sabin_match_the_reference():
    for mesh, scheme in ((icosahedron(), "midpoint"), (cube(), "doo-sabin"), (icosahedron(), "doo-sabin")):
        for levels in (1, 2):
            out = shapekit.subdivide(mesh, scheme, levels)
            expected = ref.subdivide_arrays(mesh.vertices, mesh.stored_faces(), scheme, levels)
            assert ref.mesh_differences(out.vertices, out.stored_faces(), *expected) == [], (scheme, levels)


@pytest.mark.parametrize("scheme", ["midpoint", "sqrt3", "butterfly", "doo-sabin"])
def test_extra_schemes_carry_vertex_attributes(scheme):
    mesh = icosahedron()
    colors = np.linspace(0, 1, 12 * 4).reshape(12, 4)
    out = shapekit.subdivide(mesh, scheme, 2, attributes={"copy": mesh.vertices.copy(), "rgba": colors})
    np.testing.assert_allclose(out.attributes["copy"], out.vertices, atol=1e-12)
    assert out.attributes["rgba"].shape == (out.n_vertices, 4)


def test_doo_sabin_of_a_cube():
    out = shapekit.subdivide(cube(), "doo-sabin", 1)
    # 6 F-faces, 12 E-faces, 8 V-faces (triangles); 24 corner points; a sphere still.
    assert (out.n_vertices, out.n_faces) == (24, 26)
    assert sorted(np.bincount(out.face_sizes).nonzero()[0].tolist()) == [3, 4]
    assert out.topology().euler_characteristic == 2
    v = shapekit.subdivide(cube(), "doo-sabin", 3).vertices
    assert v.min() >= 0 and v.max() <= 1  # the F-faces of planar faces stay in them


def test_sqrt3_and_butterfly():
    mesh = icosahedron()
    for levels in (1, 2):
        s3 = shapekit.subdivide(mesh, "sqrt3", levels)
        assert s3.n_faces == 20 * 3**levels and s3.topology().euler_characteristic == 2
        bf = shapekit.subdivide(mesh, "butterfly", levels)
        assert bf.n_faces == 20 * 4**levels and bf.topology().euler_characteristic == 2
        # Butterfly interpolates: the control vertices stay where they were.
        from scipy.spatial import cKDTree

        assert cKDTree(bf.vertices).query(mesh.vertices)[0].max() < 1e-12
        r = np.linalg.norm(s3.vertices, axis=1)
        assert r.max() <= 1 + 1e-12
    with pytest.raises(ValueError, match="triangulate"):
        shapekit.subdivide(cube(), "sqrt3")
    with pytest.raises(ValueError, match="takes no creases"):
        shapekit.subdivide(mesh, "butterfly", creases=([[0, 11]], 1.0))
    with pytest.raises(ValueError, match="limit surface"):
        sd.limit_positions(mesh, "sqrt3")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fin = shapekit.Mesh(np.random.default_rng(0).random((5, 3)), [[0, 1, 2], [0, 1, 3], [1, 0, 4]])
    with pytest.raises(ValueError, match="manifold"):
        shapekit.subdivide(fin, "butterfly")


# ---------------------------------------------------------------------- OpenSubdiv options
def test_sharpness_corners_and_rules():
    box = cube()
    top = [[4, 5], [5, 6], [6, 7], [7, 4]]
    smooth = shapekit.subdivide(box, "catmull-clark", 2)
    zero = shapekit.subdivide(box, "catmull-clark", 2, creases=(top, 0.0))
    semi = shapekit.subdivide(box, "catmull-clark", 2, creases=(top, 0.5))
    sharp = shapekit.subdivide(box, "catmull-clark", 2, creases=(top, 10.0))
    np.testing.assert_array_equal(zero.vertices, smooth.vertices)
    # A semi-sharp crease lies between the smooth and the sharp surface.
    z = [m.vertices[:, 2].max() for m in (smooth, semi, sharp)]
    assert z[0] < z[1] < z[2] == 1.0
    # An infinitely sharp corner stays put; the Chaikin crease method changes semi-sharp creases
    # with varying sharpness along the chain.
    cornered = shapekit.subdivide(box, "catmull-clark", 3, corners=([6], 10.0))
    assert np.any(np.all(cornered.vertices == 1.0, axis=1))
    chain = ([[4, 5], [5, 6], [6, 7]], [0.5, 2.0, 0.5])
    uniform = shapekit.subdivide(box, "catmull-clark", 2, creases=chain)
    chaikin = shapekit.subdivide(box, "catmull-clark", 2, creases=chain, crease_method="chaikin")
    assert not np.allclose(uniform.vertices, chaikin.vertices)
    # The smooth triangle rule only changes meshes with triangles.
    pyramid = shapekit.Mesh(
        [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 1]],
        [[0, 3, 2, 1], [0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]],
    )
    a = shapekit.subdivide(pyramid, "catmull-clark", 2)
    b = shapekit.subdivide(pyramid, "catmull-clark", 2, triangle_rule="smooth")
    assert not np.allclose(a.vertices, b.vertices)
    np.testing.assert_array_equal(
        shapekit.subdivide(box, "catmull-clark", 2, triangle_rule="smooth").vertices, smooth.vertices
    )


def test_boundary_rules_and_holes():
    flap = load(shared_path("osd-shapes", "catmark_flap.obj"))
    corner = shapekit.subdivide(flap, "catmull-clark", 2, boundary="edge-and-corner")
    edge = shapekit.subdivide(flap, "catmull-clark", 2, boundary="edge-only")
    none = shapekit.subdivide(flap, "catmull-clark", 2, boundary="none")
    assert not np.allclose(corner.vertices, edge.vertices) and none.n_faces == corner.n_faces
    holes = load(shared_path("osd-shapes", "catmark_hole_test2.obj"))
    hole = sd.parse_tags(holes.attributes["tags"]).holes[0]
    out = sd.evaluate_limit(holes, "catmull-clark", [hole, 0], [[0.5, 0.5], [0.5, 0.5]])
    assert np.isnan(out.positions[0]).all() and np.isfinite(out.positions[1]).all()
    res = sd.limit_positions(holes, "catmull-clark", 1)
    assert len(res.positions) == res.mesh.n_vertices


def test_subdivide_arrays_matches_subdivide():
    mesh = load(shared_path("osd-shapes", "catmark_helmet.obj"))
    out = shapekit.subdivide(mesh, "catmull-clark", 2)
    arrays = sd.subdivide_arrays(mesh, "catmull-clark", 2)
    np.testing.assert_array_equal(arrays["vertices"], out.vertices)
    np.testing.assert_array_equal(arrays["face_indices"], out.face_indices)
    with pytest.raises(TypeError, match="unexpected"):
        sd.subdivide_arrays(mesh, "catmull-clark", 1, sharpness=3)


QUAD_SHAPES = [
    "catmark_cube.obj",
    "catmark_flap.obj",
    "catmark_helmet.obj",
    "catmark_torus_creases0.obj",
    "catmark_edgecorner.obj",
    "catmark_quadstrips.obj",
    "catmark_torus.obj",
]


def _limit_vs_patches(mesh, isolation_level=10, **options):
    """Limit positions (limit masks) of the level-1 vertices of a quad mesh, and the patch table's
    limit surface at the same base-face parameters: vertex points at the corners, edge points at
    edge midpoints, face points at (0.5, 0.5). Also which base vertex each corner query is."""
    from scipy.spatial import cKDTree

    given = _Options(boundary=options.get("boundary"), creases=options.get("creases"), tags=options.get("tags", "auto"))
    args = _resolve(mesh, "catmull-clark", 1, given)
    res = sd.limit_positions(mesh, "catmull-clark", 1, **options)
    level1 = ref.subdivide_arrays(**_reference_args(args))[0]
    ours = cKDTree(res.mesh.vertices).query(level1)[1]  # reference index -> our index
    offsets, indices = mesh.stored_faces()
    n, n_faces = mesh.n_stored_vertices, len(offsets) - 1
    _, _, edge, _ = ref._corner_tables(offsets.astype(np.int64), indices.astype(np.int64), n)
    corner_uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    faces, uv, expected, vertex = [], [], [], []
    for f in range(n_faces):
        for k in range(4):
            c = offsets[f] + k
            faces += [f, f]
            uv += [corner_uv[k], (corner_uv[k] + corner_uv[(k + 1) % 4]) / 2]
            expected += [ours[indices[c]], ours[n + n_faces + edge[c]]]
            vertex += [indices[c], -1]
        faces.append(f)
        uv.append([0.5, 0.5])
        expected.append(ours[n + f])
        vertex.append(-1)
    sample = sd.evaluate_limit(mesh, "catmull-clark", faces, uv, isolation_level=isolation_level, **options)
    return sample, res.positions[expected], res.normals[expected], np.array(vertex)


@pytest.mark.parametrize("name", QUAD_SHAPES)
def test_limit_points_lie_on_the_patch_surface(name):
    # Exact agreement where both are exact: infinitely sharp creases and the edge-and-corner
    # boundary (see the next test for the two places OpenSubdiv approximates).
    mesh = load(shared_path("osd-shapes", name))
    tags = sd.parse_tags(mesh.attributes.get("tags", []))
    options = dict(boundary="edge-and-corner", tags=None, creases=(tags.crease_vertices, 10.0))
    sample, limit, normals, _ = _limit_vs_patches(mesh, **options)
    scale = np.ptp(mesh.vertices, axis=0).max()
    np.testing.assert_allclose(sample.positions, limit, atol=1e-9 * scale)
    if not len(tags.crease_vertices):  # normals are discontinuous across sharp creases
        dots = np.einsum("ij,ij->i", sample.normals, normals)
        assert np.all(dots[np.linalg.norm(normals, axis=1) > 0.5] > 0.999)


def test_where_opensubdiv_approximates_the_limit():
    # 1. Edge-only boundary, corners with a single face: the patch table approximates the limit
    #    there, converging with the isolation level (limit masks are exact).
    mesh = load(shared_path("osd-shapes", "catmark_edgecorner.obj"))
    scale = np.ptp(mesh.vertices, axis=0).max()
    errors = []
    for level in (6, 10):
        sample, limit, _, vertex = _limit_vs_patches(mesh, isolation_level=level)
        single = np.isin(vertex, np.flatnonzero(np.bincount(mesh.stored_faces()[1]) == 1))
        errors.append(np.abs(sample.positions - limit).max(1))
        assert errors[-1][~single].max() < 1e-9 * scale
    assert 1e-9 * scale < errors[1].max() < errors[0].max() / 100 and errors[1].max() < 1e-6 * scale
    # 2. Semi-sharp creases: PrimvarRefiner::Limit treats the remaining sharpness as infinite,
    #    the patch table lets it decay; the patch table is the one near the refined surface.
    mesh = load(shared_path("osd-shapes", "catmark_torus_creases0.obj"))
    offsets, indices = mesh.stored_faces()
    corners = indices[offsets[:-1]]
    masks = sd.limit_positions(mesh, "catmull-clark", 0).positions[corners]
    patches = sd.evaluate_limit(
        mesh, "catmull-clark", np.arange(len(corners)), np.zeros((len(corners), 2)), isolation_level=10
    ).positions
    fine = sd.subdivide_arrays(mesh, "catmull-clark", 6)["vertices"][corners]  # vertex children keep their index
    assert np.abs(masks - fine).max() > 3 * np.abs(patches - fine).max()


PILLOW = "shapekit.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 1]])"


@pytest.mark.parametrize("scheme", ["butterfly", "sqrt3"])
def test_openmesh_schemes_refuse_a_closed_zero_volume_pillow(scheme):
    # Two triangles glued along all three edges once segfaulted butterfly and aborted sqrt3.
    out = run_isolated(f"""
        import shapekit
        from shapekit.subdivision import subdivide
        try:
            subdivide({PILLOW}, {scheme!r}, 1)
        except ValueError as error:
            print(error)
    """)
    assert "vertex 0 is an interior vertex with only 2 neighbours" in out
    assert "faces 0 and 1" in out or "faces 1 and 0" in out


def test_openmesh_schemes_still_refine_valence_three_meshes(tetrahedron):
    # The tetrahedron's vertices have 3 neighbours: the smallest closed mesh both schemes take.
    mesh = shapekit.Mesh(*tetrahedron)
    assert sd.subdivide(mesh, "butterfly", 1).n_faces == 16
    assert sd.subdivide(mesh, "sqrt3", 1).n_faces == 12


def test_cli_subdivide_reports_the_pillow_instead_of_dying(tmp_path):
    path = tmp_path / "pillow.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 3 2\n")
    out = run_isolated(f"""
        import subprocess, sys
        done = subprocess.run([sys.executable, "-m", "shapekit", "subdivide", {str(path)!r}, "-s", "butterfly",
                               "-o", {str(tmp_path / "out.obj")!r}], capture_output=True, text=True)
        print(done.returncode)
        print(done.stderr + done.stdout)
    """)
    code, message = out.split("\n", 1)
    assert int(code) > 0, out  # a reported failure, not a signal
    assert "2 neighbours" in message
