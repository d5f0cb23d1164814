"""Mesh processing: decimation, levels of detail, smoothing, remeshing, hole filling, Hausdorff."""

import functools
import hashlib
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import shapekit
from conftest import grid, run_isolated, shared_path
from shapekit import processing
from shapekit.primitives import icosphere, torus
from shapekit.reference import processing as reference
from shapekit.reference.topology import topology as reference_topology

# Closed shared meshes and the genus their README lists.
CLOSED = [
    ("bunny.off", 0),
    ("fertility.off", 4),
    ("rocker-arm.obj", 1),
    ("decimated-knight.off", 0),
    ("fandisk.obj", 0),
]


def _load(name):
    return shapekit.load(shared_path("meshes", name))


def _noisy_sphere(level=3, amplitude=0.05, seed=1):
    sphere = icosphere(level)
    rng = np.random.default_rng(seed)
    noisy = sphere.copy()
    noisy.vertices[...] *= (1 + amplitude * rng.standard_normal(sphere.n_vertices))[:, None]
    return noisy


# ---------------------------------------------------------------------- decimation
METHODS = ["quadric", "openmesh"]


def _is_manifold(mesh):
    t = reference_topology(mesh.vertices, (mesh.face_offsets, mesh.face_indices))
    return t.is_edge_manifold and t.is_vertex_manifold


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name,genus", CLOSED)
def test_decimation_keeps_genus_and_closedness_and_meets_the_target(name, genus, method):
    mesh = _load(name)
    assert mesh.topology().genus == genus
    target = 2 * (mesh.n_faces // 8)  # closed: every collapse removes two faces
    out, report = processing.decimate(mesh, target, method=method)
    topo = out.topology()
    assert out.n_faces == target and report.reached_target
    assert topo.is_closed and topo.genus == genus and topo.n_components == mesh.topology().n_components
    assert report.genus_before == report.genus_after == genus
    assert _is_manifold(out) and len(report.source_vertex) == out.n_vertices
    assert len(np.unique(report.source_vertex)) == out.n_vertices
    if method == "openmesh":  # half-edge collapses never move a vertex
        assert np.array_equal(out.vertices, mesh.vertices[report.source_vertex])
    diagonal = np.linalg.norm(np.ptp(mesh.vertices, axis=0))
    assert 0 < report.hausdorff.max < 0.1 * diagonal
    assert report.hausdorff.mean < report.hausdorff.max


@pytest.mark.parametrize("name", ["bunny.off", "fertility.off", "rocker-arm.obj", "fandisk.obj"])
def test_quadric_placement_beats_openmesh_half_edge_collapses(name):
    mesh = _load(name)
    target = 2 * (mesh.n_faces // 16)
    ours, our_report = processing.decimate(mesh, target)
    theirs, their_report = processing.decimate(mesh, target, method="openmesh")
    assert ours.n_faces == theirs.n_faces == target
    # Measured: 0.59x to 0.86x OpenMesh's Hausdorff max, 0.63x to 0.76x its mean.
    assert our_report.hausdorff.max < 0.9 * their_report.hausdorff.max
    assert our_report.hausdorff.mean < 0.8 * their_report.hausdorff.mean


@pytest.mark.parametrize(
    "name,target,genus", [("fertility.off", 100, 4), ("rocker-arm.obj", 60, 1), ("bunny.off", 20, 0)]
)
def test_quadric_decimation_far_down_keeps_the_topology(name, target, genus):
    out, report = processing.decimate(_load(name), target, measure=False)
    topo = out.topology()
    assert out.n_faces == target and report.reached_target
    assert topo.genus == genus and topo.is_closed and _is_manifold(out)


def test_quadric_decimation_keeps_input_order_and_isolated_vertices():
    sphere = icosphere(2)
    same, report = processing.decimate(sphere, sphere.n_faces, measure=False)
    assert np.array_equal(same.vertices, sphere.vertices) and np.array_equal(same.faces, sphere.faces)
    with_lone = shapekit.Mesh(np.vstack([sphere.vertices, [[5.0, 5.0, 5.0]]]), sphere.faces)
    out, report = processing.decimate(with_lone, 100, measure=False)
    assert out.n_faces == 100 and np.all(np.diff(report.source_vertex) > 0)  # representatives in input order
    assert report.source_vertex[-1] == sphere.n_vertices and np.array_equal(out.vertices[-1], [5.0, 5.0, 5.0])


def test_quadric_first_collapses_equal_the_reference():
    mesh = _noisy_sphere(3)
    pairs, costs, positions = processing.quadric_collapse_trace(mesh, 10)
    # The reference chooses by itself, evaluating every edge at every step: the same collapses.
    ref = reference.quadric_collapses(mesh.vertices, mesh.faces, 10)
    assert np.array_equal(np.sort(pairs, axis=1), ref["pairs"])
    np.testing.assert_allclose(costs, ref["costs"], rtol=1e-9)
    np.testing.assert_allclose(positions, ref["positions"], rtol=1e-9, atol=1e-12)
    # The first cost is the vertex quadric error of the merged vertex's two one-rings.
    kept, removed = pairs[0]
    both = reference.vertex_quadric_error(
        mesh.vertices, mesh.faces, kept, positions[0]
    ) + reference.vertex_quadric_error(mesh.vertices, mesh.faces, removed, positions[0])
    assert math.isclose(costs[0], both, rel_tol=1e-9)
    # On an open mesh with its boundary locked: boundary vertices stay put.
    vertices, faces = grid(6, 6)
    vertices[:, 2] = 0.05 * np.random.default_rng(2).standard_normal(len(vertices))
    open_mesh = shapekit.Mesh(vertices, faces)
    trace = processing.quadric_collapse_trace(open_mesh, 8)
    ref = reference.quadric_collapses(open_mesh.vertices, open_mesh.faces, 8, follow=trace[0])
    assert processing.quadric_trace_differences(trace, ref) == []
    boundary = reference.boundary_vertices(open_mesh.n_vertices, (open_mesh.face_offsets, open_mesh.face_indices))
    for (kept, removed), x in zip(*trace[::2]):
        assert not boundary[removed]
        if boundary[kept]:
            assert np.array_equal(x, open_mesh.vertices[kept])


@pytest.mark.parametrize("shift", [1e6, 1e9, 1e12, 1e15])
def test_quadric_decimation_far_from_the_origin_equals_it_at_the_origin(shift):
    # Coordinates on a grid of 1/8 below 2^10 in magnitude stay exact when shifted by up to 1e15
    # (< 2^50): the far mesh is exactly the near one translated, and so must its decimation be,
    # to the spacing of doubles at the far coordinates.
    near = _noisy_sphere(3)
    near.vertices[...] = np.round(near.vertices * 512 * 8) / 8
    offset = shift * np.array([1.0, -0.5, 0.25])
    far = shapekit.Mesh(near.vertices + offset, near.faces)
    assert np.array_equal(far.vertices - offset, near.vertices)
    spacing = float(np.spacing(shift))
    a, _ = processing.decimate(near, 128, measure=False)
    b, _ = processing.decimate(far, 128, measure=False)
    assert np.array_equal(a.faces, b.faces)
    np.testing.assert_allclose(b.vertices - offset, a.vertices, rtol=0, atol=spacing)
    # The collapses one by one: the same pairs at the same costs, and what the reference (in its
    # own local frame) finds far away.
    trace_near = processing.quadric_collapse_trace(near, 8)
    trace_far = processing.quadric_collapse_trace(far, 8)
    assert np.array_equal(trace_near[0], trace_far[0])
    assert np.array_equal(trace_near[1], trace_far[1])
    np.testing.assert_allclose(trace_far[2] - offset, trace_near[2], rtol=0, atol=spacing)
    ref = reference.quadric_collapses(far.vertices, far.faces, 8, follow=trace_far[0])
    assert processing.quadric_trace_differences(trace_far, ref, cost_atol=1e-12 * 1024.0**4) == []


def test_decimation_distance_is_measured_when_read_and_survives_pickling():
    import pickle

    mesh = icosphere(4)
    out, report = processing.decimate(mesh, 0.1, measure=3000)
    # Pickled before the first read: the copy carries the measured distance.
    copy = pickle.loads(pickle.dumps(report))
    expected = processing.hausdorff(mesh, out, 3000)
    assert report.hausdorff == expected and copy.hausdorff == expected
    assert report.hausdorff is report.hausdorff  # measured once, then kept
    assert processing.decimate(mesh, 0.1, measure=False)[1].hausdorff is None
    assert f"{expected}" in str(report)


def test_decimation_hausdorff_matches_an_independent_measure():
    mesh = _load("decimated-knight.off")
    out, report = processing.decimate(mesh, 0.25, measure=2000)
    points_a = np.concatenate([mesh.vertices, processing.sample_surface(mesh, 2000, 0)])
    points_b = np.concatenate([out.vertices, processing.sample_surface(out, 2000, 1)])
    # Brute force over every triangle: the same numbers.
    forward = reference.point_surface_distances(points_a, out.vertices, (out.face_offsets, out.face_indices))
    backward = reference.point_surface_distances(points_b, mesh.vertices, (mesh.face_offsets, mesh.face_indices))
    assert math.isclose(report.hausdorff.forward_max, forward.max(), rel_tol=1e-9)
    assert math.isclose(report.hausdorff.backward_max, backward.max(), rel_tol=1e-9)
    assert math.isclose(report.hausdorff.forward_mean, forward[len(mesh.vertices) :].mean(), rel_tol=1e-9)
    assert math.isclose(report.hausdorff.backward_mean, backward[len(out.vertices) :].mean(), rel_tol=1e-9)
    # On bunny, trimesh's proximity query misses the closest triangle for some points (about 0.5 % here,
    # checked against brute force): never below ours, and the same to 1e-3 on average.
    trimesh = pytest.importorskip("trimesh")
    mesh = _load("bunny.off")
    out, report = processing.decimate(mesh, 0.1)
    points_a = np.concatenate([mesh.vertices, processing.sample_surface(mesh, 20000, 0)])
    with shapekit.checked(False):  # RayScene's own brute-force check is slow at this size
        forward = shapekit.RayScene(out).closest_point(points_a).distance
    assert math.isclose(forward.max(), report.hausdorff.forward_max, rel_tol=1e-12)  # measured in the meshes' frame
    theirs = trimesh.proximity.closest_point(trimesh.Trimesh(out.vertices, out.faces, process=False), points_a)[1]
    assert np.all(theirs >= forward - 1e-12)
    assert math.isclose(theirs.max(), forward.max(), rel_tol=1e-3)
    assert math.isclose(theirs.mean(), forward.mean(), rel_tol=1e-3)


@pytest.mark.parametrize("method", METHODS)
def test_decimation_with_open_boundary_keeps_the_boundary(method):
    mesh = _load("camelhead.off")
    out, report = processing.decimate(mesh, 0.2, method=method)
    assert out.topology().n_boundary_loops == 1 and out.topology().genus == mesh.topology().genus
    assert _is_manifold(out)
    boundary = reference.boundary_vertices(mesh.n_vertices, (mesh.face_offsets, mesh.face_indices))
    kept = reference.boundary_vertices(out.n_vertices, (out.face_offsets, out.face_indices))
    # Every input boundary vertex survives, still on the boundary and where it was.
    assert set(np.flatnonzero(boundary)) == set(report.source_vertex[kept])
    assert np.array_equal(out.vertices[kept], mesh.vertices[report.source_vertex[kept]])
    free, free_report = processing.decimate(mesh, 2001, boundary="free", method=method)
    assert free.n_faces == 2001 and free.topology().n_boundary_loops == 1 and _is_manifold(free)
    if method == "quadric":  # measured 1.6e-3 and 3.2e-3 against OpenMesh's 3.0e-3 and 9.7e-3
        openmesh = processing.decimate(mesh, 2001, boundary="free", method="openmesh")[1]
        assert free_report.hausdorff.max < 0.5 * openmesh.hausdorff.max


def test_decimation_to_an_error_bound():
    mesh = _load("bunny.off")
    bound = 0.002
    out, _report = processing.decimate(mesh, max_error=bound, method="openmesh")
    assert out.n_faces < mesh.n_faces / 3
    # The bound holds for every input vertex (OpenMesh's ModHausdorffT tracks the removed ones).
    assert shapekit.RayScene(out).closest_point(mesh.vertices).distance.max() <= bound * (1 + 1e-6)
    tighter, _ = processing.decimate(mesh, max_error=bound / 4, measure=False, method="openmesh")
    assert out.n_faces < tighter.n_faces < mesh.n_faces
    both, both_report = processing.decimate(mesh, 200, max_error=bound, measure=False, method="openmesh")
    assert both.n_faces == out.n_faces and not both_report.reached_target


def test_quadric_error_bound():
    # A flat grid: every collapse inside has zero error, so a tiny bound still removes every
    # interior vertex (the locked boundary's 32 vertices are left: 30 faces), and a bump stays.
    vertices, faces = grid(8, 8)
    flat = shapekit.Mesh(vertices, faces)
    out, report = processing.decimate(flat, max_error=1e-9)
    assert out.n_faces == report.minimum_faces == 30 and report.hausdorff.max < 1e-9
    vertices[40, 2] = 0.5  # an interior vertex lifted
    bumped = shapekit.Mesh(vertices, faces)
    out, _ = processing.decimate(bumped, max_error=1e-9)
    assert out.n_faces > 30 and np.any(np.all(out.vertices == vertices[40], axis=1))
    # On bunny: a looser bound decimates further, and stops a target it cannot reach.
    mesh = _load("bunny.off")
    loose, loose_report = processing.decimate(mesh, max_error=0.001)
    tight, _ = processing.decimate(mesh, max_error=0.00025, measure=False)
    assert loose.n_faces < tight.n_faces < mesh.n_faces / 2
    assert loose_report.hausdorff.max < 10 * 0.001  # RMS plane distance, not a Hausdorff bound: measured 2.3x
    both, both_report = processing.decimate(mesh, 200, max_error=0.001, measure=False)
    assert both.n_faces == loose.n_faces and not both_report.reached_target


@pytest.mark.parametrize("method", METHODS)
def test_decimation_targets_below_the_topology_are_refused(method):
    sphere = icosphere(2)
    decimate = functools.partial(processing.decimate, method=method)
    with pytest.raises(ValueError, match="minimum of 4 faces"):
        decimate(sphere, 2)
    torus = _load("rocker-arm.obj")
    with pytest.raises(ValueError, match="minimum of 14 faces"):  # Heawood: the torus needs 7 vertices
        decimate(torus, 10)
    with pytest.raises(ValueError, match="reachable counts are 100 and 102"):
        decimate(sphere, 101)
    with pytest.raises(ValueError, match="above the mesh's 320"):
        decimate(sphere, 400)
    out, _ = decimate(sphere, 4)
    assert out.n_faces == 4 and out.topology().is_closed and _is_manifold(out)
    with pytest.raises(ValueError, match="ratios must be in"):
        decimate(sphere, 1.5)
    with pytest.raises(ValueError, match="face targets must decrease"):
        processing.lod_chain(sphere, [100, 200], method=method)


def test_decimation_bad_options():
    sphere = icosphere(2)
    with pytest.raises(ValueError, match="method must be 'quadric', 'openmesh' or 'multiple-choice'"):
        processing.decimate(sphere, 100, method="fast")
    with pytest.raises(ValueError, match="min_aspect_ratio is an option of the OpenMesh methods"):
        processing.decimate(sphere, 100, min_aspect_ratio=3)
    with pytest.raises(ValueError, match="max_error must be a finite distance"):
        processing.decimate(sphere, max_error=-1)
    with pytest.raises(ValueError, match="needs target_faces, max_error or both"):
        processing.decimate(sphere)
    # "heap" is still OpenMesh's Decimater: no vertex moves.
    out, report = processing.decimate(sphere, 100, method="heap")
    assert np.array_equal(out.vertices, sphere.vertices[report.source_vertex])


@pytest.mark.parametrize("method", METHODS)
def test_decimation_with_features_keeps_sharp_edges(method):
    mesh = _load("fandisk.obj")
    normals, edge_faces = mesh.face_normals(), mesh.edge_faces()
    cosine = np.einsum("ij,ij->i", normals[edge_faces[:, 0]], normals[edge_faces[:, 1]])
    sharp_edges = mesh.edges[cosine < math.cos(math.radians(40))]
    along = np.concatenate(
        [
            (1 - t) * mesh.vertices[sharp_edges[:, 0]] + t * mesh.vertices[sharp_edges[:, 1]]
            for t in np.linspace(0, 1, 5)
        ]
    )
    plain, plain_report = processing.decimate(mesh, 400, method=method)
    sharp, sharp_report = processing.decimate(mesh, 400, feature_angle=40, method=method)
    assert sharp.n_faces == plain.n_faces == 400
    # The sharp edges stay closer to the result when they are features.
    plain_d = shapekit.RayScene(plain).closest_point(along).distance
    sharp_d = shapekit.RayScene(sharp).closest_point(along).distance
    assert sharp_d.mean() < 0.9 * plain_d.mean() and sharp_d.max() < plain_d.max()
    if method == "openmesh":
        assert sharp_report.hausdorff.max < plain_report.hausdorff.max
    else:
        # Plain quadrics keep creases well already; kept as features they cost faces elsewhere
        # (measured 1.3x the plain Hausdorff), still below OpenMesh's with features (0.7x).
        openmesh = processing.decimate(mesh, 400, feature_angle=40, method="openmesh")[1]
        assert sharp_d.mean() < 0.6 * plain_d.mean()
        assert sharp_report.hausdorff.max < 0.8 * openmesh.hausdorff.max


# ---------------------------------------------------------------------- the region phase
# Meshes of 32768 faces and more, decimated to at most 1/8 of them, go through the concurrent
# region phase first (parallel=True, the default); parallel=False is one exact greedy order.
@pytest.fixture(scope="module")
def fine_fertility():
    return shapekit.subdivide(_load("fertility.off"), "loop", 2)  # 144k faces, genus 4


@pytest.mark.parametrize("target", [2000, 14400])  # 1/72 and a tenth of the faces
def test_region_phase_keeps_topology_and_the_target_at_the_exact_greedy_quality(fine_fertility, target):
    mesh = fine_fertility
    fast, report = processing.decimate(mesh, target, measure=20000)
    exact, exact_report = processing.decimate(mesh, target, parallel=False, measure=20000)
    assert not np.array_equal(fast.vertices, exact.vertices)  # the regions ran: another order
    topo = fast.topology()
    assert fast.n_faces == target and report.reached_target and topo.genus == 4 and topo.is_closed
    assert _is_manifold(fast)
    # The maximum is one point's distance and moves with any change of order (reordering ties in the
    # exact greedy order alone moved camelhead's by 1.6x): measured 0.95 and 1.00x the exact
    # greedy's at 2k and 14.4k faces, the means within 1 % (armadillo x16 to 10k: 1.00x both).
    assert report.hausdorff.max <= 1.5 * exact_report.hausdorff.max
    assert report.hausdorff.mean <= 1.1 * exact_report.hausdorff.mean
    again, _ = processing.decimate(mesh, target, measure=False)  # deterministic
    assert np.array_equal(again.vertices, fast.vertices) and np.array_equal(again.faces, fast.faces)


def test_region_phase_result_does_not_depend_on_the_thread_count(fine_fertility):
    if not hasattr(os, "sched_setaffinity") or len(os.sched_getaffinity(0)) < 2:
        pytest.skip("needs Linux CPU affinity and two CPUs")
    script = (
        "import os, sys, hashlib, numpy as np; os.sched_setaffinity(0, {min(os.sched_getaffinity(0))}); "
        "sys.path.insert(0, 'tests'); import shapekit; from shapekit import processing; "
        "from conftest import shared_path; "
        "mesh = shapekit.subdivide(shapekit.load(shared_path('meshes', 'fertility.off')), 'loop', 2); "
        "out, _ = processing.decimate(mesh, 2000, measure=False); "
        "print(hashlib.sha256(out.vertices.tobytes() + out.faces.tobytes()).hexdigest())"
    )
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    one_thread = subprocess.run([sys.executable, "-c", script], cwd=root, capture_output=True, text=True, check=True)
    out, _ = processing.decimate(fine_fertility, 2000, measure=False)
    assert one_thread.stdout.strip() == hashlib.sha256(out.vertices.tobytes() + out.faces.tobytes()).hexdigest()


def test_region_phase_keeps_locked_and_free_boundaries():
    mesh = shapekit.subdivide(_load("camelhead.off"), "midpoint", 2)  # 363k faces, one boundary loop
    out, report = processing.decimate(mesh, 0.02, measure=False)
    exact, _ = processing.decimate(mesh, 0.02, measure=False, parallel=False)
    assert out.n_faces == exact.n_faces == report.target_faces and not np.array_equal(out.vertices, exact.vertices)
    assert out.topology().n_boundary_loops == 1 and out.topology().genus == 0 and _is_manifold(out)
    boundary = reference.boundary_vertices(mesh.n_vertices, (mesh.face_offsets, mesh.face_indices))
    kept = reference.boundary_vertices(out.n_vertices, (out.face_offsets, out.face_indices))
    assert set(np.flatnonzero(boundary)) == set(report.source_vertex[kept])
    assert np.array_equal(out.vertices[kept], mesh.vertices[report.source_vertex[kept]])
    free, free_report = processing.decimate(mesh, 3001, boundary="free", measure=5000)
    _exact_free, exact_report = processing.decimate(mesh, 3001, boundary="free", measure=5000, parallel=False)
    assert free.n_faces == 3001 and free.topology().n_boundary_loops == 1 and _is_manifold(free)
    # Measured 0.8 to 1.5x the exact greedy's maximum with free boundaries (1.5k, 3k, 6k faces), 0.7
    # to 1.6x locked; the means within 4 %.
    assert free_report.hausdorff.max <= 1.6 * exact_report.hausdorff.max
    assert free_report.hausdorff.mean <= 1.1 * exact_report.hausdorff.mean


def test_region_phase_keeps_feature_lines():
    mesh = shapekit.subdivide(_load("fandisk.obj"), "midpoint", 2)  # 207k faces, flat pieces and creases
    normals, edge_faces = mesh.face_normals(), mesh.edge_faces()
    cosine = np.einsum("ij,ij->i", normals[edge_faces[:, 0]], normals[edge_faces[:, 1]])
    sharp_edges = mesh.edges[cosine < math.cos(math.radians(40))]
    along = 0.5 * (mesh.vertices[sharp_edges[:, 0]] + mesh.vertices[sharp_edges[:, 1]])
    fast, _report = processing.decimate(mesh, 2000, feature_angle=40, measure=False)
    exact, _ = processing.decimate(mesh, 2000, feature_angle=40, measure=False, parallel=False)
    assert fast.n_faces == exact.n_faces == 2000 and not np.array_equal(fast.vertices, exact.vertices)
    assert fast.topology().genus == 0 and fast.topology().is_closed and _is_manifold(fast)
    fast_d = shapekit.RayScene(fast).closest_point(along).distance
    exact_d = shapekit.RayScene(exact).closest_point(along).distance
    assert fast_d.max() <= 1.2 * exact_d.max() + 1e-12 and fast_d.mean() <= 1.2 * exact_d.mean() + 1e-12


# The default decimation to a tenth of the faces, on meshes where the region phase runs (all are
# above its 32768 faces), against fast-simplification on the same mesh and target: the input's
# genus, closedness, boundary loops and components, a manifold result, and no greater Hausdorff
# distance than the peer's (measured: 0.41x to 0.81x its maximum, 0.22x to 0.67x its mean; the
# peer's armadillo is not manifold, its camelhead 10x farther at the boundary).
def _peer_case(name):
    if name == "icosphere":
        return icosphere(6)  # 81,920 faces
    if name == "torus":
        return torus(2.0, 1.0, 224)  # 50,176 faces, genus 1
    if name == "camelhead.off":
        return shapekit.subdivide(_load(name), "midpoint", 1)  # 90,816 faces, one boundary loop
    return _load(name)  # armadillo: 86,482 faces


@pytest.mark.parametrize("name", ["icosphere", "torus", "armadillo.obj", "camelhead.off"])
def test_default_decimation_keeps_the_topology_at_no_more_than_fast_simplifications_distance(name):
    fast_simplification = pytest.importorskip("fast_simplification")
    mesh = _peer_case(name)
    target = mesh.n_faces // 10
    target -= (mesh.n_faces - target) % 2  # closed or locked: collapses remove faces in pairs
    out, report = processing.decimate(mesh, target, measure=100000)
    exact, _ = processing.decimate(mesh, target, parallel=False, measure=False)
    assert not np.array_equal(out.vertices, exact.vertices)  # the region phase ran
    v, f = fast_simplification.simplify(np.array(mesh.vertices), np.array(mesh.faces), target_count=target)
    peer = processing.hausdorff(mesh, shapekit.Mesh(v, f), samples=100000)
    before, after = mesh.topology(), out.topology()
    assert out.n_faces == target and report.reached_target and _is_manifold(out)
    for what in ("genus", "is_closed", "n_boundary_loops", "n_components"):
        assert getattr(after, what) == getattr(before, what), what
    assert report.hausdorff.max <= peer.max and report.hausdorff.mean <= peer.mean


def test_multiple_choice_decimation():
    mesh = _load("bunny.off")
    out, _report = processing.decimate(mesh, 700, method="multiple-choice")
    assert out.n_faces == 700 and out.topology().genus == 0 and out.topology().is_closed


# ---------------------------------------------------------------------- levels of detail
@pytest.mark.parametrize("method", METHODS)
def test_lod_chain_and_selection(method):
    mesh = _load("bunny.off")
    chain = processing.lod_chain(mesh, [0.5, 0.1, 500, 100], method=method)
    assert chain.face_counts[0] == mesh.n_faces and chain.face_counts[1:] == [3484, 698, 500, 100]
    assert chain.errors[0] == 0 and all(np.diff(chain.errors) > 0)
    for level in chain.levels[1:]:
        assert level.mesh.topology().genus == 0 and level.mesh.topology().is_closed and _is_manifold(level.mesh)
    # Far away the coarsest level will do, close up the finest.
    near = shapekit.Camera(position=chain.center + [0, 0, 0.2], target=chain.center, height=1080)
    far = shapekit.Camera(position=chain.center + [0, 0, 1000.0], target=chain.center, height=1080)
    assert chain.select(near) == 0 and chain.select(far) == len(chain) - 1
    picks = [chain.select(screen_size=s) for s in (2000, 500, 100, 10)]
    assert picks == sorted(picks) and picks[-1] == len(chain) - 1
    # The chosen level's error projects to at most one pixel; the next coarser one to more.
    camera = shapekit.Camera(position=chain.center + [0, 0, 2.0], target=chain.center, height=720)
    i = chain.select(camera)
    scale = 720 / (2 * 2.0 * math.tan(camera.fov_y / 2))
    assert chain[i].error * scale <= 1.0
    if i + 1 < len(chain):
        assert chain[i + 1].error * scale > 1.0
    assert processing.select_lod(chain, camera, distance=2.0) == i


# ---------------------------------------------------------------------- smoothing
@pytest.mark.parametrize("weights", ["uniform", "cotangent"])
@pytest.mark.parametrize("method", ["laplacian", "taubin"])
def test_smoothing_equals_the_reference(weights, method):
    mesh = _noisy_sphere(2)
    faces = (mesh.face_offsets, mesh.face_indices)
    if method == "laplacian":
        out, _ = processing.smooth_laplacian(mesh, 7, 0.4, weights=weights)
        expected = reference.smooth(mesh.vertices, faces, 7, 0.4, 0.0, weights)
    else:
        out, _ = processing.smooth_taubin(mesh, 7, 0.4, -0.45, weights=weights)
        expected = reference.smooth(mesh.vertices, faces, 7, 0.4, -0.45, weights)
    np.testing.assert_allclose(out.vertices, expected, rtol=1e-10, atol=1e-12)
    assert np.array_equal(out.faces, mesh.faces)


def test_smoothing_fixes_the_boundary_and_flattens_noise():
    vertices, faces = grid(8, 8)
    rng = np.random.default_rng(0)
    vertices[:, 2] = 0.1 * rng.standard_normal(len(vertices))
    mesh = shapekit.Mesh(vertices, faces)
    out, _ = processing.smooth_laplacian(mesh, 20, 0.5, weights="cotangent")
    boundary = reference.boundary_vertices(mesh.n_vertices, (mesh.face_offsets, mesh.face_indices))
    assert np.array_equal(out.vertices[boundary], mesh.vertices[boundary])
    assert np.abs(out.vertices[~boundary, 2]).std() < 0.5 * np.abs(mesh.vertices[~boundary, 2]).std()
    moved, _ = processing.smooth_laplacian(mesh, 5, 0.5, fix_boundary=False)
    assert not np.array_equal(moved.vertices[boundary], mesh.vertices[boundary])


def test_taubin_preserves_volume_better_than_laplacian():
    mesh = _noisy_sphere(3, 0.03)
    volume = mesh.topology().signed_volume
    _, lap = processing.smooth_laplacian(mesh, 20, 0.5)
    _, tau = processing.smooth_taubin(mesh, 20, 0.5, -0.53)
    lap_loss = abs(lap.volume_after - volume) / volume
    tau_loss = abs(tau.volume_after - volume) / volume
    assert lap_loss > 0.1 and tau_loss < 0.2 * lap_loss


def test_smoothing_bad_input():
    mesh = icosphere(1)
    with pytest.raises(ValueError, match="weights must be"):
        processing.smooth_laplacian(mesh, weights="mean")
    with pytest.raises(ValueError, match="mu < -lam"):
        processing.smooth_taubin(mesh, 5, 0.5, -0.2)
    with pytest.raises(ValueError, match="iterations must be >= 0"):
        processing.smooth_laplacian(mesh, -1)
    quads = shapekit.Mesh(*grid(2, 2)).copy()
    cube = shapekit.Mesh(
        [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]],
        [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]],
    )
    with pytest.raises(ValueError, match="cotangent weights need a triangle mesh"):
        processing.smooth_laplacian(cube, weights="cotangent")
    assert processing.smooth_laplacian(cube, 1)[0].n_faces == 6 and quads.n_faces == 8


