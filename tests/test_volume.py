"""shapekit.Volume: OpenVDB level sets, volume -> mesh, implicit surfaces, dense interchange, filters,
queries and files (mesh -> volume, shapekit.volume.from_mesh: tests/test_volume_from_mesh.py)."""

import math
import re

import numpy as np
import pytest

import shapekit
from conftest import icosphere, run_isolated
from shapekit import implicit
from shapekit.reference import volume as ref
from shapekit.volume import Volume, from_function, mesh_to_level_set


def _csr(faces):
    f = np.asarray(faces)
    return np.arange(0, f.size + 1, f.shape[1]), f.reshape(-1)


def sphere_volume(radius=1.0, voxel_size=0.05, half_width=3):
    r = radius + (half_width + 1) * voxel_size
    return from_function(implicit.sphere(radius), [[-r] * 3, [r] * 3], voxel_size, half_width=half_width)


# ---------------------------------------------------------------------- level sets
def test_sphere_level_set_from_function_is_the_distance():
    vol = sphere_volume(1.0, 0.05)
    assert vol.grid_class == "level_set"
    assert vol.background == pytest.approx(0.15)
    ijk, values = vol.active_voxels()
    assert len(values) == vol.active_voxel_count > 1000
    d = np.linalg.norm(vol.index_to_world(ijk), axis=1) - 1.0
    # The values are f itself, stored as float32.
    assert np.max(np.abs(values - d)) < 1e-6
    assert np.all(np.abs(values) < vol.background)
    # Inside is flood-filled with -background, outside is +background.
    assert vol.sample([[0, 0, 0]])[0] == pytest.approx(-0.15)
    assert vol.sample([[5, 5, 5]])[0] == pytest.approx(0.15)


# ---------------------------------------------------------------------- volume -> mesh
def test_sphere_level_set_to_mesh_is_a_closed_outward_sphere():
    vol = sphere_volume(1.0, 0.05)
    mesh = vol.to_mesh()
    topo = mesh.topology()
    assert topo.is_closed and topo.genus == 0 and topo.n_components == 1
    assert topo.signed_volume == pytest.approx(4 / 3 * math.pi, rel=0.02)
    assert topo.area == pytest.approx(4 * math.pi, rel=0.03)
    r = np.linalg.norm(mesh.vertices, axis=1)
    assert np.max(np.abs(r - 1)) < 0.05  # within a voxel


def test_mesh_to_sdf_to_mesh_recovers_the_radius():
    vertices, faces = icosphere(4, radius=0.8)
    mesh = mesh_to_level_set((vertices, faces), 0.03).to_mesh()
    topo = mesh.topology()
    assert topo.is_closed and topo.genus == 0 and topo.signed_volume > 0
    assert np.max(np.abs(np.linalg.norm(mesh.vertices, axis=1) - 0.8)) < 0.03


def test_adaptivity_reduces_the_polygon_count():
    vol = sphere_volume(1.0, 0.05)
    assert vol.to_mesh(adaptivity=0.5).n_faces < vol.to_mesh().n_faces


def test_to_mesh_agrees_with_scikit_image_marching_cubes():
    pytest.importorskip("skimage")
    vol = sphere_volume(1.0, 0.05)
    dense, origin = vol.to_dense()
    verts, tris = ref.skimage_marching_cubes(dense, 0.0, vol.voxel_size, origin)
    theirs = shapekit.Mesh(verts, tris).topology()
    ours = vol.to_mesh().topology()
    assert theirs.signed_volume > 0
    assert ours.signed_volume == pytest.approx(theirs.signed_volume, rel=0.01)
    assert ours.area == pytest.approx(theirs.area, rel=0.01)


# ---------------------------------------------------------------------- implicit surfaces
def test_implicit_builtins_mesh_to_their_analytic_volumes():
    vs = 0.04
    box = from_function(implicit.box((0.5, 0.3, 0.2)), [[-0.8] * 3, [0.8] * 3], vs).to_mesh().topology()
    assert box.signed_volume == pytest.approx(0.24, rel=0.03)  # the mesher chamfers the sharp edges
    R, r = 0.6, 0.2
    tor = from_function(implicit.torus(R, r), [[-1, -1, -0.5], [1, 1, 0.5]], vs).to_mesh().topology()
    assert tor.genus == 1
    assert tor.signed_volume == pytest.approx(2 * math.pi**2 * R * r * r, rel=0.03)
    # The unit sphere as the quadric x² + y² + z² - 1, normalised to a distance estimate.
    quad = implicit.quadric([1, 1, 1, 0, 0, 0, 0, 0, 0, -1], normalized=True)
    sph = from_function(quad, [[-1.3] * 3, [1.3] * 3], 0.05).to_mesh().topology()
    assert sph.signed_volume == pytest.approx(4 / 3 * math.pi, rel=0.02)


