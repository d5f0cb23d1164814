"""Classic marching cubes (shapekit.volume.marching_cubes, Volume.marching_cubes): the numpy
reference, scikit-image's marching cubes, and the topology of what comes out."""

import math

import numpy as np
import pytest

import shapekit
from conftest import shared_path
from shapekit import implicit
from shapekit.reference import volume as ref
from shapekit.volume import Volume, from_function, marching_cubes


def sampled(f, n=40, lo=-1.3, hi=1.3):
    """f on an n³ lattice over [lo, hi]³: (dense float32, voxel size, origin)."""
    x = np.linspace(lo, hi, n)
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    return f(X, Y, Z).astype(np.float32), float(x[1] - x[0]), (lo, lo, lo)


def topology(vertices, triangles):
    return shapekit.Mesh(vertices, triangles, on_nonmanifold="raise").topology()


# ---------------------------------------------------------------------- the case table
def test_case_table_matches_the_reference_and_lorensen_cline_counts():
    cases, _edges = ref.marching_cubes_table()
    assert len(cases) == 256 and cases[0] == [] and cases[255] == []
    # One corner inside: one triangle; an edge (two adjacent corners): a quad, two triangles.
    assert all(len(cases[1 << c]) == 1 for c in range(8))
    assert len(cases[0b11]) == 2
    # Lorensen-Cline's largest cases need at most 5 triangles, as here with separated corners
    # (the checkerboard: four lone corners, four triangles).
    assert max(len(c) for c in cases) <= 5
    assert len(cases[0b01101001]) == 4


@pytest.mark.parametrize("config", [1, 3, 5, 7, 15, 23, 27, 60, 105, 150, 165, 195, 231, 254])
def test_every_single_cube_case_is_a_closed_outward_cell_surface(config):
    # One cube with given corners inside, padded by an outside layer: the surface must close.
    d = np.ones((4, 4, 4), np.float32)
    for c in range(8):
        if config >> c & 1:
            d[1 + (c & 1), 1 + (c >> 1 & 1), 1 + (c >> 2 & 1)] = -1
    v, t = marching_cubes(d)
    topo = topology(v, t)
    assert topo.is_closed and topo.is_edge_manifold and topo.is_vertex_manifold
    assert topo.signed_volume > 0  # wound outward (towards the values above the isovalue)
    rv, rt = ref.marching_cubes(d)
    assert np.array_equal(ref.canonical_triangles(v, t), ref.canonical_triangles(rv, rt))


# ---------------------------------------------------------------------- against the references
@pytest.mark.parametrize("shape", ["sphere", "torus", "box"])
def test_dense_marching_cubes_equals_the_numpy_reference(shape):
    f = {
        "sphere": implicit.sphere(0.9, center=(0.05, -0.02, 0.01)),
        "torus": implicit.torus(0.8, 0.3),
        "box": implicit.box((0.7, 0.5, 0.6)),
    }[shape]
    d, vs, origin = sampled(f, 36)
    v, t = marching_cubes(d, 0.0, vs, origin)
    rv, rt = ref.marching_cubes(d, 0.0, vs, origin)
    # Vertices come out in the same order (sorted by grid edge), triangles as the same set.
    assert np.allclose(v, rv, atol=1e-12)
    assert np.array_equal(ref.canonical_triangles(v, t), ref.canonical_triangles(rv, rt))