# ---------------------------------------------------------------------- Hausdorff distance
def test_hausdorff_against_brute_force_and_known_values():
    a = icosphere(2)
    b = icosphere(2, radius=1.1)
    h = processing.hausdorff(a, b, samples=500)
    # Every vertex of b lies 0.1 outside a's vertices; a's faces are inside the unit sphere.
    assert math.isclose(
        h.backward_max,
        reference.point_surface_distances(
            np.concatenate([b.vertices, processing.sample_surface(b, 500, 1)]),
            a.vertices,
            (a.face_offsets, a.face_indices),
        ).max(),
        rel_tol=1e-9,
    )
    assert 0.1 <= h.max < 0.15
    same = processing.hausdorff(a, a, samples=500)
    assert same.max < 1e-9
    moved = a.copy()
    moved.vertices[:, 0] += 0.25
    assert math.isclose(processing.hausdorff(a, moved).forward_max, 0.25, rel_tol=0.05)


@pytest.mark.parametrize("offset, size", [(1e6, 1.0), (1e12, 1.0), (1e15, 1.0), (0.0, 1e-30)])
def test_hausdorff_and_samples_far_from_the_origin_and_tiny(offset, size):
    """The same meshes moved to ``offset`` and scaled to ``size``: the same measure (to rounding at
    the mesh's size, while a unit mesh at 1e15 has coordinates 0.125 apart), and brute force
    (numpy) agrees with it and finds the samples on the surface."""

    def placed(mesh):
        world = offset + size * mesh.vertices
        # The mesh as stored there, brought back exactly (Sterbenz): the near twin to compare with.
        near = (world - offset) / size
        return shapekit.Mesh(world, mesh.faces), shapekit.Mesh(near, mesh.faces)

    (a, a_near), (b, b_near) = placed(icosphere(2)), placed(icosphere(3, radius=1.1))
    expected = processing.hausdorff(a_near, b_near, samples=500)
    h = processing.hausdorff(a, b, samples=500)
    for got, want in zip(
        (h.forward_max, h.forward_mean, h.backward_max, h.backward_mean),
        (expected.forward_max, expected.forward_mean, expected.backward_max, expected.backward_mean),
    ):
        assert math.isclose(got, size * want, rel_tol=1e-9)
    vertices_to_b = reference.point_surface_distances(
        b_near.vertices, a_near.vertices, (a_near.face_offsets, a_near.face_indices)
    )
    assert size * vertices_to_b.max() <= h.backward_max * (1 + 1e-9)
    assert math.isclose(size * vertices_to_b.max(), h.backward_max, rel_tol=0.05)
    assert processing.hausdorff(a, a, samples=500).max <= 1e-12 * size
    points = processing.sample_surface(b, 500, seed=1)
    off_surface = reference.point_surface_distances(
        (points - offset) / size, b_near.vertices, (b_near.face_offsets, b_near.face_indices)
    )
    rounding = np.spacing(offset + 2 * size) / size  # of the world coordinates returned
    assert off_surface.max() <= 2 * rounding + 1e-12