def test_every_sphere_constructor_takes_the_radius_first_and_the_centre_second():
    from shapekit import RayScene, primitives, surfaces
    from shapekit import volume as volumes

    centre, radius = np.array([1.0, -2.0, 0.5]), 0.75
    assert implicit.sphere(radius, center=centre)(*(centre + [radius, 0, 0])) == pytest.approx(0, abs=1e-15)
    for mesh in (
        primitives.icosphere(3, radius, centre),
        primitives.uv_sphere(radius, centre),
        surfaces.sphere(radius, centre).tessellate((32, 16)).mesh,
    ):
        np.testing.assert_allclose(np.linalg.norm(mesh.vertices - centre, axis=1), radius, rtol=1e-12)
    level_set = volumes.sphere(radius, centre, voxel_size=0.05)
    assert level_set.to_mesh().topology().signed_volume == pytest.approx(4 / 3 * np.pi * radius**3, rel=0.03)
    scene = RayScene()
    scene.add_sphere(radius, center=centre)
    hit = scene.intersect([centre + [5, 0, 0]], [[-1, 0, 0]])
    assert hit.t[0] == pytest.approx(5 - radius, abs=1e-12)
    # The centre first, as some other libraries take it, is refused by name.
    for build in (implicit.sphere, scene.add_sphere):
        with pytest.raises(TypeError, match=r"radius must be a number.*sizes come first"):
            build(centre)  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        implicit.torus((0, 0, 0), 0.8, 0.3)  # type: ignore[misc]


@pytest.mark.parametrize("e1, e2", [(1.0, 1.0), (0.5, 0.5), (2.0, 2.0), (0.6, 1.4)])
def test_superquadric_meshes_to_its_analytic_volume(e1, e2):
    from scipy.special import beta

    a, b, c = 0.9, 0.6, 0.5
    f = implicit.superquadric((a, b, c), e1, e2, normalized=True, center=(0.1, 0, 0))
    vol = from_function(f, [[-1.0, -0.8, -0.7], [1.2, 0.8, 0.7]], 0.02, half_width=3)
    topo = vol.marching_cubes().topology()
    assert topo.is_closed and topo.genus == 0
    exact = 2 * a * b * c * e1 * e2 * beta(e1 / 2 + 1, e1) * beta(e2 / 2, e2 / 2)
    assert topo.signed_volume == pytest.approx(exact, rel=0.02)
    # On the surface the raw function is zero: the x-axis crossing is at a.
    assert implicit.superquadric((a, b, c), e1, e2, center=(0.1, 0, 0))(0.1 + a, 0.0, 0.0) == pytest.approx(
        0, abs=1e-12
    )


def test_blobby_lone_blob_is_a_sphere_and_two_blobs_merge():
    a, b, t = 4.0, 1.0, 0.3
    radius = math.sqrt(math.log(b / t) / a)
    lone = implicit.blobby([[0, 0, 0]], a, b, t, normalized=True)
    vol = from_function(lone, [[-1.0] * 3, [1.0] * 3], 0.02)
    assert vol.marching_cubes().topology().signed_volume == pytest.approx(4 / 3 * math.pi * radius**3, rel=0.02)
    # Two blobs 1.6 radii apart: one closed genus-0 surface with more volume than the two spheres,
    # since the densities add up between them.
    pair = implicit.blobby([[-0.8 * radius, 0, 0], [0.8 * radius, 0, 0]], a, b, t, normalized=True)
    merged = from_function(pair, [[-1.5, -1.0, -1.0], [1.5, 1.0, 1.0]], 0.02).marching_cubes().topology()
    assert merged.n_components == 1 and merged.genus == 0 and merged.is_closed
    assert merged.signed_volume > 2 * 4 / 3 * math.pi * radius**3
    # The midpoint's density is the sum of both blobs' there.
    mid = implicit.blobby([[-0.8 * radius, 0, 0], [0.8 * radius, 0, 0]], a, b, t)(0.0, 0.0, 0.0)
    assert mid == pytest.approx(t - 2 * b * math.exp(-a * (0.8 * radius) ** 2), abs=1e-12)


def _monte_carlo_volume(f, bounds, n=400_000, seed=0):
    """Volume of {f < 0} in the box by uniform samples, and its standard error."""
    lo, hi = np.asarray(bounds[0], float), np.asarray(bounds[1], float)
    p = np.random.default_rng(seed).uniform(lo, hi, (n, 3))
    inside = f(p[:, 0], p[:, 1], p[:, 2]) < 0
    box = float(np.prod(hi - lo))
    frac = inside.mean()
    return box * frac, box * math.sqrt(frac * (1 - frac) / n)


