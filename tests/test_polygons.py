"""shapekit.polygons: predicates on known polygons, the text's approximation table, T-vertices and
overlapping faces against constructed cases, CGAL's self-intersection test and the brute-force reference."""

import math

import numpy as np
import pytest

import shapekit
from shapekit import polygons, primitives
from shapekit.reference import polygons as ref

SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
ARROW = np.array([[0, 0], [2, 1], [0, 2], [1, 1]], dtype=float)  # concave at (1, 1)
BOWTIE = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], dtype=float)  # edges 0 and 2 cross


def test_regular_polygons():
    for n in (3, 5, 8, 100):
        p = polygons.regular_polygon(n, radius=2.0, center=(1, -1))
        np.testing.assert_allclose(np.linalg.norm(p - [1, -1], axis=1), 2.0, rtol=1e-14)
        sides = np.linalg.norm(np.roll(p, -1, axis=0) - p, axis=1)
        np.testing.assert_allclose(sides, 4 * math.sin(math.pi / n), rtol=1e-12)
        assert polygons.signed_area(p) == pytest.approx(0.5 * n * 4 * math.sin(2 * math.pi / n), rel=1e-12)
        assert polygons.is_convex(p, strict=True) and not polygons.is_concave(p)


def test_the_texts_approximation_errors_fall_as_h_squared():
    # the text's table: a circle by 3, 6, 12, 24 edges, errors ~25%, 6.5%, 1.7%, 0.4% (of the diameter)
    errors = []
    for n, text in zip((3, 6, 12, 24), (0.25, 0.065, 0.017, 0.004)):
        p = polygons.regular_polygon(n)
        mid = 0.5 * (p + np.roll(p, -1, axis=0))  # the edge midpoints are farthest in
        errors.append((1 - np.linalg.norm(mid, axis=1).min()) / 2)
        assert errors[-1] == pytest.approx(text, abs=0.003)
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert ((ratios > 3.7) & (ratios < 4.0)).all()  # halving h divides the error by ~4


def test_simple_convex_concave():
    assert polygons.is_simple(SQUARE) and polygons.is_convex(SQUARE) and not polygons.is_concave(SQUARE)
    assert polygons.is_simple(ARROW) and not polygons.is_convex(ARROW) and polygons.is_concave(ARROW)
    assert not polygons.is_simple(BOWTIE) and not polygons.is_convex(BOWTIE) and not polygons.is_concave(BOWTIE)
    np.testing.assert_array_equal(polygons.self_intersections(BOWTIE), [[0, 2]])
    assert polygons.is_convex(SQUARE[::-1])  # either winding
    collinear = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [0, 1]], dtype=float)
    assert polygons.is_convex(collinear) and not polygons.is_convex(collinear, strict=True)
    pentagram = polygons.regular_polygon(5)[[0, 2, 4, 1, 3]]  # turns one way, crosses itself
    assert not polygons.is_simple(pentagram) and not polygons.is_convex(pentagram)
    assert len(polygons.self_intersections(pentagram)) == 5
    folded = np.array([[0, 0], [2, 0], [1, 0], [1, 1]], dtype=float)  # edge 1 runs back over edge 0
    assert [0, 1] in polygons.self_intersections(folded).tolist()
    repeated = np.array([[0, 0], [1, 0], [1, 0], [0, 1]], dtype=float)  # a zero-length edge
    assert not polygons.is_simple(repeated)
    touching = np.array([[0, 0], [4, 0], [4, 4], [2, 0.0], [0, 4]])  # corner 3 on edge 0
    assert polygons.self_intersections(touching).tolist() == [[0, 2], [0, 3]]


def test_planar_polygons_in_3d():
    square3 = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 1], [0, 1, 1]], dtype=float)  # in the plane y = z
    assert polygons.is_planar(square3) and polygons.is_convex(square3)
    np.testing.assert_allclose(polygons.normal(square3), [0, -1, 1], atol=1e-15)  # area sqrt(2)
    bent = square3 + [[0, 0, 0], [0, 0, 0], [0, 0, 0.1], [0, 0, 0]]
    assert not polygons.is_planar(bent) and not polygons.is_simple(bent)
    assert polygons.is_planar(bent, tolerance=0.05)  # within 0.025 of the mean plane
    with pytest.raises(ValueError, match="not planar"):
        polygons.self_intersections(bent)
    arrow3 = np.hstack([ARROW, np.zeros((4, 1))]) @ shapekit.transform.rotation_x(0.7)[:3, :3].T
    assert polygons.is_concave(arrow3)


def test_predicates_against_the_reference_on_random_polygons():
    rng = np.random.default_rng(5)
    for n in (3, 4, 7, 30, 200):
        for _ in range(5):
            p = rng.integers(0, 6, size=(n, 2)).astype(float)  # integer grid: many touches
            np.testing.assert_array_equal(polygons.self_intersections(p), ref.self_intersections(p))
    with shapekit.checked():
        polygons.self_intersections(rng.normal(size=(300, 2)))


def test_bad_polygons():
    with pytest.raises(ValueError, match="at least 3 corners"):
        polygons.is_simple(SQUARE[:2])
    with pytest.raises(ValueError, match="corner 1 is not finite"):
        polygons.is_convex([[0, 0], [np.nan, 1], [1, 1]])
    with pytest.raises(ValueError, match="integer n >= 3"):
        polygons.regular_polygon(2)


# ------------------------------------------------------------------ geometric manifold checks
T_FACES = [[0, 1, 4], [0, 4, 3], [4, 2, 3], [1, 5, 6, 2]]


