"""Octrees against the solids they describe: volumes converging to the exact one, point
membership against the function away from the surface, CSG against inclusion-exclusion and
pointwise Booleans, conversions round-tripping, and the memory the text promises to save."""

import math

import numpy as np
import pytest

from shapekit import implicit, octree, primitives
from shapekit.reference import octree as reference_octree

CUBE = ((-1.1, -1.1, -1.1), 2.2)


def _sphere(depth, center=(0, 0, 0), radius=1.0):
    return octree.from_function(implicit.sphere(radius, center=center), *CUBE, depth, lipschitz=1.0)


def test_morton_codes_interleave_and_invert():
    ijk = np.random.default_rng(0).integers(0, 2**20, size=(1000, 3))
    np.testing.assert_array_equal(octree.demorton(octree.morton(ijk)), ijk)
    assert octree.morton(np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [3, 0, 0]])).tolist() == [1, 2, 4, 9]


def test_sphere_volume_converges_and_the_cells_stay_on_the_surface():
    exact = 4 / 3 * math.pi
    errors, cells = [], []
    for depth in (4, 5, 6, 7):
        tree = _sphere(depth)
        errors.append(abs(tree.volume - exact))
        cells.append(len(tree))
        # Merged: no eight siblings all present at any level.
        for level in np.unique(tree.levels):
            codes = tree.codes[tree.levels == level]
            assert np.bincount((codes >> np.uint64(3)).astype(np.int64)).max(initial=0) < 8 or level == 0
    assert errors[-1] < 0.01 and errors[-1] < errors[0] / 4
    # Cells grow as 4^depth (a surface), voxels as 8^depth.
    ratio = cells[-1] / cells[-2]
    assert 3.2 < ratio < 4.8
    # So the saving doubles with each level: at depth 8 a tenth of a byte grid, under a bit grid.
    memory = _sphere(8).memory()
    assert memory["octree"] < memory["dense_bytes"] / 10 and memory["octree"] < memory["dense_bits"]
    # Beside OpenVDB's bool grid of the same cells (its 8^3 leaves hold the band's bits).
    beside = _sphere(6).memory(openvdb=True)
    assert beside["openvdb"] > 0 and beside["octree"] == 9 * beside["cells"]


def test_contains_agrees_with_the_function_away_from_the_surface():
    depth = 7
    tree = _sphere(depth)
    points = np.random.default_rng(1).uniform(-1.1, 1.1, (20000, 3))
    r = np.linalg.norm(points, axis=1)
    finest_diagonal = 2.2 / 2**depth * math.sqrt(3)
    clear = np.abs(r - 1) > finest_diagonal
    np.testing.assert_array_equal(tree.contains(points)[clear], r[clear] < 1)
    assert not tree.contains([[5.0, 0, 0], [np.nan, 0, 0]]).any()


def test_csg_is_exact_cell_by_cell():
    a, b = _sphere(6), _sphere(6, center=(0.5, 0.1, 0.0), radius=0.7)
    union, both, minus = a | b, a & b, a - b
    assert union.volume == pytest.approx(a.volume + b.volume - both.volume, rel=1e-12)
    assert minus.volume == pytest.approx(a.volume - both.volume, rel=1e-12)
    points = np.random.default_rng(2).uniform(-1.1, 1.1, (30000, 3))
    in_a, in_b = a.contains(points), b.contains(points)
    np.testing.assert_array_equal(union.contains(points), in_a | in_b)
    np.testing.assert_array_equal(both.contains(points), in_a & in_b)
    np.testing.assert_array_equal(minus.contains(points), in_a & ~in_b)
    with pytest.raises(ValueError, match="same cube"):
        a | octree.from_function(implicit.sphere(), (-2, -2, -2), 4.0, 6)


def test_meshes_points_and_volumes_convert():
    mesh = primitives.icosphere(4)
    tree = octree.from_mesh(mesh, 6)
    assert tree.volume == pytest.approx(mesh.volume, rel=0.03)
    cloud = np.random.default_rng(3).normal(size=(2000, 3))
    cells = octree.from_points(cloud, 5)
    assert cells.contains(cloud).all()
    sphere = _sphere(6)
    back = octree.from_volume(sphere.to_volume(), 6, origin=sphere.origin)
    np.testing.assert_array_equal(back.levels, sphere.levels)
    np.testing.assert_array_equal(back.codes, sphere.codes)
    assert sphere.to_dense().sum() * (2.2 / 64) ** 3 == pytest.approx(sphere.volume, rel=1e-12)