@pytest.mark.parametrize(
    "name, points, genus",
    [
        (
            "heart",
            [(1, 0, 0), (-1, 0, 0), (0, 2 / 3, 0), (0, -2 / 3, 0), (0, 0, 1), (0, 0, -1), (1, 0, 1), (-1, 0, 1)],
            0,
        ),
        ("genus_two", [(0, 0, 1), (0, 0, -1), (0, 0, 1 / 3), (0, 0, -1 / 3), (0, -1, 0)], 2),
    ],
)
def test_the_texts_example_surfaces(name, points, genus):
    """The two implicit surfaces of the course text "Object Modeling": zero at points worked out
    by hand from their formulas, negative inside, meshed closed with the expected genus and the
    volume of their inside by Monte Carlo sampling of the sign."""
    raw = getattr(implicit, name)()
    bounds = getattr(implicit, f"{name.upper()}_BOUNDS")
    p = np.array(points, float)
    np.testing.assert_allclose(raw(p[:, 0], p[:, 1], p[:, 2]), 0, atol=1e-12)
    # The normalised form has the same sign, and its gradient matches finite differences
    # (so it is a first-order distance: |f / grad f| is the distance near regular points).
    rng = np.random.default_rng(1)
    q = rng.uniform(bounds[0], bounds[1], (200, 3))
    normalized = getattr(implicit, name)(normalized=True)
    h = 1e-6
    fd = np.stack([(raw(*(q + h * e).T) - raw(*(q - h * e).T)) / (2 * h) for e in np.eye(3)], 1)
    np.testing.assert_allclose(normalized(*q.T), raw(*q.T) / np.linalg.norm(fd, axis=1), rtol=1e-5, atol=1e-9)
    mesh = from_function(normalized, bounds, 0.025, half_width=6).to_mesh()
    topo = mesh.topology()
    assert topo.is_closed and topo.n_components == 1 and topo.genus == genus
    v = np.asarray(mesh.vertices)
    assert (v.min(axis=0) > np.asarray(bounds[0]) + 0.1).all() and (v.max(axis=0) < np.asarray(bounds[1]) - 0.1).all()
    expected, error = _monte_carlo_volume(raw, bounds)
    assert topo.signed_volume == pytest.approx(expected, abs=4 * error + 0.01 * expected)
    # The mesh's vertices lie on the surface: the normalised function (a distance estimate) is
    # small there, within the mesher's chord error (a fraction of a voxel).
    assert np.median(np.abs(normalized(*v.T))) < 0.1 * 0.025


def test_superquadric_and_blobby_refuse_bad_parameters():
    with pytest.raises(ValueError, match="e1"):
        implicit.superquadric(e1=0)
    with pytest.raises(ValueError, match="radii"):
        implicit.superquadric(radii=(1, -1, 1))
    with pytest.raises(ValueError, match="a must be"):
        implicit.blobby([[0, 0, 0], [1, 0, 0]], a=[1, -1])
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        implicit.blobby(np.zeros((0, 3)))
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        implicit.blobby([[0, 0]])


def test_from_function_calls_f_per_block_not_per_point():
    calls = []

    def f(x, y, z):
        calls.append(x.size)
        return implicit.sphere(1.0)(x, y, z)

    from_function(f, [[-1.2] * 3, [1.2] * 3], 0.05, block=16)
    assert len(calls) <= math.ceil(49 / 16) ** 3 and max(calls) == 16**3


def test_fog_volume_from_function():
    vol = from_function(
        lambda x, y, z: np.maximum(0, 1 - np.sqrt(x * x + y * y + z * z)), [[-1] * 3, [1] * 3], 0.1, level_set=False
    )
    assert vol.grid_class == "fog"
    assert vol.sample([[0, 0, 0]])[0] == pytest.approx(1.0)
    assert vol.sample([[0.95, 0.95, 0.95]])[0] == 0


# ---------------------------------------------------------------------- dense interchange and sampling
def test_dense_round_trip():
    rng = np.random.default_rng(0)
    a = rng.normal(size=(7, 9, 11)).astype(np.float32)
    a[a < 0.5] = 0
    vol = Volume.from_dense(a, voxel_size=0.5, origin=(1, 2, 3), background=0.0)
    assert vol.active_voxel_count == np.count_nonzero(a)
    back, origin = vol.to_dense(index_bbox=[[0, 0, 0], [6, 8, 10]])
    assert back.shape == a.shape and np.array_equal(back, a)
    assert np.allclose(origin, (1, 2, 3))
    # Default: the active bbox only, with its origin.
    tight, o2 = vol.to_dense()
    lo = vol.index_bbox[0]
    assert np.allclose(o2, np.array([1, 2, 3]) + 0.5 * lo)
    hi = vol.index_bbox[1]
    assert np.array_equal(tight, a[lo[0] : hi[0] + 1, lo[1] : hi[1] + 1, lo[2] : hi[2] + 1])
    # The layout is x-major: a[i, j, k] sits at origin + voxel_size * (i, j, k).
    i, j, k = np.argwhere(a)[0]
    assert vol.sample([np.array([1, 2, 3]) + 0.5 * np.array([i, j, k])])[0] == pytest.approx(a[i, j, k])
    assert np.allclose(vol.world_bbox, np.array([1, 2, 3]) + 0.5 * (vol.index_bbox + [[-0.5], [0.5]]))


def test_level_set_from_dense_flood_fills_the_inside():
    vs, r = 0.1, 1.0
    x = np.arange(-15, 16) * vs
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    d = np.sqrt(X**2 + Y**2 + Z**2) - r
    bg = 3 * vs
    vol = Volume.from_dense(np.clip(d, -bg, bg), vs, (x[0],) * 3, bg, grid_class="level_set")
    assert vol.active_voxel_count == np.count_nonzero(np.abs(d) < bg - 1e-6)
    assert vol.sample([[0, 0, 0]])[0] == pytest.approx(-bg)
    assert vol.to_mesh().topology().signed_volume == pytest.approx(4 / 3 * math.pi, rel=0.03)


def test_sample_is_trilinear():
    rng = np.random.default_rng(2)
    a = rng.uniform(-1, 1, size=(6, 5, 4))
    vol = Volume.from_dense(a, voxel_size=0.2, origin=(-1, 0, 1), background=0.0)
    pts = rng.uniform([-1.4, -0.4, 0.6], [0.4, 1.2, 2.0], size=(2000, 3))
    expected = ref.trilinear(a, (-1, 0, 1), 0.2, pts, 0.0)
    assert np.allclose(vol.sample(pts), expected, atol=1e-6)
    with shapekit.checked():
        vol.sample(pts)


