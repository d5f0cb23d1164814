"""The C++ topology report (shapekit._core.topology) against the plain-numpy reference.

Every field must agree (topology_differences empty); the boundary loops are also checked to be
the very same sequences, start vertex and direction included, since the C++ mirrors the
reference's walking rule exactly.
"""

import dataclasses
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import grid, shared_files
from shapekit import _core
from shapekit._faces import as_csr, as_vertices
from shapekit.reference.io import read_mesh
from shapekit.reference.topology import topology as reference_topology
from shapekit.topology import Topology, topology_differences

MESH_FILES = shared_files("meshes") + shared_files("osd-shapes")


def core_topology(vertices, faces) -> Topology:
    vertices = as_vertices(vertices)
    offsets, indices = as_csr(faces, len(vertices))
    return Topology.from_report(_core.topology.report(vertices, offsets.astype(np.int32), indices.astype(np.int32)))


def assert_matches_reference(vertices, faces):
    core = core_topology(vertices, faces)
    ref = reference_topology(vertices, faces)
    diffs = topology_differences(core, ref, labels=("C++", "reference"))
    assert not diffs, "\n".join(diffs)
    assert len(core.boundary_loops) == len(ref.boundary_loops)
    for a, b in zip(core.boundary_loops, ref.boundary_loops):
        np.testing.assert_array_equal(a, b)
    return core


# ---------------------------------------------------------------- the shared data
@pytest.mark.parametrize("path", MESH_FILES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_shared_meshes_match_reference(path):
    mesh = read_mesh(path)
    assert_matches_reference(mesh["vertices"], (mesh["offsets"], mesh["indices"]))


@pytest.mark.parametrize("name", ["armadillo.obj", "teapot.obj", "truck.obj"])
def test_shuffled_mesh_matches_reference(name):
    """Vertex and face order must not matter beyond what the definitions say."""
    paths = [p for p in MESH_FILES if p.name == name]
    if not paths:
        pytest.skip(f"{name} is not available")
    mesh = read_mesh(paths[0])
    rng = np.random.default_rng(7)
    n = len(mesh["vertices"])
    perm = rng.permutation(n)
    inverse = np.empty(n, dtype=np.int64)
    inverse[perm] = np.arange(n)
    offsets, indices = mesh["offsets"], mesh["indices"]
    polys = [inverse[indices[offsets[f] : offsets[f + 1]]] for f in rng.permutation(len(offsets) - 1)]
    assert_matches_reference(mesh["vertices"][perm], polys)


# ---------------------------------------------------------------- synthetic cases
def test_report_attributes_are_the_dataclass_fields(tetrahedron):
    vertices, faces = tetrahedron
    r = _core.topology.report(vertices, np.arange(0, 13, 3, dtype=np.int32), faces.ravel().astype(np.int32))
    assert {name for name in dir(r) if not name.startswith("_")} == {f.name for f in dataclasses.fields(Topology)}


def test_tetrahedron(tetrahedron):
    t = assert_matches_reference(*tetrahedron)
    assert (t.n_vertices, t.n_edges, t.n_faces, t.euler_characteristic, t.genus) == (4, 6, 4, 2, 0)
    assert t.is_closed and t.is_orientable and t.is_consistently_oriented
    assert t.signed_volume == pytest.approx(1 / 6)


def test_cube_quads(cube_quads):
    t = assert_matches_reference(*cube_quads)
    assert t.genus == 0 and t.signed_volume == pytest.approx(1.0) and t.area == pytest.approx(6.0)


@pytest.mark.parametrize("offset", [0.0, 5e6, 1e15])
def test_signed_volume_far_from_the_origin_is_exact_for_the_stored_coordinates(cube_quads, offset):
    # At 1e15 the coordinates are multiples of 0.125, so the translated cube is not a unit cube:
    # the exact volume of the stored coordinates, summed in rationals, is the answer to match.
    vertices, faces = cube_quads
    rng = np.random.default_rng(3)
    stored = np.asarray(vertices, float) + rng.uniform(-0.2, 0.2, (len(vertices), 3)) + [offset, 0.0, 0.0]
    exact = Fraction(0)
    rational = [[Fraction(x) for x in row] for row in stored]
    for face in faces:
        a = rational[face[0]]
        for b, c in zip((rational[i] for i in face[1:-1]), (rational[i] for i in face[2:])):
            exact += (
                a[0] * (b[1] * c[2] - b[2] * c[1])
                - a[1] * (b[0] * c[2] - b[2] * c[0])
                + a[2] * (b[0] * c[1] - b[1] * c[0])
            )
    t = assert_matches_reference(stored, faces)
    assert t.signed_volume == pytest.approx(float(exact / 6), rel=1e-12)
    assert reference_topology(stored, faces).signed_volume == pytest.approx(float(exact / 6), rel=1e-12)


def torus_grid(nu=8, nv=5):
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    u, w = 2 * np.pi * i.ravel() / nu, 2 * np.pi * j.ravel() / nv
    vertices = np.stack([(2 + np.cos(w)) * np.cos(u), (2 + np.cos(w)) * np.sin(u), np.sin(w)], axis=1)
    idx = lambda a, b: (a % nu) * nv + (b % nv)  # noqa: E731
    faces = np.stack([idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)], axis=-1).reshape(-1, 4)
    return vertices, faces