# ------------------------------------------------------------------- C++ core against the numpy reference
def _random_cells(rng, depth, n):
    levels = rng.integers(0, depth + 1, n).astype(np.uint8)
    codes = rng.integers(0, 2**62, n, dtype=np.uint64) >> (np.uint64(62) - np.uint64(3) * levels.astype(np.uint64))
    return levels, np.where(levels == 0, np.uint64(0), codes).astype(np.uint64)


def _dense_cluster(rng, depth, n):
    """Finest cells of a few blobs, so that siblings fill up and merge at several levels."""
    centres = rng.integers(0, 2**depth, (4, 3))
    ijk = (centres[rng.integers(0, 4, n)] + rng.integers(-3, 4, (n, 3))).clip(0, 2**depth - 1)
    return np.full(n, depth, np.uint8), reference_octree.morton(ijk)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_normalizing_matches_the_reference(seed):
    rng = np.random.default_rng(seed)
    for depth, (levels, codes) in (
        (5, _random_cells(rng, 5, 60)),
        (6, _dense_cluster(rng, 6, 3000)),
        (20, _random_cells(rng, 20, 500)),
    ):
        tree = octree.Octree((0, 0, 0), 1.0, depth, levels, codes)
        expected = reference_octree.merged(levels, codes, depth)
        np.testing.assert_array_equal(tree.levels, expected[0])
        np.testing.assert_array_equal(tree.codes, expected[1])
        # The occupancy is kept: the same volume as the union of the input cells.
        assert tree.volume == pytest.approx(octree.Octree((0, 0, 0), 1.0, depth, expected[0], expected[1]).volume)


@pytest.mark.parametrize("seed", [3, 4])
def test_booleans_match_the_reference(seed):
    rng = np.random.default_rng(seed)
    depth = 6
    a = octree.Octree((0, 0, 0), 1.0, depth, *_dense_cluster(rng, depth, 4000))
    b = octree.Octree((0, 0, 0), 1.0, depth, *_random_cells(rng, depth, 80))
    for name in ("union", "intersection", "difference"):
        got = getattr(a, name)(b)
        expected = getattr(reference_octree, name)(a.cells, b.cells, depth)
        np.testing.assert_array_equal(got.levels, expected[0], err_msg=name)
        np.testing.assert_array_equal(got.codes, expected[1], err_msg=name)
    np.testing.assert_array_equal((a - b).to_dense(), a.to_dense() & ~b.to_dense())
    np.testing.assert_array_equal((a & b).to_dense(), reference_octree.to_dense((a & b).cells, depth))


def test_builds_and_queries_match_the_reference():
    origin, size = np.array(CUBE[0], float), CUBE[1]
    torus = implicit.torus(0.7, 0.25)
    for lipschitz in (None, 1.0):
        tree = octree.from_function(torus, origin, size, 6, lipschitz=lipschitz)
        expected = reference_octree.from_function(torus, origin, size, 6, lipschitz)
        np.testing.assert_array_equal(tree.levels, expected[0])
        np.testing.assert_array_equal(tree.codes, expected[1])
    points = np.random.default_rng(5).uniform(-1.2, 1.2, (50000, 3))
    points[:5] = [[np.nan, 0, 0], [np.inf, 0, 0], [1.1, 0, 0], [-1.1, -1.1, -1.1], [0.95, 0.1, -0.1]]
    np.testing.assert_array_equal(tree.contains(points), reference_octree.contains(tree.cells, 6, origin, size, points))
    assert tree.contains(points[3:4]).tolist() == [False]  # a low cube corner, outside the torus
    cells = octree.from_points(points[5:], 7, origin=origin, size=size)
    expected = reference_octree.from_points(points[5:], origin, size, 7)
    np.testing.assert_array_equal(cells.levels, expected[0])
    np.testing.assert_array_equal(cells.codes, expected[1])
    # Points on the cube's high faces lie outside (cells are open there), all others inside a cell.
    inside = ((points[5:] >= origin) & (points[5:] < origin + size)).all(axis=1)
    np.testing.assert_array_equal(cells.contains(points[5:]), inside)


def test_bad_cells_are_named():
    with pytest.raises(ValueError, match="levels in"):
        octree.Octree((0, 0, 0), 1.0, 3, [4], [0])
    with pytest.raises(ValueError, match="cell 1 has code 64 beyond the 8\\^2 cells"):
        octree.Octree((0, 0, 0), 1.0, 3, [1, 2], [7, 64])
    with pytest.raises(ValueError, match="not finite"):
        octree.from_function(lambda x, y, z: np.where(x > 0.3, np.inf, x), (-1, -1, -1), 2.0, 3)
    with pytest.raises(ValueError, match="lipschitz"):
        octree.from_function(implicit.sphere(), (-1, -1, -1), 2.0, 3, lipschitz=0.0)
