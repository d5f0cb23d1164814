"""Tests for shapekit.structures: the textbook mesh data structures converted from a Mesh.

Each C++ conversion is compared with the plain-numpy reference (shapekit.reference.structures,
computed from (vertices, faces) alone), with hand-worked tables for a two-triangle square, and
with the structures' own invariants (corner table: O[O[c]] = c and the vertex identities;
winged edge: every face's wings walk back to its first edge; strips and fans decode to every
triangle exactly once, correctly oriented). The memory figures are asserted exactly against the
formulas for our dtypes (float64 coordinates, int32 indices), and those formulas are checked to
give the textbook's (Botsch et al., Polygon Mesh Processing) with 32-bit floats.
"""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest

import shapekit
from shapekit import CheckError, Mesh
from shapekit import structures as st
from shapekit._checks.structures import winged_edge_differences
from shapekit.primitives import icosphere
from shapekit.reference import structures as ref

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "meshes"


# --------------------------------------------------------------------------- mesh builders
def read_off(path: Path):
    tokens = []
    for line in path.read_text().splitlines():
        tokens += line.split("#", 1)[0].split()
    assert tokens[0] == "OFF"
    n, m = int(tokens[1]), int(tokens[2])
    i = 4
    vertices = np.array(tokens[i : i + 3 * n], dtype=float).reshape(n, 3)
    i += 3 * n
    faces = []
    for _ in range(m):
        k = int(tokens[i])
        faces.append([int(t) for t in tokens[i + 1 : i + 1 + k]])
        i += 1 + k
    return vertices, faces


def read_obj(path: Path):
    vertices, faces = [], []
    for line in path.read_text(errors="replace").splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            vertices.append([float(x) for x in parts[1:4]])
        elif parts[0] == "f":
            face = [int(p.split("/")[0]) for p in parts[1:]]
            faces.append([i - 1 if i > 0 else len(vertices) + i for i in face])
    return np.array(vertices, dtype=float), faces


def build(vertices, faces) -> Mesh:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # split warnings for the non-manifold data meshes
        return Mesh(vertices, faces)


def data_mesh(name: str) -> Mesh:
    path = DATA / name
    if not path.exists():
        pytest.skip(f"{path} is not available")
    return build(*(read_off(path) if path.suffix == ".off" else read_obj(path)))


def tetrahedron() -> Mesh:
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    return Mesh(v, [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def square() -> Mesh:
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    return Mesh(v, [[0, 1, 2], [0, 2, 3]])


def grid(n: int = 5, quads: bool = False) -> Mesh:
    """An open (n x n)-cell grid in z = 0, triangles or quads, counter-clockwise from +z."""
    xs, ys = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="xy")
    v = np.c_[xs.ravel(), ys.ravel(), np.zeros(xs.size)].astype(float)
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    if quads:
        return Mesh(v, np.stack([a, b, c, d], axis=1))
    return Mesh(v, np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]))


def quad_cube() -> Mesh:
    v = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], dtype=float)
    faces = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]
    return Mesh(v, faces)


def mixed_polygons() -> Mesh:
    """A pentagon, a quad and triangles around it: faces of 3, 4 and 5 corners, with boundary."""
    ring = np.array([[np.cos(t), np.sin(t), 0] for t in np.linspace(0, 2 * np.pi, 5, endpoint=False)])
    outer = 2.5 * ring
    v = np.r_[ring, outer, [[3.0, 0.0, 0.0]]]
    faces = [[0, 1, 2, 3, 4], [0, 5, 6, 1], [1, 6, 7, 2], [2, 7, 8, 3], [3, 8, 9], [3, 9, 4], [4, 9, 5, 0], [5, 10, 6]]
    return Mesh(v, faces)


SYNTHETIC = {
    "tetrahedron": tetrahedron,
    "square": square,
    "grid": grid,
    "quad_grid": lambda: grid(4, quads=True),
    "quad_cube": quad_cube,
    "mixed_polygons": mixed_polygons,
    "icosphere": lambda: icosphere(2),
}
# Triangle meshes closed and open, genus 0 and 4, quads, mixed polygons, and meshes the
# half-edge builder has to split (pinch vertex; edges with three faces; a fan triangulation
# whose diagonal is already an edge).
DATA_MESHES = [
    "bunny.off",
    "planexy.off",
    "fertility.off",
    "camelhead.off",
    "decimated-knight.off",
    "cube.off",
    "halftunnel.off",
    "spot_control_mesh.obj",
    "suzanne.obj",
    "beast.obj",
    "cow.obj",
    "beetle.obj",
    "truck.obj",
]