def t_junction():
    """Two unit squares on the left of one 1 x 2 rectangle: vertex 4 at (1, 1) lies inside the
    rectangle's left edge."""
    points = np.array([[0, 0, 0], [1, 0, 0], [1, 2, 0], [0, 2, 0], [1, 1, 0], [2, 0, 0], [2, 2, 0]], dtype=float)
    return shapekit.Mesh(points, T_FACES)


def test_t_vertices():
    mesh = t_junction()
    np.testing.assert_array_equal(polygons.t_vertices(mesh), [[4, 1, 2]])
    assert len(polygons.t_vertices(primitives.icosphere(3))) == 0
    assert len(polygons.t_vertices(primitives.box(resolution=4))) == 0
    # fixed by splitting the long edge at the vertex
    fixed = shapekit.Mesh(mesh.vertices, [[0, 1, 4], [0, 4, 3], [4, 2, 3], [1, 5, 6, 2, 4]])
    assert len(polygons.t_vertices(fixed)) == 0
    # a vertex near, not on, the edge is found within a tolerance only
    moved = mesh.vertices.copy()
    moved[4, 0] += 1e-4
    near = shapekit.Mesh(moved, T_FACES)
    assert len(polygons.t_vertices(near)) == 0 and len(polygons.t_vertices(near, 1e-3)) == 1
    np.testing.assert_array_equal(
        polygons.t_vertices(near, 1e-3), ref.t_vertices(near.vertices, shapekit.graph.edges(near), 1e-3)
    )


def test_overlapping_faces():
    square = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    shifted = [[0.5, 0.5, 0], [1.5, 0.5, 0], [1.5, 1.5, 0], [0.5, 1.5, 0]]
    beside = [[1, 0, 0], [2, 0, 0], [2, 1, 0], [1, 1, 0]]
    mesh = shapekit.Mesh(np.array(square + shifted + beside, dtype=float), [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9, 10, 11]])
    np.testing.assert_array_equal(polygons.overlapping_faces(mesh), [[0, 1], [1, 2]])
    lifted = shapekit.Mesh(mesh.vertices + np.repeat([[0, 0, 0], [0, 0, 0.01], [0, 0, 0]], 4, axis=0), mesh.faces)
    np.testing.assert_array_equal(polygons.overlapping_faces(lifted), np.zeros((0, 2)))  # parallel planes
    np.testing.assert_array_equal(polygons.overlapping_faces(lifted, 0.02), [[0, 1], [1, 2]])
    assert len(polygons.overlapping_faces(primitives.icosphere(3))) == 0
    assert len(polygons.overlapping_faces(primitives.box(resolution=3))) == 0


def test_a_face_folded_onto_its_neighbour_overlaps_as_cgal_finds():
    csg = pytest.importorskip("shapekit.csg")
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.8, 0.6, 0]], dtype=float)
    folded = shapekit.Mesh(points, [[0, 1, 2], [1, 0, 3]])  # both on the same side of edge 0-1
    mirrored = points.copy()
    mirrored[3, 1] = -0.6  # across edge 0-1: side by side
    flat = shapekit.Mesh(mirrored, [[0, 1, 2], [1, 0, 3]])
    np.testing.assert_array_equal(polygons.overlapping_faces(folded), [[0, 1]])
    assert len(polygons.overlapping_faces(flat)) == 0
    np.testing.assert_array_equal(csg.self_intersections(folded), [[0, 1]])
    assert len(csg.self_intersections(flat)) == 0


def test_overlaps_on_a_doubled_mesh_equal_the_reference_and_cgal():
    csg = pytest.importorskip("shapekit.csg")
    sphere = primitives.icosphere(1)
    rotated = sphere.vertices @ shapekit.transform.rotation_z(0.05)[:3, :3].T
    both = shapekit.concatenate([sphere, shapekit.Mesh(rotated, sphere.faces)])
    ours = polygons.overlapping_faces(both, 1e-6)
    assert len(ours) == 0  # rotated: crossing, not coplanar
    doubled = shapekit.concatenate([sphere, sphere])  # every face twice
    ours = polygons.overlapping_faces(doubled)
    np.testing.assert_array_equal(ours, np.stack([np.arange(80), np.arange(80) + 80], 1))
    np.testing.assert_array_equal(
        ours, ref.overlapping_faces(doubled.vertices, doubled.face_offsets, doubled.face_indices, 1e-9 * 2)
    )
    cgal = {tuple(r) for r in csg.self_intersections(doubled).tolist()}
    assert {tuple(r) for r in ours.tolist()} <= cgal  # coplanar overlaps are self-intersections


def test_manifold_check_report():
    assert polygons.manifold_check(primitives.icosphere(2))
    report = polygons.manifold_check(t_junction())
    assert not report and report.t_vertices.tolist() == [[4, 1, 2]] and len(report.overlapping_faces) == 0
    with shapekit.checked():
        polygons.manifold_check(t_junction())
        polygons.overlapping_faces(shapekit.concatenate([primitives.icosphere(1)] * 2))


def test_one_huge_face_among_tiny_ones_is_still_checked():
    tiny = primitives.icosphere(3, radius=1e-3)
    big = shapekit.Mesh(np.array([[-1e3, -1e3, 0], [1e3, -1e3, 0], [0, 1e3, 0]]), [[0, 1, 2]])
    cover = shapekit.Mesh(np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]]) * 1e-4, [[0, 1, 2]])  # inside the big one
    mesh = shapekit.concatenate([tiny, big, cover])
    np.testing.assert_array_equal(polygons.overlapping_faces(mesh, 1e-9), [[tiny.n_faces, tiny.n_faces + 1]])
