"""Tests for shapekit.repair against the numpy references (shapekit.reference.repair), the
README properties of the shared meshes, trimesh, and synthetic cases.

Shared meshes are read with the reference readers (shapekit.reference.io.read_mesh), which keep
the file's own vertex indices: the README's counts are on those.
"""

from __future__ import annotations

import time
import warnings

import numpy as np
import pytest

import shapekit
from conftest import grid, shared_files, shared_path
from shapekit import Mesh, repair
from shapekit.reference import repair as ref
from shapekit.reference.io import read_mesh
from shapekit.reference.topology import count_inconsistent_edges
from shapekit.reference.topology import topology as reference_topology


def make_mesh(vertices, faces, **kwargs) -> Mesh:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # splits of non-manifold input are expected here
        return Mesh(vertices, faces, **kwargs)


def load(*parts, **kwargs) -> Mesh:
    data = read_mesh(shared_path(*parts))
    attributes = {k: v for k, v in data.items() if k not in ("vertices", "offsets", "indices")}
    return make_mesh(data["vertices"], (data["offsets"], data["indices"]), attributes=attributes, **kwargs)


def quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*args, **kwargs)


def stored(mesh: Mesh):
    offsets, indices = mesh.stored_faces()
    return mesh.vertices[: mesh.n_stored_vertices], (offsets, indices)


def topo(mesh: Mesh):
    points, faces = stored(mesh)
    return reference_topology(points, faces)


def faces_list(mesh: Mesh):
    return mesh.stored_faces().to_lists()


def nonmanifold_edge_count(mesh: Mesh) -> int:
    return len(topo(mesh).nonmanifold_edges)


def signed_volume(mesh: Mesh) -> float:
    points, faces = stored(mesh)
    return float(ref.component_volumes(points, faces, np.zeros(mesh.n_faces, dtype=np.int64), 1)[0])


def cube(size=1.0):
    vertices = (
        np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float) * size
    )
    faces = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]])
    return vertices, faces