def test_sparse_tree_is_smaller_than_dense_for_a_narrow_band(capsys):
    vol = sphere_volume(1.0, 2.0 / 200)  # ~200 voxels across
    mem = vol.memory()
    with capsys.disabled():
        print(
            f"\n  narrow-band sphere, 200^3 bbox: tree {mem['tree_bytes'] / 1e6:.1f} MB, dense "
            f"{mem['dense_bytes'] / 1e6:.1f} MB ({mem['active_voxels']} active voxels)"
        )
    # 8^3 leaves along a 6-voxel band: ~30 % at 200^3 (the leaf alignment moves it by a few %),
    # falling as 1 / resolution (16 % at 256^3 in the benchmark).
    assert mem["tree_bytes"] < 0.35 * mem["dense_bytes"]


def test_a_512_cubed_narrow_band_sphere_is_a_small_fraction_of_dense(capsys):
    vol = shapekit.volume.sphere(1.0, (0, 0, 0), voxel_size=2.0 / 512, half_width=3)
    mem = vol.memory()
    dims = np.diff(vol.index_bbox, axis=0)[0] + 1
    assert np.all(dims >= 512)
    with capsys.disabled():
        print(
            f"\n  narrow-band sphere at {dims[0]}^3: tree {mem['tree_bytes'] / 1e6:.1f} MB, dense "
            f"{mem['dense_bytes'] / 1e6:.1f} MB ({100 * mem['ratio']:.1f} %)"
        )
    assert mem["tree_bytes"] < 0.25 * mem["dense_bytes"]  # measured 19 %: 3.2 MB vs 17 MB
    # It is the same level set as the sampled one.
    ijk, values = vol.active_voxels()
    pick = np.random.default_rng(5).choice(len(ijk), 2000, replace=False)
    d = np.linalg.norm(vol.index_to_world(ijk[pick]), axis=1) - 1
    assert np.max(np.abs(values[pick] - d)) < 1e-5


@pytest.mark.parametrize("vs", [0, -1, float("nan"), float("inf")])
def test_bad_voxel_size(vs, cube_quads):
    with pytest.raises(ValueError, match="voxel_size"):
        mesh_to_level_set(cube_quads, vs)
    with pytest.raises(ValueError, match="voxel_size"):
        Volume.from_dense(np.zeros((2, 2, 2)), voxel_size=vs)
    with pytest.raises(ValueError, match="voxel_size"):
        from_function(implicit.sphere(), [[-1] * 3, [1] * 3], vs)


def test_nan_is_refused(cube_quads):
    a = np.zeros((3, 3, 3))
    a[1, 2, 0] = np.nan
    with pytest.raises(ValueError, match=r"non-finite value at \(1, 2, 0\)"):
        Volume.from_dense(a)
    vol = Volume.from_dense(np.ones((3, 3, 3)))
    with pytest.raises(ValueError, match="sample point 1"):
        vol.sample([[0, 0, 0], [np.nan, 0, 0]])
    vertices, faces = cube_quads
    bad = vertices.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError):
        mesh_to_level_set((bad, faces), 0.1)
    with pytest.raises(ValueError, match="non-finite"):
        from_function(lambda x, y, z: np.where(x > 0, np.inf, x), [[-1] * 3, [1] * 3], 0.5)


def test_bad_shapes():
    with pytest.raises(ValueError, match="3-D"):
        Volume.from_dense(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="bbox"):
        from_function(implicit.sphere(), [[1] * 3, [-1] * 3], 0.1)
    with pytest.raises(ValueError, match="adaptivity"):
        Volume.from_dense(np.ones((2, 2, 2))).to_mesh(adaptivity=2)
    with pytest.raises(ValueError, match="radius"):
        implicit.sphere(radius=-1)
    with pytest.raises(ValueError, match="10 finite"):
        implicit.quadric([1, 2, 3])


def test_empty_volume():
    vol = Volume(0.1, background=1.0)
    assert vol.active_voxel_count == 0 and vol.index_bbox is None
    dense, _ = vol.to_dense()
    assert dense.shape == (0, 0, 0)
    assert vol.sample([[0, 0, 0]])[0] == 1.0
    assert vol.to_mesh().n_faces == 0


# ---------------------------------------------------------------------- CSG and level-set queries
def test_level_set_csg_of_two_spheres_matches_the_analytic_lens():
    vs, r, d = 0.04, 1.0, 1.0
    box = [[-1.5, -1.5, -1.5], [2.5, 1.5, 1.5]]
    a = from_function(implicit.sphere(r), box, vs)
    b = from_function(implicit.sphere(r, center=(d, 0, 0)), box, vs)
    lens = math.pi * (4 * r + d) * (2 * r - d) ** 2 / 12
    ball = 4 / 3 * math.pi * r**3
    inter = (a & b).to_mesh().topology()
    assert inter.is_closed and inter.genus == 0
    assert inter.signed_volume == pytest.approx(lens, rel=0.02)
    assert (a | b).to_mesh().topology().signed_volume == pytest.approx(2 * ball - lens, rel=0.02)
    assert (a - b).to_mesh().topology().signed_volume == pytest.approx(ball - lens, rel=0.02)
    # The inputs are untouched.
    assert a.to_mesh().topology().signed_volume == pytest.approx(ball, rel=0.02)


