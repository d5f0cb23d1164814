"""shapekit.graph: meshes as graphs vs the text's counts, scipy and networkx as peers, and the numpy reference."""

import math

import numpy as np
import pytest

import shapekit
from shapekit import graph, primitives
from shapekit.reference import graph as ref

csgraph = pytest.importorskip("scipy.sparse.csgraph")
from scipy.sparse import coo_matrix  # noqa: E402


def grid(rows, cols):
    """A (rows x cols)-vertex planar quad grid of unit squares in z = 0."""
    y, x = np.mgrid[0:rows, 0:cols]
    points = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1).astype(float)
    i = (np.arange(rows - 1)[:, None] * cols + np.arange(cols - 1)[None, :]).ravel()
    return shapekit.Mesh(points, np.stack([i, i + 1, i + cols + 1, i + cols], 1))


def scipy_distances(mesh, source, hops=False):
    e = graph.edges(mesh).astype(np.int64)
    w = np.ones(len(e)) if hops else np.linalg.norm(mesh.vertices[e[:, 0]] - mesh.vertices[e[:, 1]], axis=1)
    n = mesh.n_vertices
    matrix = coo_matrix((w, (e[:, 0], e[:, 1])), shape=(n, n)).tocsr()
    return csgraph.dijkstra(matrix, directed=False, indices=source)


def test_edges_match_the_topology_count_and_reference():
    for mesh in (primitives.icosphere(2), primitives.box(resolution=3), grid(4, 5), primitives.torus(resolution=12)):
        e = graph.edges(mesh)
        assert len(e) == mesh.topology().n_edges and (e[:, 0] < e[:, 1]).all()
        np.testing.assert_array_equal(e, ref.mesh_edges(mesh.face_offsets, mesh.face_indices))


def test_shortest_path_on_a_grid_is_the_manhattan_distance():
    mesh = grid(6, 9)
    path = graph.shortest_path(mesh, 0, 6 * 9 - 1)
    assert path.length == pytest.approx(8 + 5) and path.n_edges == 13
    assert path.vertices[0] == 0 and path.vertices[-1] == 53
    steps = np.abs(np.diff(mesh.vertices[path.vertices], axis=0)).sum(axis=1)
    np.testing.assert_allclose(steps, 1.0)  # every step is one grid edge
    e = set(map(tuple, graph.edges(mesh).tolist()))
    assert all((min(a, b), max(a, b)) in e for a, b in zip(path.vertices[:-1], path.vertices[1:]))
    assert graph.shortest_path(mesh, 7, 7).vertices.tolist() == [7] and graph.shortest_path(mesh, 7, 7).length == 0


def test_distances_equal_scipy_dijkstra_and_the_reference():
    mesh = primitives.icosphere(3)
    for hops in (False, True):
        got = graph.distances(mesh, 5, weight="hops" if hops else "length")
        np.testing.assert_allclose(got, scipy_distances(mesh, 5, hops), rtol=1e-12)
        np.testing.assert_allclose(
            got, ref.dijkstra(None if hops else mesh.vertices, mesh.n_vertices, graph.edges(mesh), [5])[0], rtol=1e-12
        )
    # edge paths on a sphere are longer than the great circle, and not by much at this resolution
    antipode = int(np.argmin(mesh.vertices @ mesh.vertices[5]))
    path = graph.shortest_path(mesh, 5, antipode)
    assert math.pi < path.length < 1.15 * math.pi
    assert path.length == pytest.approx(graph.distances(mesh, 5)[antipode], rel=1e-12)
    several = graph.distances(mesh, [0, 5])
    np.testing.assert_allclose(several, np.minimum(scipy_distances(mesh, 0), scipy_distances(mesh, 5)), rtol=1e-12)


def test_unreachable_vertices_and_components():
    two = shapekit.concatenate([primitives.icosphere(1), primitives.icosphere(1, center=(3, 0, 0))])
    labels = graph.components(two)
    np.testing.assert_array_equal(labels, np.repeat([0, 1], 42))
    np.testing.assert_array_equal(labels, ref.components(two.n_vertices, graph.edges(two)))
    path = graph.shortest_path(two, 0, 50)
    assert path.length == math.inf and len(path.vertices) == 0
    assert np.isinf(graph.distances(two, 0)[42:]).all()