@pytest.fixture(params=list(SYNTHETIC) + DATA_MESHES)
def mesh(request) -> Mesh:
    name = request.param
    return SYNTHETIC[name]() if name in SYNTHETIC else data_mesh(name)


def faces_of(mesh: Mesh):
    return mesh.face_offsets, mesh.face_indices


# ------------------------------------------------------------------ conversions vs reference
def test_triangle_soup(mesh):
    soup = st.triangle_soup(mesh)
    corners, face_of_triangle = ref.triangle_soup(mesh.vertices, faces_of(mesh))
    assert soup.corners.dtype == np.float64 and soup.corners.shape == corners.shape
    np.testing.assert_array_equal(soup.corners, corners)
    if mesh.is_triangle_mesh:
        assert soup.face_of_triangle is None
        np.testing.assert_array_equal(soup.corners, mesh.vertices[mesh.faces])
    else:
        assert soup.face_of_triangle.dtype == np.int32
        np.testing.assert_array_equal(soup.face_of_triangle, face_of_triangle)


def test_indexed_face_set(mesh):
    ifs = st.indexed_face_set(mesh)
    np.testing.assert_array_equal(ifs.vertices, mesh.vertices)
    assert not np.shares_memory(ifs.vertices, mesh.vertices)
    if mesh.is_triangle_mesh:
        assert ifs.faces.shape == (mesh.n_faces, 3) and ifs.faces.dtype == np.int32
        np.testing.assert_array_equal(ifs.faces, mesh.faces)
    else:
        assert isinstance(ifs.faces, shapekit.Csr)
    csr = ifs.face_csr()
    np.testing.assert_array_equal(csr.offsets, mesh.face_offsets)
    np.testing.assert_array_equal(csr.indices, mesh.face_indices)