def test_sample_surface_is_uniform_by_area():
    vertices, faces = grid(2, 1)
    vertices[vertices[:, 0] == 2, 0] = 4  # the second column of squares becomes three times as wide
    mesh = shapekit.Mesh(vertices, faces)
    points = processing.sample_surface(mesh, 40000, seed=3)
    assert np.all((points[:, 1] >= 0) & (points[:, 1] <= 1) & (points[:, 0] >= 0) & (points[:, 0] <= 4))
    assert abs(np.mean(points[:, 0] > 1) - 0.75) < 0.01
    assert np.array_equal(points, processing.sample_surface(mesh, 40000, seed=3))
    with pytest.raises(ValueError):
        processing.sample_surface(mesh, -1)


def test_vertex_quadric_error_known_value():
    vertices, faces = grid(2, 2)
    v = 4  # the centre vertex, with six triangles around it of total area 3
    assert reference.vertex_quadric_error(vertices, faces, v) == 0.0
    lifted = vertices[v] + [0, 0, 0.5]
    assert math.isclose(reference.vertex_quadric_error(vertices, faces, v, lifted), 0.25 * 3.0)


# ---------------------------------------------------------------------- CGAL: remeshing and holes
def test_isotropic_remeshing_reaches_the_target_edge_length():
    mesh = _load("bunny.off")
    target = 0.004
    out, report = processing.remesh_isotropic(mesh, target, iterations=3)
    lengths = np.linalg.norm(out.vertices[out.edges[:, 0]] - out.vertices[out.edges[:, 1]], axis=1)
    assert abs(np.median(lengths) / target - 1) < 0.15
    assert np.mean((lengths > 0.6 * target) & (lengths < 1.4 * target)) > 0.9
    assert out.topology().is_closed and out.topology().genus == 0
    assert report.hausdorff.max < 0.01