def test_torus_grid():
    t = assert_matches_reference(*torus_grid())
    assert t.genus == 1 and t.euler_characteristic == 0 and t.is_closed


def test_double_torus_components():
    v, f = torus_grid()
    t = assert_matches_reference(np.concatenate([v, v + 10]), np.concatenate([f, f + len(v)]))
    assert t.n_components == 2 and t.genus == 2


def test_grid_disk():
    t = assert_matches_reference(*grid(6, 4))
    assert t.genus == 0 and t.n_boundary_loops == 1 and len(t.boundary_loops[0]) == 20


def test_grid_with_holes():
    v, f = grid(9, 9)
    keep = np.ones(len(f), bool)
    keep[[10, 10 + 81, 50, 50 + 81]] = False  # two square holes (each two triangles)
    t = assert_matches_reference(v, f[keep])
    assert t.n_boundary_loops == 3 and t.genus == 0


def test_moebius_strip():
    n = 7
    angle = 2 * np.pi * np.arange(n) / n
    inner = np.stack([np.cos(angle) * 0.8, np.sin(angle) * 0.8, np.zeros(n)], axis=1)
    outer = np.stack([np.cos(angle) * 1.2, np.sin(angle) * 1.2, np.zeros(n)], axis=1)
    vertices = np.concatenate([inner, outer])
    faces = [[i, (i + 1), n + i + 1, n + i] for i in range(n - 1)]
    faces.append([n - 1, n, 0, 2 * n - 1])  # the half twist: inner meets outer
    t = assert_matches_reference(vertices, faces)
    assert not t.is_orientable and t.genus is None and t.n_boundary_loops == 1


def test_bow_tie():
    vertices = np.array([[0, 0, 0], [1, 1, 0], [1, -1, 0], [-1, 1, 0], [-1, -1, 0]], float)
    t = assert_matches_reference(vertices, [[0, 2, 1], [0, 3, 4]])
    assert t.nonmanifold_vertices.tolist() == [0] and not t.is_vertex_manifold and t.genus is None
    assert t.n_components == 1 and t.n_boundary_loops == 1 and len(t.boundary_loops[0]) == 6