def test_agrees_with_scikit_image_on_vertices_counts_area_and_volume():
    measure = pytest.importorskip("skimage.measure")
    d, vs, origin = sampled(implicit.torus(0.8, 0.35, center=(0.01, 0.02, -0.03)), 48)
    v, t = marching_cubes(d, 0.0, vs, origin)
    sv, st, _n, _val = measure.marching_cubes(d, 0.0, spacing=(vs,) * 3)
    sv = sv + origin
    # Same crossed edges, so the same vertices (both interpolate linearly), and the same number
    # of triangles (no ambiguous face on this smooth field, where both tables agree).
    assert len(v) == len(sv) and len(t) == len(st)
    a = np.round(v, 5)[np.lexsort(np.round(v, 5).T[::-1])]
    b = np.round(sv, 5)[np.lexsort(np.round(sv, 5).T[::-1])]
    assert np.max(np.abs(a - b)) < 2e-5
    # Each vertex lies on a grid edge: two of its three index coordinates are integers.
    g = (v - origin) / vs
    assert np.all(np.sum(np.abs(g - np.round(g)) < 1e-6, axis=1) >= 2)
    mine, theirs = topology(v, t), topology(sv, st)
    # The quads' diagonals may differ; areas and volumes agree to a fraction of a percent.
    assert mine.area == pytest.approx(theirs.area, rel=2e-3)
    assert abs(mine.signed_volume) == pytest.approx(abs(theirs.signed_volume), rel=2e-3)
    assert mine.signed_volume == pytest.approx(2 * math.pi**2 * 0.8 * 0.35**2, rel=0.02)


# ---------------------------------------------------------------------- topology
@pytest.mark.parametrize("shape, genus", [("sphere", 0), ("torus", 1), ("two_tori", 2)])
def test_closed_surfaces_are_watertight_manifold_with_their_euler_characteristic(shape, genus):
    f = {
        "sphere": implicit.sphere(1.0),
        "torus": implicit.torus(0.8, 0.3),
        "two_tori": implicit.union(
            implicit.torus(0.5, 0.2, center=(-0.55, 0, 0)), implicit.torus(0.5, 0.2, center=(0.55, 0, 0))
        ),
    }[shape]
    d, vs, origin = sampled(f, 50)
    topo = topology(*marching_cubes(d, 0.0, vs, origin))
    assert topo.is_closed and topo.is_edge_manifold and topo.is_vertex_manifold and topo.n_components == 1
    assert topo.euler_characteristic == 2 - 2 * genus and topo.genus == genus
    assert topo.signed_volume > 0


def test_ambiguous_faces_stay_manifold_on_noise():
    # Random values: ambiguous faces everywhere. The face rule keeps the mesh closed (inside a
    # border of outside samples) and manifold; the reference builds the same triangles.
    rng = np.random.default_rng(7)
    d = np.ones((14, 14, 14), np.float32)
    d[1:-1, 1:-1, 1:-1] = rng.standard_normal((12, 12, 12)).astype(np.float32)
    v, t = marching_cubes(d, 0.0)
    topo = topology(v, t)
    assert topo.is_closed and topo.is_edge_manifold and topo.is_vertex_manifold and topo.n_boundary_edges == 0
    assert topo.signed_volume > 0
    rv, rt = ref.marching_cubes(d, 0.0)
    assert np.array_equal(ref.canonical_triangles(v, t), ref.canonical_triangles(rv, rt))


def test_sparse_marching_cubes_of_a_level_set_equals_dense():
    vol = from_function(implicit.torus(1.0, 0.35), [[-1.5, -1.5, -0.5], [1.5, 1.5, 0.5]], 0.04)
    mesh = vol.marching_cubes()
    topo = mesh.topology()
    assert topo.is_closed and topo.is_edge_manifold and topo.is_vertex_manifold and topo.genus == 1
    assert topo.signed_volume == pytest.approx(2 * math.pi**2 * 1.0 * 0.35**2, rel=0.01)
    dense, origin = vol.to_dense(padding=8)
    v, t = marching_cubes(dense, 0.0, vol.voxel_size, origin)
    assert np.array_equal(ref.canonical_triangles(mesh.vertices, mesh.faces), ref.canonical_triangles(v, t))