def mobius(n=12, width=0.3):
    """A Möbius strip of n quads: 2n vertices, the last quad joins the ends with a half twist."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    rows = []
    for s in (-width, width):
        half = t / 2
        rows.append(
            np.stack([(1 + s * np.cos(half)) * np.cos(t), (1 + s * np.cos(half)) * np.sin(t), s * np.sin(half)], axis=1)
        )
    vertices = np.concatenate(rows)  # i: inner row, n + i: outer row
    faces = [[i, i + 1, n + i + 1, n + i] for i in range(n - 1)]
    faces.append([n - 1, n, 0, 2 * n - 1])  # the twist: the inner row continues as the outer one
    return vertices, faces


# ------------------------------------------------------------------------------ orientation


def test_two_triangles_wound_against_each_other():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float)
    mesh = make_mesh(vertices, [[0, 1, 2], [1, 2, 3]])  # both run 1 -> 2
    new, report = repair.orient_consistently(mesh)
    assert faces_list(new) == [[0, 1, 2], [1, 3, 2]]
    assert report.flipped_faces.tolist() == [1]
    assert report.n_components == 1 and report.n_nonorientable == 0 and len(report.inconsistent_edges) == 0
    assert not new.split  # now a proper half-edge mesh
    assert "flipped 1 of 2 faces" in str(report)
    with pytest.raises(ValueError):
        report.flipped_faces[0] = 5  # read-only


def test_orientation_keeps_lowest_face_and_is_noop_when_consistent(cube_quads):
    vertices, faces = cube_quads
    mesh = make_mesh(vertices, faces)
    new, report = repair.orient_consistently(mesh)
    assert report.n_flipped == 0 and faces_list(new) == faces.tolist()


def test_cube_with_half_its_faces_flipped():
    vertices, faces = cube(2.0)
    flipped = faces.copy()
    for f in (0, 2, 4):
        flipped[f] = np.r_[flipped[f][:1], flipped[f][:0:-1]]
    mesh = make_mesh(vertices, flipped)
    assert count_inconsistent_edges((np.arange(7) * 4, flipped.ravel()), 8) > 0
    new, report = repair.orient_consistently(mesh)
    # face 0 keeps its (inward) winding, so the others follow it inward
    assert report.flipped_faces.tolist() == [1, 3, 5]
    assert count_inconsistent_edges(new.stored_faces(), 8) == 0
    assert signed_volume(new) == pytest.approx(-8.0)
    out, outward = repair.orient_outward(mesh)
    assert outward.flipped_faces.tolist() == [0, 2, 4]
    assert faces_list(out) == faces.tolist()
    assert outward.component_volumes.tolist() == pytest.approx([8.0])
    assert outward.closed_components.tolist() == [True] and outward.reversed_components.tolist() == [0]
    assert signed_volume(out) == pytest.approx(8.0)


def test_mobius_strip_is_reported_nonorientable():
    vertices, faces = mobius()
    mesh = make_mesh(vertices, faces)
    new, report = quiet(repair.orient_consistently, mesh)
    assert report.n_components == 1
    assert report.nonorientable_components.tolist() == [0]
    assert len(report.inconsistent_edges) >= 1
    assert ref.count_same_direction_edges(new.stored_faces(), len(vertices)) == len(report.inconsistent_edges)
    assert "not orientable" in str(report)
    _, outward = quiet(repair.orient_outward, mesh)
    assert outward.closed_components.tolist() == [False] and outward.n_reversed == 0


def test_orientation_components_and_nonmanifold_edges():
    # Three triangles on one edge (0, 1), plus a separate triangle wound as it likes.
    vertices = np.array(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [5, 5, 5], [6, 5, 5], [5, 6, 5]], float
    )
    faces = [[0, 1, 2], [0, 1, 3], [0, 1, 4], [5, 6, 7]]
    mesh = make_mesh(vertices, faces)
    _new, report = quiet(repair.orient_consistently, mesh)
    # the three-face edge joins nothing: four singleton components, nothing to flip
    assert report.face_component.tolist() == [0, 1, 2, 3]
    assert report.n_flipped == 0


def random_soup_of_flips(vertices, faces, seed=1):
    rng = np.random.default_rng(seed)
    flip = rng.random(len(faces)) < 0.4
    faces = np.array(faces)
    out = faces.copy()
    out[flip] = np.concatenate([faces[flip][:, :1], faces[flip][:, :0:-1]], axis=1)
    return out, flip


def test_orient_matches_reference_on_a_flipped_grid():
    vertices, faces = grid(6, 5)
    scrambled, _ = random_soup_of_flips(vertices, faces)
    mesh = make_mesh(vertices, scrambled)
    with shapekit.checked():
        new, report = quiet(repair.orient_consistently, mesh)
    expected = ref.orient_consistently((np.arange(len(faces) + 1) * 3, scrambled.ravel()), len(vertices))
    assert np.array_equal(np.flatnonzero(expected["flip"]), report.flipped_faces)
    assert count_inconsistent_edges(new.stored_faces(), len(vertices)) == 0
    assert not new.split


def test_cube_minimal_ply_is_turned_outward():
    mesh = load("meshes", "cube-minimal.ply")
    assert signed_volume(mesh) == pytest.approx(-8.0)
    with shapekit.checked():
        new, report = repair.orient_outward(mesh)
    assert signed_volume(new) == pytest.approx(8.0)
    assert report.n_flipped == 6 and report.reversed_components.tolist() == [0]
    assert report.component_volumes.tolist() == pytest.approx([8.0])
    assert topo(new).signed_volume == pytest.approx(8.0)


@pytest.mark.parametrize("name", ["bunny.off", "fertility.off", "camelhead.off", "decimated-knight.off"])
def test_orient_against_trimesh_fix_winding(name):
    trimesh = pytest.importorskip("trimesh")
    mesh = load("meshes", name)
    points, (_offsets, indices) = stored(mesh)
    tris = indices.reshape(-1, 3)
    scrambled, _ = random_soup_of_flips(points, tris, seed=7)
    broken = make_mesh(points, scrambled)
    with shapekit.checked():
        ours, report = quiet(repair.orient_outward, broken)
    assert count_inconsistent_edges(ours.stored_faces(), len(points)) == 0
    tm = trimesh.Trimesh(points, scrambled, process=False)
    trimesh.repair.fix_winding(tm)
    trimesh.repair.fix_normals(tm)  # closed meshes outward, as ours
    theirs = np.asarray(tm.faces)
    ours_tris = ours.stored_faces().indices.reshape(-1, 3)
    # the same winding per face: equal up to a rotation of the corners
    rotations = [np.roll(theirs, r, axis=1) for r in range(3)]
    same = np.any([np.all(ours_tris == rot, axis=1) for rot in rotations], axis=0)
    if topo(mesh).is_closed:
        assert same.all()
        assert report.component_volumes[0] > 0
    else:  # an open mesh's global winding is a choice: ours follows face 0
        assert same.all() or (~same).all()
        assert (ours_tris[0] == scrambled[0]).all()


@pytest.mark.parametrize("name,expected_before", [("truck.obj", 64), ("beetle.obj", 0)])
def test_orient_real_meshes(name, expected_before):
    mesh = load("meshes", name)
    points, faces = stored(mesh)
    assert count_inconsistent_edges(faces, len(points)) == expected_before
    with shapekit.checked():
        new, report = quiet(repair.orient_consistently, mesh)
    after = count_inconsistent_edges(new.stored_faces(), len(points))
    assert after == len(report.inconsistent_edges)
    if report.n_nonorientable == 0:
        assert after == 0
    with shapekit.checked():
        quiet(repair.orient_outward, mesh)


# ------------------------------------------------------------------------------ welding


def test_weld_exact_synthetic_and_attributes():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [-0.0, 0, 0], [9, 9, 9]])
    colors = np.arange(24, dtype=np.uint8).reshape(8, 3)
    mesh = make_mesh(
        vertices, [[0, 1, 2], [3, 4, 5]], attributes={"vertex_colors": colors, "corner_texcoords": np.arange(6)}
    )
    with shapekit.checked():
        new, report = repair.weld_vertices(mesh)
    assert report.vertex_map.tolist() == [0, 1, 2, 1, 3, 2, 0, 4]
    assert report.source_vertex.tolist() == [0, 1, 2, 4, 7]
    assert report.n_merged == 3 and report.n_degenerate == 0
    assert faces_list(new) == [[0, 1, 2], [1, 3, 2]]
    assert np.array_equal(new.attributes["vertex_colors"], colors[[0, 1, 2, 4, 7]])
    assert np.array_equal(new.attributes["corner_texcoords"], np.arange(6))  # corners unchanged
    assert report.dropped_attributes == ()
    assert "8 -> 5 vertices (3 merged)" in str(report)


def test_weld_single_linkage_chain_and_degenerate_faces():
    vertices = np.array([[0, 0, 0], [0.6, 0, 0], [1.2, 0, 0], [0, 1, 0], [5, 0, 0], [5, 1, 0], [5, 0.5, 0.5]])
    faces = [[0, 1, 3], [1, 2, 3], [4, 5, 6], [0, 2, 3]]
    mesh = make_mesh(vertices, faces)
    with shapekit.checked():
        new, report = quiet(repair.weld_vertices, mesh, 0.7)
    # 0-1 and 1-2 are within 0.7, 0-2 is not: single linkage still joins all three
    assert report.vertex_map.tolist() == [0, 0, 0, 1, 2, 3, 4]
    assert report.degenerate_faces.tolist() == [0, 1, 3]
    assert new.n_faces == 4  # kept
    with shapekit.checked():
        new2, report2 = quiet(repair.weld_vertices, mesh, 0.7, remove_degenerate=True)
    assert report2.removed_faces.tolist() == [0, 1, 3] and report2.face_map.tolist() == [2]
    assert faces_list(new2) == [[2, 3, 4]]
    with pytest.raises(ValueError):
        repair.weld_vertices(mesh, -1.0)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("tolerance", [0.0, 1e-3, 0.02, 0.3])
def test_weld_matches_reference_random(seed, tolerance):
    rng = np.random.default_rng(seed)
    centers = rng.random((60, 3))
    vertices = np.concatenate(
        [
            centers,
            centers[rng.integers(0, 60, 90)] + rng.normal(scale=0.01, size=(90, 3)),
            centers[rng.integers(0, 60, 30)],
        ]
    )  # exact duplicates too
    faces = rng.integers(0, len(vertices), size=(80, 3))
    faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])]
    mesh = make_mesh(vertices, faces)
    with shapekit.checked():  # checked mode compares with the cKDTree / np.unique reference
        _, report = quiet(repair.weld_vertices, mesh, tolerance)
    expected = ref.weld_vertices(vertices, (np.arange(len(faces) + 1) * 3, faces.ravel()), tolerance)
    assert np.array_equal(report.vertex_map, expected["vertex_map"])
    assert np.array_equal(report.degenerate_faces, expected["degenerate_faces"])


def test_weld_far_from_origin_and_huge_tolerance():
    rng = np.random.default_rng(3)
    vertices = 1e12 + rng.random((200, 3)) * 1e3
    faces = np.arange(198).reshape(-1, 3)
    mesh = make_mesh(vertices, faces)
    for tol in (1e-9, 50.0, 1e6):
        with shapekit.checked():
            _, report = quiet(repair.weld_vertices, mesh, tol)
    assert report.n_vertices_after == 1  # everything within 1e6


def test_teapot_weld():
    mesh = load("meshes", "teapot.obj")
    with shapekit.checked():
        new, report = quiet(repair.weld_vertices, mesh)
    assert report.n_merged == 403
    assert report.n_degenerate == 0
    t = topo(new)
    assert (t.n_components, t.n_boundary_loops, len(t.nonmanifold_vertices)) == (3, 6, 1)


def test_teapot_weld_raise_on_nonmanifold():
    mesh = load("meshes", "teapot.obj")
    with pytest.raises(shapekit.NonManifoldError):  # the remaining pinch vertex
        repair.weld_vertices(mesh, on_nonmanifold="raise")


def test_suzanne_weld():
    mesh = load("meshes", "suzanne.obj")
    with shapekit.checked():
        new, report = quiet(repair.weld_vertices, mesh)
    assert report.n_merged == 2
    assert new.n_stored_vertices == 505


def test_cube1_binary_stl_soup_welds_to_the_off_mesh():
    mesh = load("meshes", "cube1Binary.stl")
    assert mesh.n_stored_vertices == 45144
    with shapekit.checked():
        new, report = repair.weld_vertices(mesh)
    assert new.n_stored_vertices == 7526 and report.n_merged == 45144 - 7526
    assert not new.split
    assert np.array_equal(new.attributes["facet_normals"], mesh.attributes["facet_normals"])
    off = read_mesh(shared_path("meshes", "cube1.off"))
    t = topo(new)
    assert t.is_closed and t.genus == 0 and t.n_faces == len(off["offsets"]) - 1
    trimesh = pytest.importorskip("trimesh")
    points, (_offsets, indices) = stored(mesh)
    tm = trimesh.Trimesh(points, indices.reshape(-1, 3), process=False)
    tm.merge_vertices(merge_tex=True, merge_norm=True)
    assert len(tm.vertices) == 7526


# ------------------------------------------------------------------------------ unreferenced vertices


def test_remove_unreferenced_synthetic():
    vertices = np.arange(18, dtype=float).reshape(6, 3)
    normals = np.eye(3)[[0, 1, 2, 0, 1, 2]]
    mesh = make_mesh(vertices, [[1, 3, 4], [4, 3, 5]], attributes={"vertex_normals": normals})
    with shapekit.checked():
        new, report = repair.remove_unreferenced_vertices(mesh)
    assert report.removed_vertices.tolist() == [0, 2]
    assert report.vertex_map.tolist() == [-1, 0, -1, 1, 2, 3]
    assert faces_list(new) == [[0, 1, 2], [2, 1, 3]]
    assert np.array_equal(new.vertices, vertices[[1, 3, 4, 5]])
    assert np.array_equal(new.attributes["vertex_normals"], normals[[1, 3, 4, 5]])


def test_stanford_bunny_unreferenced():
    mesh = load("meshes", "stanford-bunny.obj")
    with shapekit.checked():
        new, report = repair.remove_unreferenced_vertices(mesh)
    assert report.n_removed == 1113
    assert new.n_stored_vertices == 35947 - 1113
    assert topo(new).n_unreferenced_vertices == 0
    assert topo(new).euler_characteristic == topo(mesh).euler_characteristic


# ------------------------------------------------------------------------------ degenerate faces


def test_remove_degenerate_faces_synthetic():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [0.5, 0, 0]], float)
    faces = [
        [0, 1, 2, 3],  # fine
        [0, 1, 1, 2],  # consecutive repeat -> repaired to [0, 1, 2]
        [0, 1, 0],  # < 3 distinct -> removed
        [0, 5, 1],  # collinear: zero area -> removed
        [2, 3, 0, 2],  # last == first: repaired to [2, 3, 0]
        [0, 1, 0, 1],  # 2 distinct -> removed
        [1, 4, 2],
    ]  # area 0.5
    mesh = make_mesh(vertices, faces, attributes={"corner_texcoords": np.arange(22)})
    with shapekit.checked():
        new, report = quiet(repair.remove_degenerate_faces, mesh)
    assert report.removed_faces.tolist() == [2, 3, 5]
    assert report.repaired_faces.tolist() == [1, 4]
    assert report.face_map.tolist() == [0, 1, 4, 6]
    assert faces_list(new) == [[0, 1, 2, 3], [0, 1, 2], [2, 3, 0], [1, 4, 2]]
    assert report.dropped_attributes == ("corner_texcoords",)
    with shapekit.checked():
        _, strict = quiet(repair.remove_degenerate_faces, mesh, 0.5)
    assert strict.removed_faces.tolist() == [1, 2, 3, 4, 5, 6]


def test_catmark_nonman_edges_degenerate_quads():
    mesh = load("osd-shapes", "catmark_nonman_edges.obj")
    _points, (offsets, indices) = stored(mesh)
    repeats = np.flatnonzero(ref.distinct_vertex_counts((offsets, indices)) < np.diff(offsets))
    assert len(repeats) == 14  # the README's faces with repeated vertex indices
    with shapekit.checked():
        new, report = quiet(repair.remove_degenerate_faces, mesh)
    # [a, a, b, b], [a, a, a, b], [a, a, a, a] and the zero-area [a, b, a, c] go; [a, b, c, c] become triangles
    assert report.removed_faces.tolist() == [40, 49, 58, 67]
    assert sorted(report.removed_faces.tolist() + report.repaired_faces.tolist()) == repeats.tolist()
    assert np.all(new.face_sizes[np.isin(report.face_map, report.repaired_faces)] == 3)
    assert np.all(ref.distinct_vertex_counts(new.stored_faces()) == new.face_sizes)
    assert topo(mesh).nonmanifold_vertices.tolist() == [109] and len(topo(new).nonmanifold_vertices) == 0
    assert set(report.dropped_attributes) == {"corner_texcoords", "tags"}  # face numbers changed
    _, oriented = quiet(repair.orient_consistently, mesh)
    assert "tags" not in oriented.dropped_attributes


# ------------------------------------------------------------------------------ triangulation

L_HEXAGON = np.array([[2, 1, 0], [1, 1, 0], [1, 2, 0], [0, 2, 0], [0, 0, 0], [2, 0, 0]], float)


def triangle_normals(mesh: Mesh) -> np.ndarray:
    points, faces = stored(mesh)
    return ref.area_vectors(points, faces)


def test_ear_clipping_l_shaped_hexagon():
    mesh = make_mesh(L_HEXAGON, [list(range(6))])
    with shapekit.checked():
        new, report = repair.triangulate(mesh, "ear")
    assert new.n_faces == 4 and report.face_map.tolist() == [0, 0, 0, 0]
    assert len(report.fallback_faces) == 0 and report.n_triangulated == 1
    areas = triangle_normals(new)
    assert np.all(areas[:, 2] > 0)  # every triangle wound like the polygon (+z)
    assert areas[:, 2].sum() / 2 == pytest.approx(3.0)
    # the fan from corner 0 (the corner next to the reflex one) folds over
    fan, _ = repair.triangulate(mesh, "fan")
    fan_areas = triangle_normals(fan)
    assert np.any(fan_areas[:, 2] < 0) and fan_areas[:, 2].sum() / 2 == pytest.approx(3.0)
    assert faces_list(fan) == [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]]


def test_ear_clipping_tilted_nonconvex_polygons():
    rng = np.random.default_rng(11)
    # a star polygon (10 corners alternating radius) and the L, rotated into a random plane
    angles = np.linspace(0, 2 * np.pi, 10, endpoint=False)
    radius = np.where(np.arange(10) % 2 == 0, 1.0, 0.35)
    star = np.stack([radius * np.cos(angles), radius * np.sin(angles), np.zeros(10)], axis=1)
    rotation = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    if np.linalg.det(rotation) < 0:
        rotation[:, 0] *= -1
    vertices = np.concatenate([star, L_HEXAGON + [3, 0, 0]]) @ rotation.T + [10, -4, 2]
    mesh = make_mesh(vertices, [list(range(10)), list(range(10, 16))])
    with shapekit.checked():
        new, report = repair.triangulate(mesh)
    assert len(report.fallback_faces) == 0
    polygon = ref.area_vectors(vertices, (np.array([0, 10, 16]), np.arange(16)))
    tri = triangle_normals(new)
    assert np.all(np.einsum("ij,ij->i", tri, polygon[report.face_map]) > 0)
    total = np.linalg.norm(tri, axis=1).sum() / 2
    assert total == pytest.approx(np.linalg.norm(polygon, axis=1).sum() / 2)


@pytest.mark.parametrize("seed", range(25))
def test_ear_clipping_random_star_polygons(seed):
    """Random simple polygons (star-shaped about the origin, radii and angle gaps random,
    collinear and repeated-direction corners included) in a random plane."""
    rng = np.random.default_rng(seed)
    k = int(rng.integers(4, 40))
    angles = np.sort(rng.random(k)) * 2 * np.pi
    radius = rng.choice([0.2, 0.5, 1.0], size=k) if seed % 3 == 0 else 0.1 + rng.random(k)
    flat = np.stack([radius * np.cos(angles), radius * np.sin(angles), np.zeros(k)], axis=1)
    if seed % 5 == 0:  # a corner exactly halfway along an edge: collinear triple
        flat = np.insert(flat, 1, (flat[0] + flat[1]) / 2, axis=0)
        k += 1
    rotation = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    vertices = flat @ rotation.T + rng.normal(size=3) * 10
    mesh = make_mesh(vertices, [list(range(k))])
    with shapekit.checked():
        new, report = repair.triangulate(mesh)
    assert len(report.fallback_faces) == 0 and new.n_faces == k - 2
    polygon = ref.area_vectors(vertices, (np.array([0, k]), np.arange(k)))[0]
    tri = triangle_normals(new)
    assert np.all(tri @ polygon >= -1e-12 * np.linalg.norm(polygon) ** 2)
    assert np.linalg.norm(tri, axis=1).sum() == pytest.approx(np.linalg.norm(polygon), rel=1e-9)


def test_ear_clipping_folded_quad_is_reported():
    # a bow-tie quad: no triangulation is wound like the polygon everywhere
    vertices = np.array([[0, 0, 0], [2, 0, 0], [0, 1, 0], [2, 1.5, 0]], float)
    mesh = make_mesh(vertices, [[0, 1, 2, 3]])
    with shapekit.checked():
        new, report = repair.triangulate(mesh)
    assert report.fallback_faces.tolist() == [0] and new.n_faces == 2
    assert "1 by fallback" in str(report)


def test_convex_polygon_ear_equals_fan_and_triangles_pass_through(cube_quads):
    vertices, faces = cube_quads
    mesh = make_mesh(vertices, faces)
    ear, ear_report = repair.triangulate(mesh, "ear")
    fan, _ = repair.triangulate(mesh, "fan")
    assert faces_list(ear) == faces_list(fan)
    assert ear_report.n_triangles == 12 and ear_report.face_map.tolist() == list(np.repeat(np.arange(6), 2))
    tri_mesh = make_mesh(*grid(2, 2))
    same, report = repair.triangulate(tri_mesh)
    assert faces_list(same) == faces_list(tri_mesh) and report.n_triangulated == 0


def test_triangulate_drops_corner_attributes():
    vertices, faces = cube(1.0)
    mesh = make_mesh(
        vertices,
        faces,
        attributes={
            "corner_texcoords": np.arange(24),
            "texcoords": np.zeros((24, 2)),
            "vertex_normals": vertices - 0.5,
        },
    )
    new, report = repair.triangulate(mesh)
    assert report.dropped_attributes == ("corner_texcoords",)
    assert "texcoords" in new.attributes and "vertex_normals" in new.attributes
    assert "dropped attributes corner_texcoords" in str(report)


@pytest.mark.parametrize("name,fan_nonmanifold", [("beast.obj", 2), ("suzanne.obj", 1)])
def test_ear_avoids_nonmanifold_diagonals(name, fan_nonmanifold):
    mesh = load("meshes", name)
    with shapekit.checked():
        fan, _ = quiet(repair.triangulate, mesh, "fan")
        ear, _report = quiet(repair.triangulate, mesh, "ear")
    assert nonmanifold_edge_count(fan) == fan_nonmanifold
    assert nonmanifold_edge_count(ear) == 0
    assert ear.is_triangle_mesh
    # non-planar quads: the triangles' area is at least the polygons' (Newell) area, and close
    points, faces = stored(mesh)
    polygons = np.linalg.norm(ref.area_vectors(points, faces), axis=1).sum()
    triangles = np.linalg.norm(triangle_normals(ear), axis=1).sum()
    assert polygons * (1 - 1e-12) <= triangles <= polygons * 1.02


@pytest.mark.parametrize("name", ["spot_control_mesh.obj", "horse_quad.obj", "halftunnel.off"])
def test_triangulate_shared_polygon_meshes(name):
    mesh = load("meshes", name)
    before = topo(mesh)
    with shapekit.checked():
        new, report = quiet(repair.triangulate, mesh)
    after = topo(new)
    assert new.is_triangle_mesh and report.n_triangles == int(np.sum(mesh.face_sizes - 2))
    assert (after.euler_characteristic, after.n_boundary_loops, after.genus) == (
        before.euler_characteristic,
        before.n_boundary_loops,
        before.genus,
    )


# ------------------------------------------------------------------------------ all shared meshes, checked


SHARED_FILES = [("meshes", p.name) for p in shared_files("meshes")] + [
    ("osd-shapes", p.name) for p in shared_files("osd-shapes")
]


@pytest.mark.slow
@pytest.mark.parametrize("folder,name", SHARED_FILES or [("meshes", "absent")])
def test_every_helper_checked_on_shared_meshes(folder, name):
    mesh = load(folder, name)
    with shapekit.checked():
        for fn in (
            repair.orient_consistently,
            repair.orient_outward,
            repair.weld_vertices,
            repair.remove_unreferenced_vertices,
            repair.triangulate,
        ):
            quiet(fn, mesh)
        quiet(repair.weld_vertices, mesh, 1e-3)
        quiet(repair.weld_vertices, mesh, 1e-2, remove_degenerate=True)
        quiet(repair.remove_degenerate_faces, mesh)
        quiet(repair.remove_degenerate_faces, mesh, 1e-6)
        quiet(repair.triangulate, mesh, "fan")


@pytest.mark.slow
def test_armadillo_timings(capsys):
    mesh = load("meshes", "armadillo.obj")
    timings = {}
    for name, fn in [
        ("orient_consistently", repair.orient_consistently),
        ("orient_outward", repair.orient_outward),
        ("weld_vertices", repair.weld_vertices),
        ("weld_vertices(1e-3)", lambda m: repair.weld_vertices(m, 1e-3)),
        ("remove_unreferenced_vertices", repair.remove_unreferenced_vertices),
        ("remove_degenerate_faces", repair.remove_degenerate_faces),
        ("triangulate", repair.triangulate),
    ]:
        start = time.perf_counter()
        _, _report = fn(mesh)
        timings[name] = time.perf_counter() - start
        assert timings[name] < 2.0, (name, timings[name])
    with capsys.disabled():
        print(
            "\narmadillo repair timings (s, incl. building the new Mesh): "
            + ", ".join(f"{k} {v:.3f}" for k, v in timings.items())
        )