def test_extended_shared_vertex(mesh):
    esv = st.extended_shared_vertex(mesh)
    neighbors = esv.neighbors
    flat = neighbors.reshape(-1) if isinstance(neighbors, np.ndarray) else neighbors.indices
    assert flat.dtype == np.int32
    np.testing.assert_array_equal(flat, ref.face_neighbors(mesh.n_vertices, faces_of(mesh)))
    if not mesh.is_triangle_mesh:
        assert neighbors.offsets is esv.faces.offsets  # shared, and counted once
    # Symmetry: g across side k of f has f across one of its sides.
    csr = st._as_csr(neighbors)
    for f in range(0, mesh.n_faces, max(1, mesh.n_faces // 200)):
        for g in csr.row(f):
            if g >= 0:
                assert f in csr.row(g)
    # The faces across the sides are exactly Mesh.face_faces (boundary sides skipped).
    ff = mesh.face_faces()
    for f in range(0, mesh.n_faces, max(1, mesh.n_faces // 200)):
        row = csr.row(f)
        assert sorted(row[row >= 0].tolist()) == sorted(ff.row(f).tolist())


def test_winged_edge_against_reference(mesh):
    we = st.winged_edge(mesh)
    assert we.edges.shape == (mesh.n_edges, 8) and we.edges.dtype == np.int32
    expected = ref.winged_edge(mesh.n_vertices, faces_of(mesh))
    assert winged_edge_differences(we, expected) == []
    # Same edges and faces as the half-edge mesh's own tables.
    np.testing.assert_array_equal(we.edges[:, :2], mesh.edges)
    np.testing.assert_array_equal(we.edges[:, 2:4], mesh.edge_faces())
    np.testing.assert_array_equal(we.column("face_right"), we.edges[:, we.FACE_RIGHT])


def test_winged_edge_face_walks(mesh):
    we = st.winged_edge(mesh)
    table = mesh.face_edges()
    sizes = mesh.face_sizes
    for f in range(0, mesh.n_faces, max(1, mesh.n_faces // 300)):
        loop = we.face_loop(f)
        # The wings lead back to the start after exactly the face's sides, in winding order.
        assert len(loop) == sizes[f]
        assert loop == table.row(f).tolist()
        e = we.edges[loop]
        assert np.all((e[:, we.FACE_LEFT] == f) | (e[:, we.FACE_RIGHT] == f))
    # Every edge's four wings are edges of the face on that side and share a vertex with it.
    for face_col, wings in (
        (we.FACE_LEFT, (we.LEFT_PREV, we.LEFT_NEXT)),
        (we.FACE_RIGHT, (we.RIGHT_PREV, we.RIGHT_NEXT)),
    ):
        present = we.edges[:, face_col] >= 0
        for col in wings:
            assert np.all((we.edges[:, col] >= 0) == present)
            w = we.edges[present, col]
            ends = we.edges[present, :2]
            shares = (we.edges[w, 0:1] == ends) | (we.edges[w, 1:2] == ends)
            assert np.all(shares.any(axis=1))
            wf = we.edges[w][:, [we.FACE_LEFT, we.FACE_RIGHT]]
            assert np.all((wf == we.edges[present, face_col][:, None]).any(axis=1))
    # vertex_edge touches its vertex; face_edge is the face's first side.
    used = np.unique(mesh.face_indices)
    ve = we.vertex_edge[used]
    assert np.all((we.edges[ve, 0] == used) | (we.edges[ve, 1] == used))
    np.testing.assert_array_equal(we.face_edge, table.indices[table.offsets[:-1]])


def test_winged_edge_hand_worked_square():
    """The Baumgart convention on two triangles (0, 1, 2), (0, 2, 3), in canonical edge numbering
    (0,1)=0 (0,2)=1 (0,3)=2 (1,2)=3 (2,3)=4; columns start, end, face_left, face_right,
    left_prev, left_next, right_prev, right_next."""
    we = st.winged_edge(square())
    edges, vertex_edge, face_edge = ref.canonical_winged_edge(we.edges, we.vertex_edge, we.face_edge)
    expected = np.array(
        [
            [0, 1, 0, -1, 1, 3, -1, -1],  # face 0 runs 0->1, after 2->0 and before 1->2
            [0, 2, 1, 0, 2, 4, 3, 0],  # face 1 runs 0->2 (3->0 before, 2->3 after); face 0 runs 2->0
            [0, 3, -1, 1, -1, -1, 4, 1],  # only face 1, running 3->0
            [1, 2, 0, -1, 0, 1, -1, -1],
            [2, 3, 1, -1, 1, 2, -1, -1],
        ]
    )
    np.testing.assert_array_equal(edges, expected)
    np.testing.assert_array_equal(face_edge, [0, 1])
    np.testing.assert_array_equal(ref.winged_edge(4, faces_of(square()))["edges"], expected)
    for v in range(4):
        assert v in edges[vertex_edge[v], :2]


def test_corner_table(mesh):
    if not mesh.is_triangle_mesh:
        with pytest.raises(ValueError, match="face"):
            st.corner_table(mesh)
        return
    ct = st.corner_table(mesh)
    V, O = ct.V, ct.O
    assert V.dtype == O.dtype == np.int32 and V.shape == O.shape == (3 * mesh.n_faces,)
    np.testing.assert_array_equal(V, mesh.face_indices)
    rV, rO = ref.corner_table(mesh.n_vertices, faces_of(mesh))
    np.testing.assert_array_equal(V, rV)
    np.testing.assert_array_equal(O, rO)
    c = np.flatnonzero(O >= 0)
    o = O[c]
    np.testing.assert_array_equal(O[o], c)  # O[O[c]] == c
    np.testing.assert_array_equal(V[ct.next(o)], V[ct.prev(c)])
    np.testing.assert_array_equal(V[ct.prev(o)], V[ct.next(c)])
    assert np.all(V[o] != V[c]) and np.all(ct.triangle(o) != ct.triangle(c))
    # One -1 per boundary edge.
    ef = mesh.edge_faces()
    assert np.count_nonzero(O < 0) == np.count_nonzero((ef < 0).any(axis=1))


def test_corner_table_hand_worked_and_errors():
    ct = st.corner_table(square())
    np.testing.assert_array_equal(ct.V, [0, 1, 2, 0, 2, 3])
    np.testing.assert_array_equal(ct.O, [-1, 5, -1, -1, -1, 1])
    np.testing.assert_array_equal(ct.next(np.arange(6)), [1, 2, 0, 4, 5, 3])
    np.testing.assert_array_equal(ct.prev(np.arange(6)), [2, 0, 1, 5, 3, 4])
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0]], dtype=float)
    mixed = Mesh(v, [[0, 1, 3], [1, 4, 5, 2], [1, 2, 3]])
    with pytest.raises(ValueError, match="face 1 has 4 corners"):
        st.corner_table(mixed)
    with pytest.raises(ValueError, match="face 1 has 4 corners"):
        ref.corner_table(mixed.n_vertices, faces_of(mixed))
    esv = st.extended_shared_vertex(square())
    np.testing.assert_array_equal(esv.neighbors, [[-1, 1, -1], [-1, -1, 0]])
    np.testing.assert_array_equal(esv.vertex_face, [0, 0, 0, 1])


def test_extended_shared_vertex_matches_the_texts_table():
    """The worked table of the course text "Geometric Models" (extended shared vertex): a
    tetrahedron, per vertex one adjacent triangle (column l), per triangle its corners (i j k)
    and neighbours n0 n1 n2, neighbour k across the side opposite corner k."""
    v = np.array([[1, 1, 1], [-1, 1, -1], [-1, -1, 1], [1, -1, 1]], dtype=float)
    faces = [[0, 1, 2], [0, 2, 3], [0, 3, 1], [3, 2, 1]]
    esv = st.extended_shared_vertex(Mesh(v, faces))
    np.testing.assert_array_equal(esv.faces, faces)
    np.testing.assert_array_equal(esv.neighbors, [[3, 1, 2], [3, 2, 0], [3, 0, 1], [0, 2, 1]])
    np.testing.assert_array_equal(esv.vertex_face, [0, 0, 0, 1])
    np.testing.assert_array_equal(
        ref.face_neighbors(4, (np.arange(0, 13, 3), np.ravel(faces))).reshape(4, 3), esv.neighbors
    )
    np.testing.assert_array_equal(ref.vertex_first_faces(4, (np.arange(0, 13, 3), np.ravel(faces))), [0, 0, 0, 1])


def test_quad_edge_against_reference(mesh):
    qe = st.quad_edge(mesh)
    E = mesh.n_edges
    assert qe.onext_table.shape == qe.data.shape == (4 * E,) and qe.onext_table.dtype == np.int32
    expected = ref.quad_edge(mesh.n_vertices, faces_of(mesh), mesh.edges)
    np.testing.assert_array_equal(qe.onext_table, expected["onext"])
    np.testing.assert_array_equal(qe.data, expected["data"])
    np.testing.assert_array_equal(qe.face_edge, expected["face_edge"])
    q = np.arange(4 * E)
    # Guibas and Stolfi's axioms: rot^4 = id, rot^2 = sym, e.rot.onext.rot.onext = e, and onext
    # keeps the origin (vertex or face).
    np.testing.assert_array_equal(qe.rot(qe.rot(qe.rot(qe.rot(q)))), q)
    np.testing.assert_array_equal(qe.rot(qe.rot(q)), qe.sym(q))
    np.testing.assert_array_equal(qe.onext(qe.rot(qe.onext(qe.rot(q)))), q)
    np.testing.assert_array_equal(qe.origin(qe.onext(q)), qe.origin(q))
    # Primal quarter-edges run as Mesh.edges; lnext keeps the left face.
    np.testing.assert_array_equal(qe.origin(4 * np.arange(E)), mesh.edges[:, 0])
    np.testing.assert_array_equal(qe.destination(4 * np.arange(E)), mesh.edges[:, 1])
    primal = q[q % 2 == 0]
    np.testing.assert_array_equal(qe.left(qe.lnext(primal)), qe.left(primal))
    # The conversion back: the faces walked by lnext are the mesh's faces, corner for corner.
    faces = qe.faces()
    np.testing.assert_array_equal(faces.offsets, mesh.face_offsets)
    np.testing.assert_array_equal(faces.indices, mesh.face_indices)
    np.testing.assert_array_equal(qe.left(qe.face_edge), np.arange(mesh.n_faces))
    has = qe.vertex_edge >= 0
    np.testing.assert_array_equal(qe.origin(qe.vertex_edge[has]), np.flatnonzero(has))
    back = qe.to_mesh()
    np.testing.assert_array_equal(back.vertices, mesh.vertices)
    np.testing.assert_array_equal(back.face_indices, mesh.face_indices)


def test_quad_edge_of_a_square_by_hand():
    """Two counter-clockwise triangles (0 1 2), (0 2 3) of the unit square: face 1 traverses the
    diagonal 0 -> 2, so it lies on that quarter-edge's left and face 0 on its right; around
    vertex 0 the edges go to 1 (0°), 2 (45°) and 3 (90°)."""
    mesh = square()
    qe = st.quad_edge(mesh)
    e = int(np.flatnonzero((np.sort(mesh.edges, axis=1) == [0, 2]).all(axis=1))[0])
    q = 4 * e if mesh.edges[e, 0] == 0 else 4 * e + 2  # the quarter-edge 0 -> 2
    assert (qe.origin(q), qe.destination(q)) == (0, 2)
    assert qe.left(q) == 1 and qe.right(q) == 0  # face 1 = (0 2 3) runs 0 -> 2
    # Around vertex 0 counter-clockwise from 0 -> 2: 0 -> 3 (through face 1), then the boundary
    # side 0 -> 1 (through the hole), then back to 0 -> 2 (through face 0).
    ring = [q]
    while len(ring) < 4 and qe.onext(ring[-1]) != q:
        ring.append(int(qe.onext(ring[-1])))
    assert [int(qe.destination(r)) for r in ring] == [2, 3, 1]
    assert qe.left(ring[1]) == -1 and qe.left(ring[2]) == 0


@pytest.mark.parametrize("n", [1, 3, 6])
def test_quad_strips_of_a_grid(n):
    mesh = grid(n, quads=True)
    with shapekit.checked():
        strips = st.quad_strips(mesh)
    # A grid row is one strip: n strips of n quads, 2 + 2/n indices per quad.
    assert strips.count == n and strips.n_quads == n * n and strips.mean_length == n
    assert strips.vertices_per_quad == pytest.approx(2 + 2 / n)
    np.testing.assert_array_equal(
        ref.canonical_polygons(strips.quads()), ref.canonical_polygons(mesh.face_indices.reshape(-1, 4))
    )
    # Neighbouring quads of a strip share a rung: the decoded quads are edge-connected.
    q = strips.quads()
    for a, b in zip(q[: n - 1], q[1:n]):
        assert {int(a[2]), int(a[3])} == {int(b[0]), int(b[1])}
    assert strips.nbytes == 24 * mesh.n_vertices + 4 * (strips.count + 1) + 4 * 2 * n * (n + 1)


def test_quad_strips_cover_closed_and_subdivided_quad_meshes():
    from shapekit import subdivision

    for mesh in (quad_cube(), subdivision.subdivide(quad_cube(), "catmull-clark", 2)):
        strips = st.quad_strips(mesh)
        np.testing.assert_array_equal(
            ref.canonical_polygons(strips.quads()), ref.canonical_polygons(mesh.face_indices.reshape(-1, 4))
        )
        assert strips.vertices_per_quad < 4 and st.memory_report(mesh)["quad_strips"] == strips.bytes_per_vertex
        assert len(strips.triangles()) == 2 * mesh.n_faces
    with pytest.raises(ValueError, match="face 0 has 3 corners"):
        st.quad_strips(square())


# ----------------------------------------------------------------------------- strips, fans
def assert_covers(triangles: np.ndarray, mesh: Mesh):
    """Decoded triangles are the mesh's (fan-triangulated) triangles, each exactly once, wound
    the same way."""
    expected = ref.fan_triangles(faces_of(mesh))
    assert len(triangles) == len(expected)
    np.testing.assert_array_equal(ref.canonical_triangles(triangles), ref.canonical_triangles(expected))


def test_triangle_strips_decode(mesh):
    strips = st.triangle_strips(mesh)
    assert strips.strips.offsets.dtype == strips.strips.indices.dtype == np.int32
    assert np.all(strips.strips.lengths >= 3)
    assert_covers(strips.triangles(), mesh)
    t = len(ref.fan_triangles(faces_of(mesh)))
    assert strips.n_triangles == t
    assert strips.vertices_per_triangle == len(strips.strips.indices) / t
    assert strips.mean_length == t / strips.count
    # A strip of L triangles sends L + 2 indices (plus one for a parity fix).
    extra = (
        strips.strips.lengths
        - 2
        - np.array([len(ref.strip_triangles(*_single(strips.strips, s))) for s in range(strips.count)])
    )
    assert set(np.unique(extra).tolist()) <= {0, 1}


def _single(csr, s):
    row = csr.row(s)
    return np.array([0, len(row)]), row


def test_triangle_fans_decode(mesh):
    fans = st.triangle_fans(mesh)
    assert fans.fans.offsets.dtype == fans.fans.indices.dtype == np.int32
    assert np.all(fans.fans.lengths >= 3)
    assert_covers(fans.triangles(), mesh)
    assert fans.vertices_per_triangle == len(fans.fans.indices) / fans.n_triangles
    # Greedy: the first fan's centre has the most triangles of any vertex.
    tris = ref.fan_triangles(faces_of(mesh))
    counts = np.bincount(tris.ravel(), minlength=mesh.n_vertices)
    centre = fans.fans.indices[0]
    assert counts[centre] == counts.max() and centre == np.argmax(counts)
    # Each fan's rim is a walk along edges of the mesh (consecutive triangles share an edge).
    edges = {tuple(sorted(e)) for e in tris[:, [0, 1]].tolist() + tris[:, [1, 2]].tolist() + tris[:, [2, 0]].tolist()}
    for s in range(min(fans.count, 200)):
        row = fans.fans.row(s).tolist()
        for r in row[1:]:
            assert tuple(sorted((row[0], r))) in edges


def test_fans_on_a_tetrahedron():
    fans = st.triangle_fans(tetrahedron())
    # Vertex 0 takes its full ring of 3 triangles (rim closes on itself); one triangle is left.
    assert fans.fans.to_lists()[0][0] == 0
    assert fans.fans.lengths.tolist() == [5, 3]
    rim = fans.fans.row(0)[1:]
    assert rim[0] == rim[-1]


def test_strips_on_a_grid_are_long():
    strips = st.triangle_strips(grid(10))
    assert strips.mean_length > 4 and strips.vertices_per_triangle < 1.6


# ------------------------------------------------------------------------- polygon tables
def test_polygon_tables(mesh):
    np.testing.assert_array_equal(st.vertex_table(mesh), mesh.vertices)
    np.testing.assert_array_equal(st.edge_table(mesh), mesh.edges)
    ft = st.face_table(mesh)
    np.testing.assert_array_equal(ft.offsets, mesh.face_offsets)
    # Face table entry k is the edge joining corner k and corner k + 1.
    e = st.edge_table(mesh)[ft.indices]
    a = mesh.face_indices
    nxt = np.arange(len(a)) + 1
    last = mesh.face_offsets[1:] - 1
    nxt[last] = mesh.face_offsets[:-1]
    assert np.all(np.sort(e, axis=1) == np.sort(np.c_[a, a[nxt]], axis=1))


# ----------------------------------------------------------------------------------- memory
def expected_bytes(V: int, E: int, F: int, position_bytes: int = 24, index_bytes: int = 4) -> dict:
    """Bytes of each structure for a triangle mesh, our layout; with position_bytes = 12 the
    textbook's 32-bit floats."""
    P, I = position_bytes, index_bytes
    H = 2 * E
    tables = P * V + 2 * I * E + I * (F + 1) + 3 * I * F
    return {
        "triangle_soup": 9 * (P // 3) * F,
        "indexed_face_set": P * V + 3 * I * F,
        "extended_shared_vertex": P * V + I * V + 6 * I * F,
        "winged_edge": P * V + I * V + I * F + 8 * I * E,
        "quad_edge": P * V + I * V + I * F + 8 * I * E,
        "corner_table": P * V + 6 * I * F,
        "vertex_table": P * V,
        "edge_table": 2 * I * E,
        "face_table": I * (F + 1) + 3 * I * F,
        "polygon_tables": tables,
        # OpenMesh: Vertex (1 handle), Edge (2 Halfedges of 4 handles), Face (1 handle), the points,
        # and the 1-byte traits data per vertex, half-edge, edge and face.
        "halfedge": I * V + 8 * I * E + I * F + P * V + (V + H + E + F),
    }


@pytest.mark.parametrize(
    "make",
    [
        tetrahedron,
        lambda: icosphere(1),
        lambda: icosphere(3),
        lambda: data_mesh("bunny.off"),
        lambda: data_mesh("decimated-knight.off"),
    ],
    ids=["tetrahedron", "icosphere1", "icosphere3", "bunny", "knight"],
)
def test_memory_per_vertex_is_exactly_the_formula(make):
    mesh = make()
    V, E, F = mesh.n_vertices, mesh.n_edges, mesh.n_faces
    assert (F, E) == (2 * V - 4, 3 * V - 6)  # closed genus 0
    report = st.memory_report(mesh)
    expected = expected_bytes(V, E, F)
    for name, nbytes in expected.items():
        assert report[name] == nbytes / V, name
    # The same per-structure figures through each result's own bytes_per_vertex.
    assert st.triangle_soup(mesh).bytes_per_vertex == expected["triangle_soup"] / V
    assert st.indexed_face_set(mesh).nbytes == expected["indexed_face_set"]
    assert st.extended_shared_vertex(mesh).nbytes == expected["extended_shared_vertex"]
    assert st.winged_edge(mesh).nbytes == expected["winged_edge"]
    assert st.quad_edge(mesh).nbytes == expected["quad_edge"]
    assert st.corner_table(mesh).nbytes == expected["corner_table"]
    # Closed forms for genus 0 (float64 coordinates, int32 indices).
    closed = {
        "triangle_soup": 144 - 288 / V,
        "indexed_face_set": 48 - 48 / V,
        "extended_shared_vertex": 76 - 96 / V,
        "corner_table": 72 - 96 / V,
        "winged_edge": 132 - 208 / V,
        "quad_edge": 132 - 208 / V,
        "halfedge": 144 - 230 / V,
        "polygon_tables": 80 - 108 / V,
    }
    for name, value in closed.items():
        assert report[name] == pytest.approx(value, rel=1e-12), name
    # Strips and fans: positions plus their CSR.
    for fn in (st.triangle_strips, st.triangle_fans):
        cover = fn(mesh)
        csr = cover._cover()
        assert report[fn.__name__] == (24 * V + 4 * len(csr.offsets) + 4 * len(csr.indices)) / V


def test_formulas_give_the_textbook_figures():
    """With 32-bit floats and F = 2V, E = 3V our formulas are the textbook's numbers."""
    V = 10**9
    textbook = expected_bytes(V, 3 * V, 2 * V, position_bytes=12)
    for name, figure in st.TEXTBOOK_BYTES_PER_VERTEX.items():
        value = textbook[name] / V
        if name == "halfedge":
            # OpenMesh's connectivity alone (without the 1-byte traits data): 12 + 4 + 8 + 96.
            value -= (V + 6 * V + 3 * V + 2 * V) / V
            assert figure[0] <= value <= figure[1] and value == pytest.approx(120)
        else:
            assert value == pytest.approx(figure, rel=1e-6), name


def test_halfedge_storage_items():
    storage = st.halfedge_storage(tetrahedron())
    assert storage["item_sizes"] == {"vertex": 4, "halfedge": 16, "edge": 32, "face": 4}
    assert storage["properties"]["vertex:v:points"] == 4 * 24
    assert storage["total_bytes"] == storage["connectivity_bytes"] + sum(storage["properties"].values())


def test_polygon_memory_report():
    mesh = quad_cube()
    report = st.memory_report(mesh)
    assert "corner_table" not in report
    V, E, F = 8, 12, 6
    assert report["indexed_face_set"] == (24 * V + 4 * (F + 1) + 16 * F) / V
    # Polygon neighbours share the faces' offsets: counted once.
    assert report["extended_shared_vertex"] == (28 * V + 4 * (F + 1) + 2 * 16 * F) / V
    assert report["triangle_soup"] == (72 * 12 + 4 * 12) / V  # 12 triangles + face_of_triangle
    assert report["winged_edge"] == (28 * V + 4 * F + 32 * E) / V


# ------------------------------------------------------------------------- dataclass basics
def test_results_are_frozen_and_not_copied():
    mesh = icosphere(1)
    ct = st.corner_table(mesh)
    with pytest.raises(dataclasses.FrozenInstanceError):
        ct.O = None
    # Arrays come from C++ buffers handed to numpy, not copies.
    for a in (
        ct.O,
        st.winged_edge(mesh).edges,
        st.triangle_soup(mesh).corners,
        st.triangle_strips(mesh).strips.indices,
    ):
        assert not a.flags.owndata and a.base is not None


def test_isolated_vertex_and_empty_mesh():
    v = np.r_[tetrahedron().vertices, [[5.0, 5.0, 5.0]]]
    mesh = Mesh(v, tetrahedron().faces)
    we = st.winged_edge(mesh)
    assert we.vertex_edge[4] == -1
    assert winged_edge_differences(we, ref.winged_edge(5, faces_of(mesh))) == []
    assert_covers(st.triangle_fans(mesh).triangles(), mesh)
    empty = Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    with shapekit.checked():
        report = st.memory_report(empty)
    assert all(np.isnan(v) for v in report.values())
    assert st.corner_table(empty).nbytes == 0 and st.triangle_strips(empty).count == 0


# ------------------------------------------------------------------------------ checked mode
class _Corrupting:
    """Stands in for the C++ submodule and spoils one result."""

    def __init__(self, real, name, spoil):
        self._real, self._name, self._spoil = real, name, spoil

    def __getattr__(self, attr):
        fn = getattr(self._real, attr)
        if attr != self._name:
            return fn
        return lambda *a: self._spoil(fn(*a))


def _swap_O(result):
    V, O = result
    O = O.copy()
    O[[1, 2]] = O[[2, 1]]
    return V, O


def _spoil_wing(result):
    edges, ve, fe = result
    edges = edges.copy()
    edges[0, 5], edges[1, 5] = edges[1, 5], edges[0, 5]
    return edges, ve, fe


def _spoil_neighbor(result):
    result = result.copy()
    result[0] = -1
    return result


def _spoil_onext(result):
    onext, data, vertex_edge, face_edge = result
    onext = onext.copy()
    onext[[0, 4]] = onext[[4, 0]]
    return onext, data, vertex_edge, face_edge


def _drop_strip(result):
    offsets, indices = result
    return offsets[:-1].copy(), indices[: offsets[-2]].copy()


@pytest.mark.parametrize(
    "name, spoil, fn",
    [
        ("corner_table", _swap_O, st.corner_table),
        ("winged_edge", _spoil_wing, st.winged_edge),
        ("face_neighbors", _spoil_neighbor, st.extended_shared_vertex),
        ("triangle_strips", _drop_strip, st.triangle_strips),
        ("triangle_fans", _drop_strip, st.triangle_fans),
        ("quad_edge", _spoil_onext, st.quad_edge),
    ],
)
def test_checked_mode_catches_a_wrong_result(monkeypatch, name, spoil, fn):
    mesh = icosphere(1)
    with shapekit.checked():
        fn(mesh)  # the real result agrees with the reference
    monkeypatch.setattr(st, "_S", _Corrupting(st._S, name, spoil))
    with shapekit.checked(False):
        fn(mesh)  # unchecked: nobody looks
    with shapekit.checked(), pytest.raises(CheckError, match="structures"):
        fn(mesh)


def test_checked_mode_on_polygons_and_splits():
    meshes = [quad_cube(), mixed_polygons(), grid(3, quads=True)]
    for name in ("spot_control_mesh.obj", "cow.obj"):
        if (DATA / name).exists():
            meshes.append(data_mesh(name))
    with shapekit.checked():
        for mesh in meshes:
            st.memory_report(mesh)


def test_conversions_run_concurrently():
    """The conversions release the GIL and only read the mesh: threads on one mesh agree."""
    from concurrent.futures import ThreadPoolExecutor

    def flat(result):
        return np.concatenate(
            [
                a.ravel().astype(np.float64)
                for a in st._arrays(tuple(getattr(result, f.name) for f in dataclasses.fields(result)))
            ]
        )

    mesh = icosphere(3)
    fns = [
        st.triangle_strips,
        st.triangle_fans,
        st.winged_edge,
        st.corner_table,
        st.extended_shared_vertex,
        st.quad_edge,
    ]
    expected = [flat(fn(mesh)) for fn in fns]
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda i: flat(fns[i % len(fns)](mesh)), range(20)))
    for i, got in enumerate(results):
        np.testing.assert_array_equal(got, expected[i % len(fns)])