def test_hole_filling_closes_every_boundary_loop():
    mesh = _load("stanford-bunny.obj")
    cleaned, _ = shapekit.repair.remove_unreferenced_vertices(mesh)
    assert cleaned.topology().n_boundary_loops == 5
    out, report = processing.fill_holes(cleaned)
    assert report.n_holes == 5 and report.n_filled == 5
    assert out.topology().n_boundary_loops == 0 and out.topology().is_closed
    assert report.hausdorff.forward_max < 1e-9  # the input is kept as is
    assert np.array_equal(out.vertices[: cleaned.n_vertices], cleaned.vertices)


def test_hole_filling_of_a_sphere_with_holes():
    mesh = _load("halftunnel.off")
    out, report = processing.fill_holes(mesh, fair=False)
    assert report.n_holes == 3 and out.topology().n_boundary_loops == 0
    skipped, partial = processing.fill_holes(mesh, max_hole_edges=3, refine=False, fair=False)
    assert partial.n_filled == 0 and skipped.topology().n_boundary_loops == 3


def test_remesh_refuses_closed_surfaces_enclosing_no_volume():
    # Each once segfaulted CGAL's isotropic remeshing (and the CLI's remesh with exit 139).
    out = run_isolated("""
        import numpy as np
        import shapekit
        from shapekit import processing
        pillow = shapekit.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 1]])
        # A tetrahedron whose apex coincides with a base corner: every vertex on one plane.
        flat_tetrahedron = shapekit.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 0.0]],
                                         [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
        # Both sides of a grid, glued along its border; the cells' diagonals alternate so that
        # none joins two border vertices (which would make an edge of four faces).
        xs, ys = np.meshgrid(np.arange(5.0), np.arange(5.0), indexing="ij")
        v = np.stack([xs.ravel(), ys.ravel(), np.zeros(25)], axis=1)
        idx = np.arange(25).reshape(5, 5)
        a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
        odd = (np.add.outer(np.arange(4), np.arange(4)) % 2 == 1).ravel()
        f = np.concatenate([np.where(odd[:, None], np.stack([a, b, d], 1), np.stack([a, b, c], 1)),
                            np.where(odd[:, None], np.stack([b, c, d], 1), np.stack([a, c, d], 1))])
        n = len(v)
        border = np.flatnonzero((v[:, 0] % 4 == 0) | (v[:, 1] % 4 == 0))
        back = np.arange(n) + n
        back[border] = border
        double_sided = shapekit.Mesh(np.vstack([v, v]), np.vstack([f, back[f][:, ::-1]]))
        assert double_sided.topology().is_edge_manifold and double_sided.topology().is_closed
        for mesh in (pillow, flat_tetrahedron, double_sided):
            try:
                processing.remesh_isotropic(mesh, 0.1)
            except ValueError as error:
                print(error)
    """)
    lines = out.strip().splitlines()
    assert len(lines) == 3, out
    assert all("encloses no volume" in line for line in lines), out