def test_csg_needs_level_sets_on_one_grid():
    a = sphere_volume(1.0, 0.05)
    with pytest.raises(ValueError, match="same grid"):
        a | sphere_volume(1.0, 0.04)
    with pytest.raises(ValueError, match="two level sets"):
        a & Volume.from_dense(np.ones((2, 2, 2)), 0.05)


def test_normals_closest_points_and_containment_on_a_sphere():
    vol = sphere_volume(1.0, 0.05)
    rng = np.random.default_rng(3)
    dirs = rng.normal(size=(500, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    pts = dirs * rng.uniform(0.92, 1.08, size=(500, 1))
    n = vol.normals(pts)
    assert np.min(np.einsum("ij,ij->i", n, dirs)) > 0.999
    # The zero crossing of the trilinear field: within a few thousandths of a voxel-size sphere.
    q = vol.closest_surface_point(pts)
    assert np.max(np.abs(np.linalg.norm(q, axis=1) - 1)) < 2e-3
    r = np.linalg.norm(pts, axis=1)
    clear = np.abs(r - 1) > 0.01  # trilinear interpolation moves the surface by ~1e-3 between voxels
    assert np.array_equal(vol.contains(pts)[clear], r[clear] < 1)


# ---------------------------------------------------------------------- filters and files
def test_offset_moves_the_sphere_surface():
    vol = sphere_volume(1.0, 0.05)
    grown = vol.offset(0.1)
    r = np.linalg.norm(grown.to_mesh().vertices, axis=1)
    assert np.median(r) == pytest.approx(1.1, abs=0.01)
    shrunk = vol.offset(-0.1)
    assert np.median(np.linalg.norm(shrunk.to_mesh().vertices, axis=1)) == pytest.approx(0.9, abs=0.01)
    assert np.median(np.linalg.norm(vol.to_mesh().vertices, axis=1)) == pytest.approx(1.0, abs=0.005)  # unchanged


def test_smoothing_rounds_a_box_and_keeps_it_closed():
    box = from_function(implicit.box((0.5, 0.5, 0.5)), [[-0.8] * 3, [0.8] * 3], 0.04)
    before = box.enclosed_volume()
    smooth = box.smoothed("mean_curvature", iterations=10)
    topo = smooth.to_mesh().topology()
    assert topo.is_closed and topo.genus == 0
    assert topo.signed_volume < before  # curvature flow shrinks the corners
    assert box.smoothed("gaussian").surface_area() < box.surface_area()
    assert box.renormalized().enclosed_volume() == pytest.approx(before, rel=0.01)
    with pytest.raises(ValueError, match="filter must be"):
        box.smoothed("bilateral")
    with pytest.raises(ValueError, match="needs a level set"):
        Volume.from_dense(np.ones((2, 2, 2))).offset(0.1)


def test_vdb_round_trip(tmp_path):
    vol = sphere_volume(1.0, 0.05)
    path = tmp_path / "sphere.vdb"
    vol.save(path, name="sphere")
    assert shapekit.volume.grid_names(path) == ["sphere"]
    back = shapekit.volume.load(path)
    assert back.grid_class == "level_set" and back.voxel_size == pytest.approx(0.05)
    assert back.active_voxel_count == vol.active_voxel_count
    ijk, values = vol.active_voxels()
    assert np.array_equal(back.values_at(ijk), values)


def test_bad_vdb_files_raise_format_errors(tmp_path):
    bad = tmp_path / "bad.vdb"
    bad.write_bytes(b"not a vdb file at all")
    with pytest.raises(shapekit.MeshFormatError, match=r"bad.vdb"):
        shapekit.volume.load(bad)
    with pytest.raises(shapekit.MeshFormatError):
        shapekit.volume.load(tmp_path / "missing.vdb")
    good = tmp_path / "good.vdb"
    sphere_volume(1.0, 0.1).save(good)
    with pytest.raises(shapekit.MeshFormatError, match="no grid named 'density'"):
        shapekit.volume.load(good, name="density")


# ---------------------------------------------------------------------- points, rays, blends
def test_points_to_level_set_is_the_union_of_spheres():
    pts = np.array([[0, 0, 0], [3, 0, 0]], float)
    vol = shapekit.volume.points_to_level_set(pts, [1.0, 0.5], voxel_size=0.05)
    assert vol.grid_class == "level_set"
    topo = vol.to_mesh().topology()
    assert topo.n_components == 2 and topo.is_closed
    assert topo.signed_volume == pytest.approx(4 / 3 * math.pi * (1 + 0.125), rel=0.03)
    assert vol.sample([[0, 0, 0.9]])[0] == pytest.approx(-0.1, abs=0.01)
    with pytest.raises(ValueError, match="radius 1"):
        shapekit.volume.points_to_level_set(pts, [1.0, -1.0], 0.05)


def test_rays_hit_the_zero_crossing():
    vol = sphere_volume(1.0, 0.05)
    rng = np.random.default_rng(4)
    dirs = rng.normal(size=(300, 3))
    hits = vol.intersect_rays(np.zeros((300, 3)) + [0, 0, 0], dirs)  # from the centre outward
    assert np.all(np.isfinite(hits.t))
    assert np.allclose(np.linalg.norm(hits.point, axis=1), 1.0, atol=5e-3)
    assert np.allclose(hits.t * np.linalg.norm(dirs, axis=1), 1.0, atol=5e-3)  # t in direction lengths
    unit = dirs / np.linalg.norm(dirs, axis=1, keepdims=True)
    assert np.min(np.einsum("ij,ij->i", hits.normal, unit)) > 0.99
    miss = vol.intersect_rays([[0, 0, 5]], [[0, 1, 0]])
    assert miss.t[0] == np.inf and np.isnan(miss.point).all()
    with pytest.raises(ValueError, match="zero direction"):
        vol.intersect_rays([[0, 0, 5]], [[0, 0, 0]])


def test_smooth_union_fills_the_crease():
    a, b = implicit.sphere(0.7, center=(-0.6, 0, 0)), implicit.sphere(0.7, center=(0.6, 0, 0))
    box = [[-1.5, -1, -1], [1.5, 1, 1]]
    sharp = from_function(implicit.union(a, b), box, 0.04).enclosed_volume()
    smooth = from_function(implicit.smooth_union(a, b, 0.3), box, 0.04)
    assert smooth.enclosed_volume() > sharp  # the fillet adds material
    assert smooth.to_mesh().topology().genus == 0
    assert (
        smooth.sample([[0, 0.45, 0]])[0] < 0 < from_function(implicit.union(a, b), box, 0.04).sample([[0, 0.45, 0]])[0]
    )


# ---------------------------------------------------------------------- bool and uint8 grids
@pytest.mark.parametrize("dtype, numpy_type", [("bool", np.bool_), ("uint8", np.uint8)])
def test_bool_and_uint8_dense_round_trip(dtype, numpy_type):
    rng = np.random.default_rng(3)
    dense = rng.integers(0, 2 if dtype == "bool" else 256, size=(9, 7, 5)).astype(numpy_type)
    vol = Volume.from_dense(dense, 0.5, (1, 2, 3), dtype=dtype)
    assert vol.dtype == dtype and vol.active_voxel_count == np.count_nonzero(dense)
    back, origin = vol.to_dense(index_bbox=[[0, 0, 0], [8, 6, 4]])
    assert back.dtype == numpy_type and np.array_equal(back, dense)
    assert np.allclose(origin, (1, 2, 3))
    ijk, values = vol.active_voxels()
    assert values.dtype == numpy_type and np.array_equal(values, dense[tuple(ijk.T)])
    # Trilinear sampling of 0/1 or 0..255, as numpy does it.
    pts = 1 + 0.5 * rng.uniform(0, 4, size=(50, 3)) + np.array([0, 1, 2])
    expected = ref.trilinear(dense.astype(float), origin, 0.5, pts, 0.0)
    assert np.allclose(vol.sample(pts), expected, atol=1e-9)
    assert vol.memory()["dense_bytes"] == np.prod(np.ptp(ijk, axis=0) + 1)  # one byte per voxel


def test_bool_and_uint8_grids_refuse_bad_values():
    with pytest.raises(ValueError, match=r"300.*\(0, 1, 0\)"):
        Volume.from_dense(np.array([[[0], [300]]]), dtype="uint8")
    with pytest.raises(ValueError, match="dtype"):
        Volume.from_dense(np.zeros((2, 2, 2)), dtype="int16")
    with pytest.raises(ValueError, match="0 or 1"):
        Volume(1.0, background=2, dtype="bool")
    occupancy = Volume.from_dense(np.ones((3, 3, 3), bool), dtype="bool")
    with pytest.raises(ValueError, match=r"needs a float volume.*bool"):
        occupancy.to_mesh()
    with pytest.raises(ValueError, match="needs a float volume"):
        occupancy | occupancy


def test_astype_and_vdb_files_of_each_type(tmp_path):
    cov = Volume.from_dense(np.arange(27, dtype=np.uint8).reshape(3, 3, 3) * 9, dtype="uint8")
    as_float = cov.astype("float")
    assert as_float.dtype == "float" and np.array_equal(as_float.to_dense()[0], cov.to_dense()[0].astype(np.float32))
    as_bool = cov.astype("bool")
    assert np.array_equal(as_bool.to_dense(index_bbox=[[0] * 3, [2] * 3])[0], cov.to_dense()[0] != 0)
    for vol in (cov, as_bool):
        path = tmp_path / f"{vol.dtype}.vdb"
        vol.save(path)
        back = shapekit.volume.load(path)
        assert back.dtype == vol.dtype and np.array_equal(back.to_dense()[0], vol.to_dense()[0])


# ---------------------------------------------------------------------- morphing
def test_morph_from_a_small_sphere_into_a_large_one_is_monotone():
    small = shapekit.volume.sphere(0.5, voxel_size=0.05)
    large = shapekit.volume.sphere(1.0, voxel_size=0.05)
    frames = list(small.morphs(large, steps=6))
    volumes = [f.marching_cubes().topology().signed_volume for f in frames]
    assert volumes[0] == pytest.approx(small.marching_cubes().topology().signed_volume, rel=1e-12)
    assert all(b > a for a, b in zip(volumes, volumes[1:]))
    end = frames[-1].marching_cubes()
    assert np.max(np.abs(large.sample(end.vertices))) < 0.05  # within a voxel of the target
    # And back: shrinking monotonically.
    volumes = [f.marching_cubes().topology().signed_volume for f in large.morphs(small, steps=4)]
    assert all(b < a for a, b in zip(volumes, volumes[1:]))


def test_morph_t_is_the_fraction_of_the_way():
    box = from_function(implicit.box((0.6, 0.6, 0.6)), [[-1.2] * 3, [1.2] * 3], 0.05)
    ball = sphere_volume(0.8, 0.05)
    assert box.morph(ball, 0.0).active_voxel_count == box.active_voxel_count
    start = box.morph(ball, 0.0)
    assert np.array_equal(start.values_at(box.active_voxels()[0]), box.active_voxels()[1])
    end = box.morph(ball, 1.0).marching_cubes()
    assert np.max(np.abs(ball.sample(end.vertices))) < 0.05
    assert end.topology().genus == 0 and end.topology().is_closed
    with pytest.raises(ValueError, match="t must be in"):
        box.morph(ball, 1.5)
    with pytest.raises(ValueError, match="two level sets"):
        box.morph(box.astype("uint8"), 0.5)


@pytest.mark.serial  # timed: run alone
def test_unbounded_offsets_and_morph_durations_finish_at_once():
    """offset(1e6) once took minutes (2e7 filter passes), morph(duration=1e9) 2e9 advection
    steps: a dilation that cannot fit raises MemoryError before any work, an erosion past the
    shape's half extent stops there (nothing is left either way), and advection stops 40 time
    units after the surfaces meet, where the result no longer changes."""
    import time

    vol = sphere_volume(1.0, 0.05)
    # CPU seconds, which a loaded machine inflates far less than wall time: ~7 s here, where the
    # unbounded calls ran for minutes to hours.
    start = time.process_time()
    with pytest.raises(MemoryError, match=r"Volume\.offset"):
        vol.offset(1e6)
    gone = vol.offset(-1e6)
    assert gone.to_mesh().n_faces == 0 and vol.offset(-0.5).to_mesh().n_faces > 0
    small = shapekit.volume.sphere(0.5, voxel_size=0.05)
    settled = small.morph(vol, duration=1e9)
    assert time.process_time() - start < 60
    assert np.max(np.abs(vol.sample(settled.marching_cubes().vertices))) < 0.05
    assert np.array_equal(settled.active_voxels()[1], small.morph(vol, duration=80.0).active_voxels()[1])
    frames = list(small.morphs(vol, steps=3, duration=1e12))
    assert np.max(np.abs(vol.sample(frames[-1].marching_cubes().vertices))) < 0.05
    with pytest.raises(ValueError, match="duration"):
        small.morph(vol, duration=math.inf)


def test_to_mesh_is_wound_outward_for_every_grid_class():
    # OpenVDB inverts its winding for grids that are not level sets; the mesh must not.
    x = np.linspace(-1.5, 1.5, 40)
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    d = np.sqrt(X * X + Y * Y + Z * Z) - 1
    for grid_class, background in (("unknown", 5.0), ("fog", 5.0), ("level_set", 0.3)):
        vol = Volume.from_dense(d, voxel_size=x[1] - x[0], background=background, grid_class=grid_class)
        assert vol.to_mesh().topology().signed_volume == pytest.approx(4 / 3 * math.pi, rel=0.02), grid_class


def test_intersect_rays_from_a_far_origin_returns():
    # Once an endless loop, deaf to Ctrl-C: OpenVDB's DDA stepping int32 indices from 1e15.
    out = run_isolated(
        """
        import numpy as np
        from shapekit import volume
        vol = volume.sphere(1.0, voxel_size=0.1)
        hits = vol.intersect_rays([[0, 0, 1e15], [0, 0, 3], [5, 5, 1e15]], [[0, 0, -1], [0, 0, -1], [0, 0, -1]])
        assert abs(hits.t[0] - (1e15 - 1)) < 1.0, hits.t
        assert abs(hits.t[1] - 2) < 0.01, hits.t
        assert np.isinf(hits.t[2]), hits.t
        assert np.allclose(hits.point[0], [0, 0, 1], atol=0.01), hits.point
        print("ok")
    """,
        timeout=60,
    )
    assert out.strip() == "ok"


def test_intersect_rays_normals_match_volume_normals():
    vol = volume_module().sphere(1.0, voxel_size=0.1)
    o = np.array([[0, 0, 3.0], [0.3, 0.2, 3.0], [3.0, 0.1, 0.05]])
    d = np.array([[0, 0, -1.0], [0, 0, -1.0], [-1.0, 0, 0]])
    hits = vol.intersect_rays(o, d)
    expected = vol.normals(hits.point)
    assert np.allclose(hits.normal, expected, atol=1e-9)
    # At the pole the exact normal is +z: within half a degree (OpenVDB's own was ~4 degrees off).
    assert np.degrees(np.arccos(hits.normal[0] @ [0, 0, 1])) < 0.5


def volume_module():
    from shapekit import volume

    return volume


def test_level_sets_far_from_the_origin():
    from shapekit import primitives

    cube = primitives.box((1.0, 1.0, 1.0), center=(5e6, 0, 0))
    # OpenVDB's mesh-to-volume takes float index coordinates: 5e8 voxels out, the cube collapsed
    # to 0.0018 of its volume before the mesh was voxelized relative to its own centre.
    vol = mesh_to_level_set(cube, 0.01, method="openvdb")
    assert vol.enclosed_volume() == pytest.approx(1.0, rel=0.02)
    # 2.5e9 voxels out is beyond OpenVDB's int32 coordinates: refused, not wrapped to 0 voxels.
    for method in ("exact", "openvdb"):
        with pytest.raises(ValueError, match="32-bit coordinates"):
            mesh_to_level_set(cube, 0.002, method=method)


def test_values_at_refuses_fractional_and_out_of_range_indices():
    vol = volume_module().sphere(1.0, voxel_size=0.1)
    assert vol.values_at([[0, 0, 0]])[0] < 0
    assert vol.values_at(np.array([[0.0, 0.0, 0.0]]))[0] < 0
    with pytest.raises(ValueError, match="whole numbers"):
        vol.values_at([[0.5, 0, 0]])
    with pytest.raises(ValueError, match="32-bit"):
        vol.values_at([[2**32, 0, 0]])


def test_memory_estimate_refuses_before_building():
    from shapekit import primitives

    sphere = primitives.icosphere(3)
    with pytest.raises(MemoryError, match=r"about .* GiB .* limit of 0.001 GiB"):
        mesh_to_level_set(sphere, 0.001, max_memory=2**30 * 0.001)
    with pytest.raises(MemoryError, match="limit"):
        volume_module().sphere(1.0, voxel_size=1e-4, max_memory=1e8)
    # Within the limit the same call goes through.
    assert mesh_to_level_set(sphere, 0.1, max_memory=1e8).active_voxel_count > 0


def test_cli_voxelize_with_a_tiny_voxel_size_fails_cleanly(tmp_path):
    from shapekit import primitives

    path = tmp_path / "sphere.obj"
    shapekit.save(primitives.icosphere(2), path)
    out = run_isolated(
        f"""
        import subprocess, sys
        done = subprocess.run([sys.executable, "-m", "shapekit", "voxelize", {str(path)!r}, "--voxel-size", "1e-12"],
                              capture_output=True, text=True, timeout=60)
        print(done.returncode)
        print(done.stderr + done.stdout)
    """,
        timeout=90,
    )
    code, message = out.split("\n", 1)
    assert int(code) > 0, out
    assert "32-bit coordinates" in message or "MemoryError" in message or "memory" in message, message


def test_marching_cubes_default_isovalue_for_occupancy():
    from shapekit import primitives

    occupancy = volume_module().mesh_to_occupancy(primitives.icosphere(3), 0.1)
    mesh = occupancy.marching_cubes()
    assert mesh.n_faces > 0
    dense = np.zeros((8, 8, 8), np.uint8)
    dense[2:6, 2:6, 2:6] = 255
    vertices, triangles = volume_module().marching_cubes(dense)
    assert len(triangles) > 0 and np.allclose(vertices.min(0), 1.5)


def test_voxel_sizes_below_openvdbs_smallest_scale_are_explained():
    with pytest.raises(ValueError, match=r"voxel_size 1e-05 is below 1\.44.*e-05.*scale the input up"):
        Volume(1e-5)
    assert Volume(2e-5).voxel_size == pytest.approx(2e-5)


def test_memory_estimate_follows_an_address_space_limit():
    # Past the estimate (max_memory=inf) OpenVDB's own allocation failures abort the process (a
    # bad_alloc escapes one of its destructors), so the default limit must see `ulimit -v`.
    out = run_isolated(
        """
        import resource
        from shapekit import primitives, volume
        sphere = primitives.icosphere(3)
        with open("/proc/self/status") as status:
            used = next(int(line.split()[1]) * 1024 for line in status if line.startswith("VmSize"))
        resource.setrlimit(resource.RLIMIT_AS, (used + 2**30, resource.RLIM_INFINITY))
        try:
            volume.mesh_to_level_set(sphere, 0.0005)
        except MemoryError as error:
            print(error)
        print(volume.mesh_to_level_set(sphere, 0.05).active_voxel_count > 0)
    """,
        timeout=300,
    )
    message, small = out.strip().splitlines()
    assert "mesh_to_level_set" in message and re.search(r"limit of 0\.[45]\d* GiB", message), out
    assert small == "True"


def test_allocation_failure_in_the_core_is_a_memory_error_naming_the_operation():
    # A std::bad_alloc in shapekit's own C++ code becomes a MemoryError naming the Python call.
    out = run_isolated(
        """
        import resource
        from shapekit import raster
        with open("/proc/self/status") as status:
            used = next(int(line.split()[1]) * 1024 for line in status if line.startswith("VmSize"))
        resource.setrlimit(resource.RLIMIT_AS, (used + 2**29, resource.RLIM_INFINITY))
        try:
            raster.line_pixels((0, 0), (2**27 - 2, 0))  # 1 GiB of pixel pairs
        except MemoryError as error:
            print(error)
    """,
        timeout=120,
    )
    assert "out of memory in shapekit.raster.line_pixels" in out, out