def test_three_faces_on_an_edge():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float)
    t = assert_matches_reference(vertices, [[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    assert t.nonmanifold_edges.tolist() == [[0, 1]] and not t.is_edge_manifold


def test_two_cubes_sharing_a_vertex(cube_quads):
    v, f = cube_quads
    # The second cube, shifted by (1, 1, 1), has its corner 0 at the first cube's vertex 6;
    # its other corners i = 1..7 become new vertices 7 + i.
    vertices = np.concatenate([v, v[1:] + 1])
    second = np.where(f == 0, 6, f + 7)
    t = assert_matches_reference(vertices, np.concatenate([f, second]))
    assert t.nonmanifold_vertices.tolist() == [6] and t.n_components == 1 and t.is_closed


def test_inconsistent_but_orientable(tetrahedron):
    v, f = tetrahedron
    f = f.copy()
    f[0] = f[0][::-1]
    t = assert_matches_reference(v, f)
    assert t.is_orientable and not t.is_consistently_oriented and t.genus == 0


def test_empty_mesh():
    t = assert_matches_reference(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    assert (t.n_vertices, t.n_faces, t.n_components, t.genus, t.is_closed) == (0, 0, 0, 0, False)
    assert t.bbox.tolist() == [[0, 0, 0], [0, 0, 0]] and t.signed_volume is None


def test_only_unreferenced_vertices():
    vertices = np.array([[0, 0, 0], [2, -1, 3], [1, 5, 0]], float)
    t = assert_matches_reference(vertices, np.zeros((0, 3), dtype=np.int64))
    assert t.n_unreferenced_vertices == 3 and t.n_components == 0
    assert t.bbox.tolist() == [[0, -1, 0], [2, 5, 3]]


def test_unreferenced_vertices_among_used_ones(tetrahedron):
    v, f = tetrahedron
    t = assert_matches_reference(np.concatenate([v, [[9.0, 9, 9]]])[[4, 0, 1, 2, 3]], f + 1)
    assert t.n_unreferenced_vertices == 1 and t.genus == 0


@pytest.mark.parametrize(
    "faces",
    [
        [[0, 1, 1]],  # consecutive repeat: a degenerate half-edge
        [[0, 1, 2, 0]],  # last == first
        [[0, 1, 0, 2]],  # non-consecutive repeat
        [[0, 0, 0]],  # nothing but degenerate half-edges
        [[0, 1, 2], [0, 2, 1, 1]],
        [[0, 1, 2, 1, 3]],
    ],
)
def test_faces_repeating_a_vertex(faces):
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    assert_matches_reference(vertices, faces)


def test_nonmanifold_osd_style_fan():
    # several sheets through one vertex and one edge, boundary ends paired across fans
    vertices = np.random.default_rng(1).random((9, 3))
    faces = [[0, 1, 2], [0, 2, 3], [0, 4, 5], [0, 5, 6], [0, 1, 7], [1, 0, 8], [0, 6, 4]]
    assert_matches_reference(vertices, faces)


@pytest.mark.parametrize("n", [5, 31, 32, 33, 40, 100])
def test_high_valence_vertex(n):
    """A cone with n sides closed by one n-gon: the apex has n corners, the base face n."""
    angle = 2 * np.pi * np.arange(n) / n
    vertices = np.concatenate([[[0, 0, 1.0]], np.stack([np.cos(angle), np.sin(angle), np.zeros(n)], axis=1)])
    sides = [[0, 1 + i, 1 + (i + 1) % n] for i in range(n)]
    base = [list(range(n, 0, -1))]
    t = assert_matches_reference(vertices, sides + base)
    assert t.genus == 0 and t.is_closed and t.signed_volume > 0
    t = assert_matches_reference(vertices, sides[: n // 2] + sides[n // 2 + 1 :] + [sides[n // 2][::-1]] * 2)
    assert not t.is_edge_manifold


# ---------------------------------------------------------------- bad input
GOOD_POINTS = np.zeros((4, 3))


@pytest.mark.parametrize(
    "points, offsets, indices",
    [
        (GOOD_POINTS, [0, 3], [0, 1, 4]),  # index out of range
        (GOOD_POINTS, [0, 3], [0, -1, 2]),  # negative index
        (GOOD_POINTS, [1, 3], [0, 1, 2]),  # offsets not starting at 0
        (GOOD_POINTS, [0, 3, 2], [0, 1, 2]),  # decreasing offsets
        (GOOD_POINTS, [0, 6, 3], [0, 1, 2]),  # an offset beyond the indices
        (GOOD_POINTS, [0, 2], [0, 1]),  # a face with two corners
        (GOOD_POINTS, [0, 3], [0, 1, 2, 3]),  # last offset != len(indices)
        (GOOD_POINTS, [], []),  # no offsets at all
        (GOOD_POINTS, [[0, 3]], [0, 1, 2]),  # 2-D offsets
        (np.zeros((4, 2)), [0, 3], [0, 1, 2]),  # points not (n, 3)
        (np.array([[0, 0, 0], [np.nan, 0, 0], [0, 1, 0]]), [0, 3], [0, 1, 2]),
        (np.array([[0, 0, 0], [np.inf, 0, 0], [0, 1, 0]]), [0, 3], [0, 1, 2]),
        (GOOD_POINTS, [0, 3], [0.0, 1.0, 2.0]),  # float indices
        (GOOD_POINTS, [0, 3], np.array([0, 1, 2**33], dtype=np.int64)),  # beyond int32
    ],
)
def test_bad_input_raises_value_error(points, offsets, indices):
    with pytest.raises(ValueError):
        _core.topology.report(np.asarray(points, dtype=float), np.asarray(offsets), np.asarray(indices))


def test_int64_and_unsigned_inputs_are_accepted(tetrahedron):
    v, f = tetrahedron
    expected = core_topology(v, f)
    for dtype in (np.int64, np.uint16, np.uint32):
        d = _core.topology.report(v, np.arange(0, 13, 3).astype(dtype), f.ravel().astype(dtype))
        assert not topology_differences(Topology.from_report(d), expected)


# ---------------------------------------------------------------- random small meshes
@st.composite
def small_meshes(draw):
    """Random triangles and quads over a handful of vertices: plenty of non-manifold edges,
    pinch vertices, repeated vertices and inconsistent orientation. Integer coordinates keep
    the volumes exact."""
    n = draw(st.integers(1, 7))
    sizes = draw(st.lists(st.sampled_from([3, 3, 4, 5]), max_size=12))
    faces = [draw(st.lists(st.integers(0, n - 1), min_size=k, max_size=k)) for k in sizes]
    coords = draw(st.lists(st.integers(-3, 3), min_size=3 * n, max_size=3 * n))
    return np.array(coords, dtype=float).reshape(n, 3), faces


@st.composite
def closed_ish_meshes(draw):
    """Faces of an octahedron and a cube (sharing vertices), some dropped, flipped or repeated,
    so closed, orientable and genus-defined cases occur often too."""
    octa = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]]
    cube = [[6, 9, 8, 7], [10, 11, 12, 13], [6, 7, 11, 10], [7, 8, 12, 11], [8, 9, 13, 12], [9, 6, 10, 13]]
    pool = octa + cube + [[0, 6, 7], [1, 12, 8]]
    chosen = draw(st.lists(st.sampled_from(range(len(pool))), max_size=20))
    faces = []
    for i in chosen:
        face = list(pool[i])
        if draw(st.booleans()):
            face = face[::-1]
        faces.append(face)
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    vertices = rng.integers(-4, 5, size=(14, 3)).astype(float)
    return vertices, faces


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_meshes())
def test_random_small_meshes_match_reference(mesh):
    assert_matches_reference(*mesh)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(closed_ish_meshes())
def test_random_closed_ish_meshes_match_reference(mesh):
    assert_matches_reference(*mesh)


def test_overflowing_area_is_infinite_like_the_reference():
    # 1e300 coordinates overflow the cross product: the sum is +inf, never the NaN that the
    # compensation term (inf - inf) would make of it.
    vertices = np.array([[0, 0, 0], [1e300, 0, 0], [0, 1e300, 0], [1, 1, 1]], dtype=float)
    faces = [[0, 1, 2], [0, 1, 3]]
    got = core_topology(vertices, faces)
    assert got.area == np.inf and got.area == reference_topology(vertices, faces).area
    assert not topology_differences(got, reference_topology(vertices, faces))


@pytest.mark.parametrize("face", [[0, 0, 0], [0, 0, 1], [0, 1, 0, 1]])
def test_faces_collapsed_to_a_point_or_segment_are_not_a_closed_surface(face):
    # A single face [0, 0, 0] was once reported as a closed genus-0 surface: its degenerate edges
    # leave no boundary edge, but it bounds nothing.
    vertices = np.eye(3)
    t = core_topology(vertices, [face])
    assert t.is_closed is False and t.genus is None and t.signed_volume is None
    r = reference_topology(vertices, [face])
    assert r.is_closed is False and r.genus is None


def test_a_closed_mesh_with_one_collapsed_face_is_not_closed(tetrahedron):
    vertices, faces = tetrahedron
    t = core_topology(vertices, [*faces.tolist(), [0, 0, 1]])
    assert not t.is_closed and t.genus is None
    assert core_topology(vertices, faces).is_closed
    assert_matches_reference(vertices, [*faces.tolist(), [0, 0, 1]])