def _sparse_fields():
    x = np.linspace(-1.2, 1.2, 61)
    vs = float(x[1] - x[0])
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    cut = (np.sqrt((X - 0.9) ** 2 + Y * Y + Z * Z) - 1.0).astype(np.float32)  # cut by the array's faces
    torus = (np.sqrt((np.sqrt(X * X + Y * Y) - 0.7) ** 2 + Z * Z) - 0.3).astype(np.float32)
    noise = np.ones((21, 21, 21), np.float32)  # ambiguous cells, leaves with missing neighbours on every side
    noise[2:-2, 2:-2, 2:-2] = np.random.default_rng(3).standard_normal((17, 17, 17))
    return {
        # A float grid (no flood fill): the inside is leaves up to the array's faces, then background.
        "sphere cut by the grid boundary": (
            Volume.from_dense(np.clip(cut, -3 * vs, 3 * vs), vs, (-1.2,) * 3, 3 * vs),
            0.0,
        ),
        "torus band": (
            Volume.from_dense(np.clip(torus, -3 * vs, 3 * vs), vs, (-1.2,) * 3, 3 * vs, grid_class="level_set"),
            0.0,
        ),
        "torus band, isovalue 0.03": (
            Volume.from_dense(np.clip(torus, -3 * vs, 3 * vs), vs, (-1.2,) * 3, 3 * vs, grid_class="level_set"),
            0.03,
        ),
        "noise": (Volume.from_dense(noise, 0.1, (0.5, -0.2, 0.0), 1.0), 0.0),
    }


@pytest.mark.parametrize("name", list(_sparse_fields()))
def test_sparse_marching_cubes_equals_dense_on_the_same_samples(name):
    # The sparse path meshes leaf by leaf, reading neighbour leaves, tiles and the background
    # where a leaf has no neighbour: the same samples densified give the same oriented triangles.
    vol, iso = _sparse_fields()[name]
    mesh = vol.marching_cubes(iso)
    dense, origin = vol.to_dense(padding=8)
    v, t = marching_cubes(dense, iso, vol.voxel_size, origin)
    assert len(t) > 100 and mesh.n_faces == len(t) and mesh.n_vertices == len(v)
    assert np.array_equal(ref.canonical_triangles(mesh.vertices, mesh.faces), ref.canonical_triangles(v, t))
    topo = mesh.topology()
    assert topo.is_closed and topo.is_edge_manifold and topo.signed_volume > 0


def test_sparse_marching_cubes_of_a_shared_mesh_level_set():
    mesh = shapekit.load(shared_path("meshes", "rocker-arm.obj"))
    vs = float(np.ptp(mesh.vertices, axis=0).max()) / 96
    vol = shapekit.volume.mesh_to_level_set(mesh, vs)
    out = vol.marching_cubes()
    topo = out.topology()
    assert topo.is_closed and topo.is_edge_manifold and topo.is_vertex_manifold and topo.genus == 1
    assert topo.signed_volume == pytest.approx(mesh.topology().signed_volume, rel=0.01)


def test_isovalue_selects_the_level():
    d, vs, origin = sampled(implicit.sphere(1.0), 40, -1.5, 1.5)
    v, _t = marching_cubes(d, 0.25, vs, origin)
    assert np.allclose(np.linalg.norm(v, axis=1), 1.25, atol=0.01)


# ---------------------------------------------------------------------- bad input, checked mode
def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="3-D"):
        marching_cubes(np.zeros((4, 4)))
    d = np.zeros((4, 4, 4), np.float32)
    d[1, 2, 3] = np.nan
    with pytest.raises(ValueError, match=r"\[1, 2, 3\]"):
        marching_cubes(d)
    with pytest.raises(ValueError, match="voxel_size"):
        marching_cubes(np.zeros((4, 4, 4)), voxel_size=0)
    with pytest.raises(ValueError, match="isovalue"):
        marching_cubes(np.zeros((4, 4, 4)), isovalue=float("inf"))
    v, t = marching_cubes(np.zeros((1, 5, 5)))
    assert v.shape == (0, 3) and t.shape == (0, 3)


def test_checked_mode_runs_the_reference():
    d, vs, origin = sampled(implicit.sphere(1.0), 24)
    with shapekit.checked():
        _v, t = marching_cubes(d, 0.0, vs, origin)
        mesh = Volume.from_dense(
            np.clip(d, -3 * vs, 3 * vs), vs, origin, 3 * vs, grid_class="level_set"
        ).marching_cubes()
    assert len(t) == mesh.n_faces