# ------------------------------------------------------------------------------- planarity
def test_planarity_by_euler_with_the_outer_face_counted():
    square = grid(5, 5)  # a disk: V - E + F + 1 = 2
    report = graph.planarity(square)
    assert report.planar and report.euler.tolist() == [2] and report.n_outer_faces.tolist() == [1]
    assert (report.n_vertices[0], report.n_edges[0], report.n_faces[0]) == (25, 40, 16)
    assert graph.is_planar(primitives.icosphere(2)) and graph.is_planar(primitives.box())  # convex polyhedra
    assert graph.is_planar(primitives.cylinder())
    torus = graph.planarity(primitives.torus(resolution=16))
    assert not torus.planar and torus.euler.tolist() == [0]
    annulus = primitives.cylinder(resolution=12)  # an open tube: two boundary loops
    tube = shapekit.Mesh(annulus.vertices, annulus.faces[np.abs(annulus.face_normals()[:, 2]) < 0.5])
    assert graph.planarity(tube).n_outer_faces.tolist() == [2] and graph.is_planar(tube)


def test_planarity_agrees_with_networkx():
    nx = pytest.importorskip("networkx")
    for mesh, planar in (
        (primitives.icosphere(1), True),
        (grid(4, 4), True),
        (primitives.box(resolution=2), True),
        (primitives.torus(resolution=12), False),
    ):
        g = nx.Graph(graph.edges(mesh).tolist())
        assert nx.check_planarity(g)[0] == planar == graph.is_planar(mesh)
        # E <= 3V - 6 is necessary for planarity; a triangulated torus has E = 3V and fails it too
        assert graph.planarity(mesh).edge_bound.all() == planar


def test_planarity_per_component_and_refusal():
    both = shapekit.concatenate([primitives.icosphere(1), primitives.torus(resolution=12)])
    report = graph.planarity(both)
    assert report.n_components == 2 and report.euler.tolist() == [2, 0] and not report.planar
    book = shapekit.Mesh(
        np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1.0]]), [[0, 1, 2], [1, 0, 3], [0, 1, 4]]
    )
    with pytest.raises(ValueError, match="non-manifold edges"):
        graph.planarity(book)


# --------------------------------------------------------------------------- count relations
def text_sphere():
    """The text's genus-0 example: a latitude-longitude sphere with V = 3890, E = 11664, F = 7776."""
    theta = np.linspace(0, math.pi, 56)
    r = np.sin(theta)
    r[[0, -1]] = 0  # the poles exactly on the axis
    return primitives.revolve(np.stack([r, np.cos(theta)], 1), resolution=72)


def test_count_report_reproduces_the_texts_example():
    report = graph.count_report(text_sphere())
    assert (report.n_vertices, report.n_edges, report.n_faces) == (3890, 11664, 7776)
    assert report.euler_characteristic == 2 and report.face_size == 3
    for name, left, right in report.relations[:4]:  # exact on a closed triangle mesh
        assert left == right, name
    assert report.edges_per_vertex == pytest.approx(3, abs=0.01) and report.faces_per_vertex == pytest.approx(
        2, abs=0.01
    )
    assert 5.99 < report.mean_valence < 6 and report.mean_valence == pytest.approx(6 - 12 / 3890)
    assert report.mean_valence == pytest.approx(text_sphere().valence().mean(), rel=1e-12)
    assert "3F = 2E" in str(report)


def test_count_report_quads_and_open_meshes():
    quads = shapekit.Mesh(
        np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float),
        [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]],
    )
    cube = graph.count_report(shapekit.subdivide(quads, "catmull-clark", 2))
    assert cube.face_size == 4 and cube.mean_valence < 4
    assert all(left == right for _, left, right in cube.relations[:4])
    torus = graph.count_report(primitives.torus(resolution=24))
    assert torus.euler_characteristic == 0 and torus.mean_valence == pytest.approx(6)  # chi = 0: exactly 6
    open_grid = graph.count_report(grid(5, 5))
    assert open_grid.relations[0][1] < open_grid.relations[0][2]  # boundary edges lie on one face


def test_bad_input():
    mesh = grid(3, 3)
    with pytest.raises(ValueError, match=r"target must be a vertex index in \[0, 9\)"):
        graph.shortest_path(mesh, 0, 9)
    with pytest.raises(ValueError, match="weight"):
        graph.distances(mesh, 0, weight="euclid")
    with pytest.raises(ValueError, match="source"):
        graph.distances(mesh, [0, -1])


def test_checked_mode_runs_the_references():
    mesh = primitives.icosphere(2)
    with shapekit.checked():
        graph.edges(mesh)
        graph.shortest_path(mesh, 0, 100)
        graph.distances(mesh, [1, 2], weight="hops")
        graph.components(mesh)
