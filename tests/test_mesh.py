"""The half-edge Mesh: construction, arrays, navigation, adjacency, normals, non-manifold splits."""

import warnings

import numpy as np
import pytest

import shapekit
from conftest import grid, shared_path
from shapekit.reference import mesh as reference
from shapekit.reference.io import read_mesh


def quiet_mesh(*args, **kwargs):
    """A Mesh with its half-edge structure built, without the warning of a split."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mesh = shapekit.Mesh(*args, **kwargs)
        mesh.split
        return mesh


# ---------------------------------------------------------------- construction and arrays
def test_face_inputs_agree(tetrahedron):
    vertices, faces = tetrahedron
    offsets = np.arange(0, 13, 3)
    for face_input in (faces, faces.tolist(), (offsets, faces.ravel()), faces.astype(np.uint16)):
        mesh = shapekit.Mesh(vertices, face_input)
        np.testing.assert_array_equal(mesh.faces, faces)
        np.testing.assert_array_equal(mesh.face_offsets, offsets)
    assert (mesh.n_vertices, mesh.n_edges, mesh.n_faces, mesh.n_halfedges) == (4, 6, 4, 12)


def test_mixed_polygons_keep_their_corners():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0], [1, 1, 0], [0, 1, 0], [1, 2, 0]], float)
    polygons = [[0, 1, 4, 5], [1, 2, 3, 4], [5, 4, 3, 6]]
    mesh = shapekit.Mesh(vertices, polygons)
    assert mesh.face_sizes.tolist() == [4, 4, 4]
    mesh = shapekit.Mesh(vertices, [[0, 1, 4, 5], [1, 2, 3], [1, 3, 4], [5, 4, 3, 6]])
    assert mesh.face_sizes.tolist() == [4, 3, 3, 4]
    assert mesh.face_indices.tolist() == [0, 1, 4, 5, 1, 2, 3, 1, 3, 4, 5, 4, 3, 6]
    with pytest.raises(ValueError, match="mixes faces of 3, 4 corners"):
        _ = mesh.faces


def test_vertices_are_a_writable_view(tetrahedron):
    vertices, faces = tetrahedron
    mesh = shapekit.Mesh(vertices, faces)
    view = mesh.vertices
    assert view.flags.writeable and view.dtype == np.float64 and view.shape == (4, 3)
    assert not np.shares_memory(view, vertices)  # the constructor copies the caller's array
    view[3, 2] = 2.0  # stretch the apex: the normals must see it
    assert mesh.vertices[3, 2] == 2.0
    np.testing.assert_allclose(
        mesh.face_normals(), reference.face_normals(mesh.vertices, (mesh.face_offsets, mesh.face_indices))
    )


def test_copy_is_independent(tetrahedron):
    mesh = shapekit.Mesh(*tetrahedron)
    twin = mesh.copy()
    twin.vertices[0] = [5, 5, 5]
    assert mesh.vertices[0].tolist() == [0, 0, 0]
    np.testing.assert_array_equal(twin.faces, mesh.faces)


def test_face_arrays_change_only_by_assignment(tetrahedron):
    mesh = shapekit.Mesh(*tetrahedron)
    mesh.halfedges  # build the structure the faces describe
    with pytest.raises(ValueError, match="read-only"):
        mesh.faces[0, 0] = 3
    with pytest.raises(ValueError, match="read-only"):
        mesh.face_indices[0] = 3
    twin = mesh.copy()  # shares the read-only faces, so an edit of one cannot reach the other
    assert np.shares_memory(twin.face_indices, mesh.face_indices)
    reversed_faces = mesh.faces[:, ::-1]
    twin.faces = reversed_faces
    assert not twin.has_halfedge_structure and mesh.has_halfedge_structure
    np.testing.assert_array_equal(twin.faces, reversed_faces)
    np.testing.assert_array_equal(mesh.faces, np.asarray(tetrahedron[1]))


@pytest.mark.parametrize(
    "vertices, faces, message",
    [
        (np.zeros((4, 2)), [[0, 1, 2]], r"shape \(n, 3\)"),
        ([[0, 0, 0], [1, 0, 0], [0, np.nan, 0]], [[0, 1, 2]], "vertex 2"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, np.inf]], [[0, 1, 2]], "vertex 2"),
        (np.eye(3), [[0, 1, 3]], "face 0 refers to vertex 3 but there are only 3 vertices"),
        (np.eye(3), [[0, 1, 2], [0, -1, 2]], "face 1 refers to vertex -1"),
        (np.eye(3), [[0, 1]], "face 0 has 2 corners"),
        (np.eye(3), np.array([[0.0, 1.0, 2.0]]), "integer dtype"),
    ],
)
def test_bad_arrays_name_the_element(vertices, faces, message):
    with pytest.raises(ValueError, match=message):
        shapekit.Mesh(vertices, faces)


def test_bad_policy():
    with pytest.raises(ValueError, match="on_nonmanifold"):
        shapekit.Mesh(np.eye(3), [[0, 1, 2]], on_nonmanifold="drop")


# ---------------------------------------------------------------- half-edges
def check_halfedge_invariants(mesh):
    he = mesh.halfedges
    h = np.arange(mesh.n_halfedges)
    np.testing.assert_array_equal(he.next[he.prev], h)
    np.testing.assert_array_equal(he.from_vertex[he.next], he.to_vertex)
    np.testing.assert_array_equal(he.to_vertex[he.opposite], he.from_vertex)
    np.testing.assert_array_equal(he.face[he.next], he.face)
    np.testing.assert_array_equal(he.edge, h // 2)
    # Walking each face's half-edges gives back the face's corners in winding order.
    for f in range(min(mesh.n_faces, 200)):
        start = mesh.face_halfedge(f)
        corners, hh = [], start
        while True:
            corners.append(mesh.from_vertex(hh))
            hh = mesh.next_halfedge(hh)
            if hh == start:
                break
        row = mesh.face_indices[mesh.face_offsets[f] : mesh.face_offsets[f + 1]].tolist()
        k = row.index(corners[0])
        assert corners == row[k:] + row[:k]


def test_halfedges_of_a_tetrahedron(tetrahedron):
    mesh = shapekit.Mesh(*tetrahedron)
    check_halfedge_invariants(mesh)
    assert (mesh.halfedges.face >= 0).all()  # closed: no boundary half-edge
    assert not any(mesh.is_boundary_vertex(v) for v in range(4))


def test_halfedges_of_an_open_grid():
    mesh = shapekit.Mesh(*grid(4, 3))
    check_halfedge_invariants(mesh)
    boundary = mesh.halfedges.face < 0
    assert boundary.sum() == 2 * (4 + 3)
    assert mesh.is_boundary_vertex(0) and mesh.halfedge_face(mesh.vertex_halfedge(0)) == -1


def test_element_queries_check_bounds(tetrahedron):
    mesh = shapekit.Mesh(*tetrahedron)
    for call, arg in [
        (mesh.next_halfedge, 12),
        (mesh.to_vertex, -1),
        (mesh.opposite_halfedge, 99),
        (mesh.vertex_halfedge, 4),
        (mesh.face_halfedge, 4),
        (mesh.halfedge_edge, 12),
    ]:
        with pytest.raises(IndexError, match="out of range"):
            call(arg)


# ---------------------------------------------------------------- tables and adjacency
def test_tables_match_reference(cube_quads):
    vertices, faces = cube_quads
    mesh = shapekit.Mesh(vertices, faces)
    edges = np.sort(mesh.edges, axis=1)
    np.testing.assert_array_equal(
        np.unique(edges, axis=0), reference.undirected_edges((mesh.face_offsets, mesh.face_indices))
    )
    face_edges = mesh.face_edges()
    for f in range(6):
        row = faces[f]
        expected = [sorted((row[k], row[(k + 1) % 4])) for k in range(4)]
        assert [sorted(mesh.edges[e]) for e in face_edges.row(f)] == expected
    edge_faces = mesh.edge_faces()
    assert (edge_faces >= 0).all() and (edge_faces[:, 0] != edge_faces[:, 1]).all()


@pytest.mark.parametrize("name", ["bunny.off", "halftunnel.off", "spot_control_mesh.obj"])
def test_adjacency_matches_reference(name):
    data = read_mesh(shared_path("meshes", name))
    mesh = shapekit.Mesh(data["vertices"], (data["offsets"], data["indices"]))
    faces = (mesh.face_offsets, mesh.face_indices)
    rings = reference.vertex_neighbor_sets(mesh.n_vertices, faces)
    one_ring = mesh.vertex_neighbors()
    assert [set(one_ring.row(v).tolist()) for v in range(mesh.n_vertices)] == rings
    np.testing.assert_array_equal(mesh.valence(), [len(r) for r in rings])
    vertex_faces = mesh.vertex_faces()
    assert [set(vertex_faces.row(v).tolist()) for v in range(mesh.n_vertices)] == reference.vertex_face_sets(
        mesh.n_vertices, faces
    )
    # Two rings by sparse matrix powers of the adjacency matrix.
    import scipy.sparse as sp

    e = reference.undirected_edges(faces)
    a = sp.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(mesh.n_vertices,) * 2).tocsr()
    a = ((a + a.T + sp.eye(mesh.n_vertices)) > 0).astype(np.int32)
    two = (a @ a).tolil()
    ring2 = mesh.vertex_ring(2)
    for v in range(0, mesh.n_vertices, 37):
        assert set(ring2.row(v).tolist()) == set(two.rows[v]) - {v}
        assert ring2.row(v)[: one_ring.lengths[v]].tolist() == one_ring.row(v).tolist()  # nearer layer first
    # Faces across each edge.
    ff = mesh.face_faces()
    for f in range(0, mesh.n_faces, 53):
        share = {g for v in faces[1][faces[0][f] : faces[0][f + 1]] for g in vertex_faces.row(v).tolist()}
        across = {
            g
            for g in share
            if g != f
            and len(set(faces[1][faces[0][g] : faces[0][g + 1]]) & set(faces[1][faces[0][f] : faces[0][f + 1]])) >= 2
        }
        assert set(ff.row(f).tolist()) == across


def test_ring_needs_a_positive_count(tetrahedron):
    with pytest.raises(ValueError, match="rings must be at least 1"):
        shapekit.Mesh(*tetrahedron).vertex_ring(0)


# ---------------------------------------------------------------- normals and planes
@pytest.mark.parametrize("weighting", ["unweighted", "area", "angle"])
def test_vertex_normals_match_reference(weighting):
    data = read_mesh(shared_path("meshes", "spot_control_mesh.obj"))
    mesh = shapekit.Mesh(data["vertices"], (data["offsets"], data["indices"]))
    expected = reference.vertex_normals(mesh.vertices, (mesh.face_offsets, mesh.face_indices), weighting)
    np.testing.assert_allclose(mesh.vertex_normals(weighting), expected, atol=1e-12)
    with shapekit.checked():
        mesh.vertex_normals(weighting)


def test_normals_match_trimesh():
    trimesh = pytest.importorskip("trimesh")
    path = shared_path("meshes", "bunny.off")
    peer = trimesh.load(path, process=False)
    mesh = shapekit.Mesh(peer.vertices, peer.faces)
    np.testing.assert_allclose(mesh.face_normals(), peer.face_normals, atol=1e-9)
    # trimesh weights vertex normals by corner angle.
    np.testing.assert_allclose(mesh.vertex_normals("angle"), peer.vertex_normals, atol=1e-6)


def test_normals_of_known_shapes(cube_quads):
    mesh = shapekit.Mesh(*cube_quads)
    np.testing.assert_allclose(
        mesh.face_normals(), [[0, 0, -1], [0, 0, 1], [0, -1, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0]], atol=1e-15
    )
    corner = mesh.vertex_normals("unweighted")[6]  # the (1, 1, 1) corner
    np.testing.assert_allclose(corner, np.full(3, 1 / np.sqrt(3)))
    isolated = shapekit.Mesh(np.vstack([cube_quads[0], [[9, 9, 9]]]), cube_quads[1])
    assert isolated.vertex_normals()[8].tolist() == [0, 0, 0]


def test_planes_and_side_test(cube_quads):
    mesh = shapekit.Mesh(*cube_quads)
    planes = mesh.face_planes()
    np.testing.assert_allclose(planes[1], [0, 0, 1, -1])  # top: z = 1
    centre, outside, on_top = [0.5, 0.5, 0.5], [0.5, 0.5, 3.0], [0.2, 0.7, 1.0]
    side = mesh.plane_side([centre, outside, on_top])
    assert (side[0] == -1).all()  # the centre is behind every outward face
    assert side[1, 1] == 1 and side[2, 1] == 0
    np.testing.assert_array_equal(mesh.plane_side([outside, centre], faces=[1, 3]), [1, -1])
    with pytest.raises(ValueError, match=r"faces\[0\] = 6 is not a face"):
        mesh.plane_side([centre], faces=[6])


# ---------------------------------------------------------------- non-manifold input
def test_three_faces_on_one_edge_are_split_not_dropped():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float)
    faces = [[0, 1, 2], [1, 0, 3], [0, 1, 4]]
    mesh = shapekit.Mesh(vertices, faces)
    with pytest.warns(UserWarning, match="split"):
        mesh.halfedges  # the first use of the half-edge structure splits
    assert mesh.n_faces == 3
    assert mesh.split.cut_edges.tolist() == [[0, 1]]
    np.testing.assert_array_equal(mesh.stored_faces().indices, np.ravel(faces))
    np.testing.assert_array_equal(mesh.vertices[mesh.n_stored_vertices :], vertices[mesh.split.source_vertex])
    check_halfedge_invariants(mesh)
    with pytest.raises(shapekit.NonManifoldError, match="faces involved: 0, 1, 2") as caught:
        shapekit.Mesh(vertices, faces, on_nonmanifold="raise")
    assert caught.value.faces == [0, 1, 2]


def test_face_repeating_a_vertex_is_detached():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    mesh = quiet_mesh(vertices, [[0, 1, 2, 2], [0, 2, 3]])
    assert mesh.split.detached_faces.tolist() == [0]
    assert mesh.n_faces == 2 and mesh.stored_faces().indices.tolist() == [0, 1, 2, 2, 0, 2, 3]


def test_pinched_cow_splits_into_a_sphere():
    data = read_mesh(shared_path("meshes", "cow.obj"))
    mesh = quiet_mesh(data["vertices"], (data["offsets"], data["indices"]))
    assert len(mesh.split.split_vertices) == 1 and len(mesh.split.cut_edges) == 0
    # The half-edge mesh itself: V - E + F of the split surface is a sphere's.
    assert mesh.n_vertices - mesh.n_edges + mesh.n_faces == 2
    check_halfedge_invariants(mesh)


@pytest.mark.parametrize("name", ["truck.obj", "beetle.obj", "teapot.obj", "suzanne.obj"])
def test_messy_meshes_keep_every_face(name):
    data = read_mesh(shared_path("meshes", name))
    mesh = quiet_mesh(data["vertices"], (data["offsets"], data["indices"]))
    assert mesh.n_faces == len(data["offsets"]) - 1
    stored = mesh.stored_faces()
    np.testing.assert_array_equal(stored.offsets, data["offsets"])
    np.testing.assert_array_equal(stored.indices, data["indices"])
    check_halfedge_invariants(mesh)


def test_osd_nonmanifold_shape_builds():
    data = read_mesh(shared_path("osd-shapes", "catmark_nonman_edges.obj"))
    mesh = quiet_mesh(data["vertices"], (data["offsets"], data["indices"]))
    assert len(mesh.split.detached_faces) >= 14  # the faces repeating a vertex, at least
    check_halfedge_invariants(mesh)


# ---------------------------------------------------------------- checked mode and build
def test_checked_mode_catches_a_wrong_result(tetrahedron, monkeypatch):
    mesh = shapekit.Mesh(*tetrahedron)
    monkeypatch.setattr(reference, "face_normals", lambda v, f: np.zeros((4, 3)))
    with shapekit.checked(False):
        mesh.face_normals()  # off: no comparison
    with (
        shapekit.checked(),
        pytest.raises(shapekit.CheckError, match=r"(?s)Mesh.face_normals.*face_normals\[\(0, 2\)\]"),
    ):
        mesh.face_normals()
    monkeypatch.setenv("SHAPEKIT_CHECK", "1")
    assert shapekit.is_checked()
    with shapekit.checked(False):
        assert not shapekit.is_checked()


def test_library_versions_are_debian_12s():
    versions = dict(shapekit.library_versions())
    assert versions["OpenMesh"].startswith("9.0")
    assert versions["OpenSubdiv"].startswith("3.5")
    assert versions["OpenVDB"].startswith("10.")
    assert versions["Embree"].startswith("3.13")


# ---------------------------------------------------------------- any face soup builds
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@st.composite
def face_soups(draw):
    n = draw(st.integers(3, 9))
    polygon = st.lists(st.integers(0, n - 1), min_size=3, max_size=5)
    return n, draw(st.lists(polygon, min_size=1, max_size=14))


@settings(max_examples=300, deadline=None)
@given(face_soups())
def test_any_face_soup_builds_a_valid_halfedge_mesh(soup):
    n, faces = soup
    rng = np.random.default_rng(len(faces))
    mesh = quiet_mesh(rng.normal(size=(n, 3)), faces)
    assert mesh.n_faces == len(faces)
    stored = mesh.stored_faces()
    assert stored.indices.tolist() == [v for f in faces for v in f]
    check_halfedge_invariants(mesh)
    np.testing.assert_array_equal(mesh.vertices[n:], mesh.vertices[mesh.split.source_vertex])


# ---------------------------------------------------------------- the direct builder
def both_builders(vertices, faces):
    """The core mesh as built by default (the direct builder where the input allows) and by the
    general, splitting builder, from the same arrays."""
    from shapekit import _core
    from shapekit._faces import as_csr, as_vertices

    points = as_vertices(vertices)
    offsets, indices = (a.astype(np.int32) for a in as_csr(faces, len(points)))
    return (
        _core.mesh.HalfEdgeMesh(points, offsets, indices),
        _core.mesh.HalfEdgeMesh(points, offsets, indices, general_builder=True),
    )


def assert_same_structure(fast, general):
    """Half-edge by half-edge: next, prev, opposite (h ^ 1 in both), to/from vertex and face;
    each vertex's outgoing half-edge (a boundary one on the boundary), each face's half-edge,
    the points, the faces and the split."""
    assert (fast.n_vertices, fast.n_edges, fast.n_faces) == (general.n_vertices, general.n_edges, general.n_faces)
    a, b = fast.halfedge_arrays(), general.halfedge_arrays()
    for key in ("next", "prev", "to_vertex", "from_vertex", "face"):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key), err_msg=key)
    np.testing.assert_array_equal(fast.vertex_outgoing_halfedge(), general.vertex_outgoing_halfedge())
    assert [fast.face_halfedge(f) for f in range(fast.n_faces)] == [
        general.face_halfedge(f) for f in range(general.n_faces)
    ]
    boundary = np.flatnonzero(a.face < 0)
    assert [fast.is_boundary_vertex(v) for v in range(fast.n_vertices)] == [
        general.is_boundary_vertex(v) for v in range(general.n_vertices)
    ]
    np.testing.assert_array_equal(a.next[boundary] >= 0, True)  # boundary loops are closed
    np.testing.assert_array_equal(fast.points, general.points)
    for x, y in zip(fast.faces(), general.faces()):
        np.testing.assert_array_equal(x, y)
    for x, y in zip(fast.split_report(), general.split_report()):
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize(
    "name",
    [
        "bunny.off",
        "armadillo.obj",
        "spot_quadrangulated.obj",
        "horse_quad.obj",
        "fandisk.obj",
        "planexy.off",
        "halftunnel.off",
        "camelhead.off",
    ],
)
def test_direct_builder_matches_the_general_one_on_shared_meshes(name):
    data = read_mesh(shared_path("meshes", name))
    fast, general = both_builders(data["vertices"], (data["offsets"], data["indices"]))
    assert fast.built_directly and not general.built_directly
    assert_same_structure(fast, general)


def random_surface(rng):
    """Several grid patches of triangles and quads, holes punched in them, vertices renumbered,
    faces shuffled and their corners rotated, unused vertices among them: boundaries, holes,
    components, isolated vertices, and (where holes touch at a corner) pinched vertices."""
    pieces, offset = [], 0
    for _ in range(rng.integers(1, 4)):
        nx, ny = rng.integers(2, 7, size=2)
        ids = np.arange((nx + 1) * (ny + 1)).reshape(nx + 1, ny + 1) + offset
        for i in range(nx):
            for j in range(ny):
                if rng.random() < 0.15:
                    continue  # a hole
                a, b, c, d = ids[i, j], ids[i + 1, j], ids[i + 1, j + 1], ids[i, j + 1]
                pieces += [[a, b, c, d]] if rng.random() < 0.3 else [[a, b, c], [a, c, d]]
        offset += ids.size
    n = offset + rng.integers(0, 3)
    relabel = rng.permutation(n)
    faces = [np.roll(relabel[f], rng.integers(len(f))).tolist() for f in pieces]
    return rng.normal(size=(n, 3)), [faces[i] for i in rng.permutation(len(faces))]


def test_direct_builder_matches_the_general_one_on_random_surfaces():
    rng = np.random.default_rng(7)
    built = {True: 0, False: 0}
    for _ in range(300):
        vertices, faces = random_surface(rng)
        if not faces:
            continue
        fast, general = both_builders(vertices, faces)
        built[fast.built_directly] += 1
        assert fast.built_directly == (len(general.split_report()[0]) == 0)
        assert_same_structure(fast, general)
    assert built[True] > 100 and built[False] > 10  # both paths were exercised


@pytest.mark.parametrize(
    "faces, reason",
    [
        ([[0, 1, 2], [0, 1, 3]], "two faces wound the same way"),
        ([[0, 1, 2], [1, 0, 3], [0, 1, 4]], "an edge with three faces"),
        ([[0, 1, 2], [0, 3, 4]], "two fans at vertex 0"),
        ([[0, 1, 0, 2]], "a face repeating a vertex"),
    ],
)
def test_nonmanifold_input_takes_the_general_builder(faces, reason):
    vertices = np.random.default_rng(1).normal(size=(5, 3))
    fast, general = both_builders(vertices, faces)
    assert not fast.built_directly, reason
    assert_same_structure(fast, general)
    with pytest.raises(shapekit.NonManifoldError, match="not a manifold the half-edge structure can hold"):
        shapekit.Mesh(vertices, faces, on_nonmanifold="raise")
    with pytest.warns(UserWarning, match="split to fit the half-edge structure"):
        shapekit.Mesh(vertices, faces).split


@settings(max_examples=300, deadline=None)
@given(face_soups())
def test_direct_builder_matches_the_general_one_on_any_soup(soup):
    n, faces = soup
    fast, general = both_builders(np.random.default_rng(n).normal(size=(n, 3)), faces)
    assert_same_structure(fast, general)


def test_copy_keeps_the_structure_and_edits():
    mesh = quiet_mesh(*grid(3, 2))
    mesh.vertices[0] = [9, 9, 9]
    twin = mesh.copy()
    assert_same_structure(twin._he, mesh._he)
    twin.vertices[1] = [7, 7, 7]
    assert mesh.vertices[1].tolist() != [7, 7, 7] and twin.vertices[0].tolist() == [9, 9, 9]


# ---------------------------------------------------------------- arrays first: the half-edge structure on demand
def test_array_queries_never_build_the_halfedge_structure(tmp_path):
    from shapekit import primitives, volume
    from shapekit.rays import RayScene

    mesh = primitives.icosphere(2)
    path = tmp_path / "sphere.ply"
    mesh.save(path)
    loaded = shapekit.load(path)
    for query in (
        lambda m: m.topology(),
        lambda m: m.face_normals(),
        lambda m: m.vertex_normals("angle"),
        lambda m: m.face_planes(),
        lambda m: m.bounds,
        lambda m: m.area,
        lambda m: m.volume,
        lambda m: m.centroid,
        lambda m: m.is_watertight,
        lambda m: m.euler_characteristic,
        lambda m: m.split_components(),
        lambda m: m + m,
        lambda m: m.copy(),
        lambda m: repr(m),
        lambda m: m.save(tmp_path / "again.off"),
        lambda m: RayScene(m),
        lambda m: volume.mesh_to_level_set(m, 0.1),
        lambda m: m.faces,
        lambda m: m.stored_faces(),
        lambda m: m.subdivide("loop", 1),
        lambda m: m.subdivide("midpoint", 1),
        lambda m: m.transformed(np.diag([2.0, 2.0, 2.0, 1.0])),
    ):
        query(loaded)
    assert not loaded.has_halfedge_structure
    assert loaded.face_indices.dtype == np.int32 and loaded.face_offsets.dtype == np.int32


@pytest.mark.parametrize(
    "query",
    [
        lambda m: m.halfedges,
        lambda m: m.edges,
        lambda m: m.vertex_neighbors(),
        lambda m: m.n_edges,
        lambda m: m.split,
        lambda m: m.next_halfedge(0),
        lambda m: m.smooth(2, measure=False),
    ],
)
def test_halfedge_queries_build_it_once(query):
    from shapekit import primitives

    mesh = primitives.icosphere(1)
    assert not mesh.has_halfedge_structure
    query(mesh)
    assert mesh.has_halfedge_structure
    built = mesh._halfedge_structure()
    query(mesh)
    assert mesh._halfedge_structure() is built  # cached


def test_editing_connectivity_drops_the_structure_and_positions_follow(tetrahedron):
    vertices, faces = tetrahedron
    mesh = shapekit.Mesh(vertices, faces)
    assert mesh.n_edges == 6
    mesh.faces = faces[:, ::-1]  # every face reversed
    assert not mesh.has_halfedge_structure
    np.testing.assert_array_equal(mesh.faces, faces[:, ::-1])
    assert mesh.topology().signed_volume == pytest.approx(-1 / 6)
    mesh.faces = faces
    # Positions edited in place after the build are what the half-edge operations see.
    held = mesh.vertices
    mesh.halfedges
    held[3] = [0.0, 0.0, 3.0]
    np.testing.assert_array_equal(mesh._he.points[3], [0.0, 0.0, 3.0])
    with pytest.raises(ValueError, match="face 1 refers to vertex 3 but there are only 3 vertices"):
        mesh.vertices = vertices[:3]
    with pytest.raises(ValueError, match="vertex 1"):
        mesh.vertices = np.array([[0, 0, 0], [np.nan, 0, 0], [0, 1, 0], [0, 0, 1]])
    mesh.vertices = vertices * 2
    assert mesh.volume == pytest.approx(8 / 6)


def test_split_happens_at_the_build_and_keeps_the_stored_arrays():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float)
    faces = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    mesh = shapekit.Mesh(vertices, faces)
    # Before the build: the arrays as given, and the topology report of them.
    assert mesh.n_vertices == 5 and not mesh.has_halfedge_structure
    np.testing.assert_array_equal(mesh.faces, faces)
    assert not mesh.topology().is_edge_manifold and not mesh.is_watertight
    with pytest.warns(UserWarning, match="split to fit the half-edge structure"):
        mesh.vertex_neighbors()
    # After it: copies appended, the faces refer to them, the stored form is unchanged.
    assert mesh.n_vertices > 5 and mesh.n_stored_vertices == 5
    np.testing.assert_array_equal(mesh.stored_faces().indices, faces.ravel())
    np.testing.assert_array_equal(mesh.vertices[5:], vertices[mesh.split.source_vertex])
    assert not mesh.topology().is_edge_manifold  # still describes the faces as stored
    with pytest.raises(shapekit.NonManifoldError):
        shapekit.Mesh(vertices, faces, on_nonmanifold="raise")  # "raise" builds at once


def test_one_polygon_of_many_corners_builds_in_linear_time():
    n = 300_000
    angle = np.linspace(0, 2 * np.pi, n, endpoint=False)
    vertices = np.stack([np.cos(angle), np.sin(angle), np.zeros(n)], axis=1)
    mesh = shapekit.Mesh(vertices, (np.array([0, n]), np.arange(n)))
    assert mesh.n_edges == n and mesh.topology().n_boundary_loops == 1
    repeated = shapekit.Mesh(vertices, (np.array([0, n + 1]), np.append(np.arange(n), 7)))
    with pytest.warns(UserWarning, match="faces detached: 1"):
        repeated.split


# ---------------------------------------------------------------- the everyday API, against trimesh
def _peer_meshes():
    from shapekit import primitives

    yield "icosphere", primitives.icosphere(3, 2.0)
    yield "torus", shapekit.Mesh(*_torus(24, 12))
    path = shared_path("meshes", "bunny.off")
    yield "bunny", shapekit.load(path)


def _torus(n_major, n_minor):
    u, v = np.meshgrid(
        np.linspace(0, 2 * np.pi, n_major, endpoint=False),
        np.linspace(0, 2 * np.pi, n_minor, endpoint=False),
        indexing="ij",
    )
    vertices = np.stack([(2 + np.cos(v)) * np.cos(u), (2 + np.cos(v)) * np.sin(u), np.sin(v)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n_major), np.arange(n_minor), indexing="ij")
    a, b = i * n_minor + j, ((i + 1) % n_major) * n_minor + j
    c, d = ((i + 1) % n_major) * n_minor + (j + 1) % n_minor, i * n_minor + (j + 1) % n_minor
    return vertices, np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])


def test_conveniences_match_trimesh():
    trimesh = pytest.importorskip("trimesh")
    for name, mesh in _peer_meshes():
        peer = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
        np.testing.assert_allclose(mesh.bounds, peer.bounds, err_msg=name)
        np.testing.assert_allclose(mesh.extents, peer.extents, err_msg=name)
        assert mesh.area == pytest.approx(peer.area, rel=1e-12), name
        np.testing.assert_allclose(mesh.centroid, peer.centroid, atol=1e-12, err_msg=name)
        assert mesh.is_watertight == peer.is_watertight, name
        assert mesh.euler_characteristic == peer.euler_number, name
        if peer.is_watertight:
            assert mesh.volume == pytest.approx(peer.volume, rel=1e-12), name


def test_volume_of_an_open_mesh_is_refused():
    mesh = shapekit.Mesh(*grid(2, 2))
    with pytest.raises(ValueError, match=r"not closed .8 boundary edges"):
        mesh.volume
    assert not mesh.is_watertight and mesh.euler_characteristic == 1


def test_transforms_match_trimesh_and_keep_outward_faces():
    trimesh = pytest.importorskip("trimesh")
    from shapekit import transform

    mesh = shapekit.Mesh(*_torus(16, 8))
    matrix = transform.compose(
        transform.translation([1, 2, 3]), transform.rotation([1, 1, 0], 0.7), transform.scaling([2, 1, 0.5])
    )
    peer = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False).apply_transform(matrix)
    moved = mesh.transformed(matrix)
    np.testing.assert_allclose(moved.vertices, peer.vertices, atol=1e-12)
    assert moved.volume == pytest.approx(peer.volume) and moved.volume == pytest.approx(mesh.volume)
    assert mesh.volume == pytest.approx(_torus_volume(16, 8))  # the original is unchanged
    mirrored = mesh.transformed(np.diag([-1.0, 1.0, 1.0, 1.0]))
    assert mirrored.volume == pytest.approx(mesh.volume)  # faces reversed: still outward
    assert mirrored.topology().is_consistently_oriented
    same = mesh.copy()
    assert same.apply_transform(np.eye(3) * 3) is same and same.volume == pytest.approx(27 * mesh.volume)


def _torus_volume(n_major, n_minor):
    trimesh = pytest.importorskip("trimesh")
    return trimesh.Trimesh(*_torus(n_major, n_minor), process=False).volume


def test_components_and_concatenation_match_trimesh():
    trimesh = pytest.importorskip("trimesh")
    from shapekit import primitives

    a, b = primitives.icosphere(1), shapekit.Mesh(*_torus(12, 6)).transformed(np.diag([1, 1, 1, 1.0]))
    b.apply_transform(np.array([[1, 0, 0, 5], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]]))
    both = a + b
    peer = trimesh.util.concatenate([trimesh.Trimesh(m.vertices, m.faces, process=False) for m in (a, b)])
    np.testing.assert_array_equal(both.faces, peer.faces)
    np.testing.assert_allclose(both.vertices, peer.vertices)
    assert sum([a, b]).n_faces == both.n_faces == shapekit.concatenate([a, b]).n_faces
    parts = both.split_components()
    peer_parts = peer.split(only_watertight=False)
    assert len(parts) == len(peer_parts) == both.topology().n_components == 2
    for part, expected in zip(parts, (a, b)):
        np.testing.assert_array_equal(part.faces, expected.faces)
        np.testing.assert_allclose(part.vertices, expected.vertices)
    # Two triangles meeting at one vertex: one part by vertex, two by edge (as trimesh splits).
    bow = shapekit.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], [[0, 1, 2], [0, 3, 4]])
    assert len(bow.split_components()) == 1
    by_edge = bow.split_components("edge")
    assert [p.n_vertices for p in by_edge] == [3, 3]
    assert len(trimesh.Trimesh(bow.vertices, bow.faces, process=False).split(only_watertight=False)) == 2
    with pytest.raises(ValueError, match="connectivity must be 'vertex' or 'edge'"):
        bow.split_components("face")


def test_normals_survive_extreme_scales():
    from shapekit import primitives

    sphere = primitives.icosphere(2)
    expected_faces, expected_vertices = sphere.face_normals(), sphere.vertex_normals("area")
    for scale in (1e300, 1e-300):
        scaled = shapekit.Mesh(sphere.vertices * scale, sphere.faces)
        np.testing.assert_allclose(scaled.face_normals(), expected_faces, atol=1e-12)
        np.testing.assert_allclose(scaled.vertex_normals("area"), expected_vertices, atol=1e-12)
        np.testing.assert_allclose(scaled.vertex_normals("angle"), sphere.vertex_normals("angle"), atol=1e-12)


def test_a_face_spanning_1e300_still_counts_in_its_vertices_normals():
    # Face 2 runs from 1e-300 to 1e300 in x: its scaled Newell vector is near 1e-296, whose
    # squared length underflows; its unit normal must still reach vertex 1.
    vertices = [[0.1, 0.25, -3.0], [1.0, -0.5, 2.0], [2.5, 1.5, 0.0], [-1e-300, 3.0, 32767.0], [1e300, -2.0, -32768.0]]
    mesh = shapekit.Mesh(vertices, [[0, 1, 2], [0, 2, 3, 4], [4, 3, 2, 1, 0]])
    face = mesh.face_normals()
    expected = (face[0] + face[2]) / np.linalg.norm(face[0] + face[2])
    with shapekit.checked():
        np.testing.assert_allclose(mesh.vertex_normals("unweighted")[1], expected, atol=1e-12)
        np.testing.assert_allclose(mesh.vertex_normals("area")[1], face[2], atol=1e-12)  # face 0 is 1e-600 of face 2


# ---------------------------------------------------------------- chaining and mesh-likes
def test_chained_operations_carry_their_reports():
    from shapekit import primitives, processing, repair

    sphere = primitives.icosphere(3)
    chained = sphere.subdivide("loop", 1).decimate(0.25, measure=False).smooth(3, measure=False)
    refined = shapekit.subdivide(sphere, "loop", 1)
    decimated, _ = processing.decimate(refined, 0.25, measure=False)
    smoothed, smooth_report = processing.smooth_taubin(decimated, 3, measure=False)
    np.testing.assert_array_equal(chained.faces, smoothed.faces)
    np.testing.assert_allclose(chained.vertices, smoothed.vertices)
    assert str(chained.report) == str(smooth_report)
    assert sphere.decimate(0.5, measure=False).report.n_faces_after == sphere.n_faces // 2
    soup = shapekit.Mesh(sphere.vertices[sphere.faces.ravel()], np.arange(3 * sphere.n_faces).reshape(-1, 3))
    cleaned = soup.repair()
    assert cleaned.n_vertices == sphere.n_vertices and cleaned.is_watertight
    assert cleaned.report.weld.n_merged == 3 * sphere.n_faces - sphere.n_vertices
    assert isinstance(cleaned.report, repair.CleanReport)


def test_every_mesh_like_is_accepted():
    trimesh = pytest.importorskip("trimesh")
    meshio = pytest.importorskip("meshio")
    from shapekit import primitives, processing, volume

    sphere = primitives.icosphere(2)
    likes = {
        "pair": (sphere.vertices, sphere.faces),
        "list": [sphere.vertices, sphere.faces.tolist()],
        "trimesh": trimesh.Trimesh(sphere.vertices, sphere.faces, process=False),
        "meshio": meshio.Mesh(sphere.vertices, [("triangle", sphere.faces)]),
    }
    for module in ("open3d", "pyvista"):
        try:
            __import__(module)
        except Exception:
            continue
        likes[module] = sphere.to_open3d() if module == "open3d" else sphere.to_pyvista()
    expected = sphere.topology()
    for name, like in likes.items():
        mesh = shapekit.as_mesh(like)
        assert mesh.topology() == expected, name
        assert shapekit.subdivide(like, "loop", 1).n_faces == 4 * sphere.n_faces, name
        assert processing.decimate(like, 0.5, measure=False)[0].n_faces == sphere.n_faces // 2, name
        assert volume.mesh_to_level_set(like, 0.2).active_voxel_count > 0, name
        assert shapekit.concatenate([like, sphere]).n_faces == 2 * sphere.n_faces, name
    assert shapekit.as_mesh(sphere) is sphere
    with pytest.raises(TypeError, match=r"mesh must be a shapekit\.Mesh, a .vertices, faces. pair"):
        shapekit.as_mesh("sphere.obj")
    with pytest.raises(TypeError, match=r"^mesh must be"):
        shapekit.subdivide(42, "loop")