def test_remesh_still_takes_an_open_flat_grid():
    v, f = grid(4, 4)
    remeshed, _ = processing.remesh_isotropic(shapekit.Mesh(v, f), 0.5)
    assert remeshed.n_faces > len(f)
    assert np.allclose(remeshed.vertices[:, 2], 0)


def test_out_of_range_integers_are_named_not_dumped():
    # pybind11 once answered with "incompatible function arguments" and every overload.
    sphere = icosphere(1)
    with pytest.raises(ValueError, match=r"iterations must be <= 2147483647, got 1099511627776"):
        processing.smooth_laplacian(sphere, iterations=2**40)
    with pytest.raises(ValueError, match="iterations must be <= 2147483647"):
        processing.remesh_isotropic(sphere, 0.1, iterations=2**40)
    with pytest.raises(ValueError, match="levels must be <= 2147483647"):
        shapekit.subdivision.subdivide(sphere, "loop", 2**40)


def test_smoothing_report_measures_when_read_and_pickles_its_values():
    import pickle

    from shapekit import primitives

    sphere = primitives.icosphere(3)
    out, report = processing.smooth_laplacian(sphere, 5)
    # Read later, the values are those of the meshes as they were smoothed.
    expected = (sphere.volume, out.volume)
    assert report.volume_before == pytest.approx(expected[0], rel=1e-12)
    assert report.volume_after == pytest.approx(expected[1], rel=1e-12)
    assert report.volume_after < report.volume_before  # Laplacian smoothing shrinks
    again = pickle.loads(pickle.dumps(report))
    assert (again.volume_before, again.volume_after) == (report.volume_before, report.volume_after)
    assert again.hausdorff.max == report.hausdorff.max
    grid = shapekit.Mesh(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]]), [[0, 1, 2], [1, 3, 2]])
    _, open_report = processing.smooth_taubin(grid, 2, measure=False)
    assert open_report.volume_before is None and open_report.hausdorff is None
