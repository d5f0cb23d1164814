"""shapekit.volume.from_mesh: level sets, unsigned distances, occupancy, coverage, surface voxels
and dense exact signed distances of meshes (the rest of the volume area: tests/test_volume.py)."""

import math

import numpy as np
import pytest

import shapekit
from conftest import grid, icosphere, shared_path
from shapekit.reference import volume as ref
from shapekit.volume import mesh_to_level_set, mesh_to_unsigned_distance


def _csr(faces):
    f = np.asarray(faces)
    return np.arange(0, f.size + 1, f.shape[1]), f.reshape(-1)


# ---------------------------------------------------------------------- level sets of meshes
def test_mesh_to_level_set_of_an_icosphere_matches_the_sphere_distance():
    vertices, faces = icosphere(4)
    mesh = shapekit.Mesh(vertices, faces)
    vs = 0.04
    vol = mesh_to_level_set(mesh, vs, half_width=3)
    ijk, values = vol.active_voxels()
    d_sphere = np.linalg.norm(vol.index_to_world(ijk), axis=1) - 1.0
    # The mesh lies within `sag` of the sphere (the deepest point of a face is its plane's foot),
    # so distances to the mesh and to the sphere differ by at most sag; float32 adds ~1e-6.
    normals = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])
    plane = np.abs(np.einsum("ij,ij->i", normals / np.linalg.norm(normals, axis=1)[:, None], vertices[faces[:, 0]]))
    sag = 1.0 - plane.min()
    band = np.abs(values) < vol.background - 1e-6
    assert band.sum() > 1000
    # OpenVDB computes exact distances in the voxels next to the surface (measured: to float32
    # up to 1.5 voxels away) and propagates the rest of the band by sweeping (measured: up to
    # 0.16 voxel off at 2-2.5 voxels). The bound is half a voxel diagonal (0.87 voxel).
    near = band & (np.abs(d_sphere) < 1.4 * vs - sag)
    assert np.max(np.abs(values[near] - d_sphere[near])) < sag + 1e-5
    assert np.max(np.abs(values[band] - d_sphere[band])) < sag + 0.25 * vs


@pytest.mark.parametrize("name", ["bunny.off", "cube.off"])
def test_mesh_to_level_set_matches_brute_force(name):
    mesh = shapekit.load(shared_path("meshes", name))
    if not mesh.topology().is_closed:
        pytest.skip(f"{name} is not closed")
    extent = np.ptp(mesh.vertices, axis=0).max()
    vs = extent / 48
    vol = mesh_to_level_set(mesh, vs, half_width=3)
    ijk, values = vol.active_voxels()
    rng = np.random.default_rng(1)
    pick = rng.choice(len(ijk), size=min(400, len(ijk)), replace=False)
    tris = ref.triangulate(mesh.face_offsets, mesh.face_indices)
    expected = ref.signed_distance(vol.index_to_world(ijk[pick]), mesh.vertices, tris)
    got = values[pick]
    # Exact (float32) within 1.4 voxels of the surface, swept (a quarter voxel) beyond: see
    # the icosphere test.
    # Measured on bunny at 48 voxels: the median near voxel is exact to float32, the 90th
    # percentile 4 % of a voxel off, the worst (creases, thin ears) 0.2 voxel.
    near = np.abs(expected) < 1.4 * vs
    assert near.sum() > 100
    assert np.median(np.abs(got[near] - expected[near])) < 1e-4 * vs
    assert np.percentile(np.abs(got[near] - expected[near]), 90) < 0.1 * vs
    inband = np.abs(expected) < vol.background * 0.95
    assert np.max(np.abs(got[inband] - expected[inband])) < 0.5 * math.sqrt(3) * vs  # half a voxel diagonal
    # The sign is right everywhere away from the surface.
    away = np.abs(expected) > 0.5 * vs
    assert np.all(np.sign(got[away]) == np.sign(expected[away]))


def test_exact_band_keeps_the_voxels_on_the_surface():
    # Voxel centres on a lattice-aligned cube's faces lie at distance 0 from the triangle that
    # bounds their query (the neighbouring voxel's closest one); they stay in the band, stored a
    # millionth of a voxel inside, and the enclosed volume is the cube's.
    cube = shapekit.primitives.box(1.0, center=(0.5, 0.5, 0.5))
    level_set = mesh_to_level_set(cube, voxel_size=0.05, half_width=3)
    ijk, values = level_set.active_voxels()
    centres = 0.05 * ijk
    within = np.all((centres >= 0) & (centres <= 1), axis=1)
    on_faces = within & np.any(np.isclose(centres, 0) | np.isclose(centres, 1), axis=1)
    assert on_faces.sum() == 6 * 21**2 - 12 * 21 + 8  # the 21 x 21 centres of each face, shared ones once
    np.testing.assert_array_equal(values[on_faces], np.float32(-1e-6 * 0.05))
    assert level_set.enclosed_volume() == pytest.approx(1.0, rel=1e-6)


def test_checked_mode_runs_the_brute_force_distance(cube_quads):
    vertices, faces = cube_quads
    with shapekit.checked():
        vol = mesh_to_level_set((vertices, faces), 0.1)
        vol.sample(np.random.default_rng(0).uniform(-0.5, 1.5, (200, 3)))
    assert vol.active_voxel_count > 0


def test_cube_quads_level_set_sign_and_value(cube_quads):
    vertices, faces = cube_quads
    vol = mesh_to_level_set((vertices, faces), 0.05, half_width=4)
    v = vol.sample([[0.5, 0.5, 0.5], [0.5, 0.5, 0.9], [0.5, 0.5, 1.1], [3, 3, 3]])
    assert v[0] == pytest.approx(-vol.background)
    assert v[1] == pytest.approx(-0.1, abs=1e-5)
    assert v[2] == pytest.approx(0.1, abs=1e-5)
    assert v[3] == pytest.approx(vol.background)


def test_unsigned_distance_of_an_open_grid():
    from conftest import grid

    vertices, faces = grid(10, 10)
    vol = mesh_to_unsigned_distance((vertices, faces), 0.25, band_width=3)
    pts = np.array([[5, 5, 0.5], [5, 5, -0.5], [5.1, 4.9, 0.3]])
    assert np.allclose(vol.sample(pts), [0.5, 0.5, 0.3], atol=1e-5)
    _, values = vol.active_voxels()
    assert values.min() >= 0


# ---------------------------------------------------------------------- bad input
def test_open_mesh_is_refused_for_a_signed_level_set():
    from conftest import grid

    with pytest.raises(ValueError, match=r"closed mesh.*mesh_to_unsigned_distance"):
        mesh_to_level_set(grid(3, 3), 0.1)


# ---------------------------------------------------------------------- surface voxelization
def test_surface_voxels_of_a_triangle_are_the_cubes_it_meets():
    # Index space: the triangle x, y >= 0, x + y <= 2 at z = 0.25 meets cube (i, j, 0) (side 1
    # around (i, j, 0)) exactly when 0 <= i, j <= 2 and (i - 1/2) + (j - 1/2) <= 2 (a corner
    # touching counts).
    vs = 0.5
    tri = (np.array([[0, 0, 0.25], [2, 0, 0.25], [0, 2, 0.25]]) * vs, np.array([[0, 1, 2]]))
    got = shapekit.volume.mesh_to_surface_voxels(tri, vs)
    expected = [(i, j, 0) for i in range(3) for j in range(3) if i + j <= 3]
    assert got.dtype == np.int32 and got.tolist() == [list(e) for e in expected]


def test_surface_voxels_match_the_clipping_reference():
    vertices, faces = icosphere(2)
    for vs, origin in ((0.13, (0.011, -0.023, 0.037)), (0.31, (0.1, 0.2, -0.05))):
        got = shapekit.volume.mesh_to_surface_voxels((vertices, faces), vs, origin)
        expected = ref.surface_voxels(vertices, faces, vs, origin)
        assert len(got) > 50 and np.array_equal(got, expected)
    # An open surface, and a large quad (fan-triangulated): only its plane's voxels are visited.
    v, f = grid(5, 4)
    v = v * 3.7 + np.array([0.02, 0.03, 0.0])
    v[:, 2] = 0.3 * np.sin(v[:, 0]) + 0.11
    got = shapekit.volume.mesh_to_surface_voxels((v, f), 0.4)
    assert np.array_equal(got, ref.surface_voxels(v, ref.triangulate(*_csr(f)), 0.4))
    square = (np.array([[0.1, 0.1, 0.3], [40.1, 0.1, 0.3], [40.1, 40.1, 0.3], [0.1, 40.1, 0.3]]), [[0, 1, 2, 3]])
    got = shapekit.volume.mesh_to_surface_voxels(square, 0.1)
    assert len(got) == 401**2 and set(got[:, 2].tolist()) == {3}


def test_surface_voxels_far_apart_are_collected_without_a_box_bitmap():
    # Two small triangles 2000 voxels apart: their box (8e9 voxels) is past the bitmap.
    t = np.array([[0.1, 0.2, 0.3], [2.4, 0.6, 0.9], [0.5, 2.2, 1.7]])
    vertices = np.concatenate([t, t + 2000.0])
    faces = np.array([[0, 1, 2], [3, 4, 5]])
    got = shapekit.volume.mesh_to_surface_voxels((vertices, faces), 1.0)
    assert np.array_equal(got, ref.surface_voxels(vertices, faces, 1.0))
    assert np.array_equal(got[len(got) // 2 :], got[: len(got) // 2] + 2000)


def test_surface_voxels_equal_open3d_voxel_grid():
    o3d = pytest.importorskip("open3d")
    mesh = shapekit.load(shared_path("meshes", "bunny.off"))
    v = np.asarray(mesh.vertices, float)
    tris = ref.triangulate(mesh.face_offsets, mesh.face_indices)
    vs = float(np.ptp(v, axis=0).max()) / 64
    legacy = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(v), o3d.utility.Vector3iVector(tris))
    grid_o3d = o3d.geometry.VoxelGrid.create_from_triangle_mesh(legacy, vs)
    theirs = {tuple(x.grid_index) for x in grid_o3d.get_voxels()}
    ours = shapekit.volume.mesh_to_surface_voxels(mesh, vs, np.asarray(grid_o3d.origin) + vs / 2)
    assert len(ours) == len({tuple(x) for x in ours.tolist()}) > 5000
    assert {tuple(x) for x in ours.tolist()} == theirs


def test_surface_voxels_contain_trimesh_subdivision_voxels():
    trimesh = pytest.importorskip("trimesh")
    vertices, faces = icosphere(3)
    vs = 0.071
    grid_tm = trimesh.voxel.creation.voxelize_subdivide(trimesh.Trimesh(vertices, faces, process=False), vs)
    # trimesh rounds the vertices of a finely subdivided copy to the lattice voxel_size * (i, j, k):
    # each of its voxels holds a surface point, so it is among ours, which also have the cubes
    # an edge only grazes between subdivision vertices.
    theirs = {tuple(x) for x in np.round(grid_tm.points / vs).astype(int).tolist()}
    ours = {tuple(x) for x in shapekit.volume.mesh_to_surface_voxels((vertices, faces), vs).tolist()}
    assert len(theirs) > 1000 and theirs <= ours and len(ours) <= 1.5 * len(theirs)


def test_surface_voxels_bad_input_names_it():
    vertices, faces = icosphere(1)
    bad = vertices.copy()
    bad[7, 1] = np.nan
    with pytest.raises(ValueError, match="7"):
        shapekit.volume.mesh_to_surface_voxels((bad, faces), 0.1)
    with pytest.raises(ValueError, match="voxel_size"):
        shapekit.volume.mesh_to_surface_voxels((vertices, faces), 0.0)
    with pytest.raises(ValueError, match="origin"):
        shapekit.volume.mesh_to_surface_voxels((vertices, faces), 0.1, (0, np.inf, 0))
    with pytest.raises(ValueError, match="voxel index"):
        shapekit.volume.mesh_to_surface_voxels((vertices, faces), 1e-12)


# ---------------------------------------------------------------------- solid voxelization
def test_occupancy_of_a_shared_mesh_matches_the_winding_number():
    mesh = shapekit.load(shared_path("meshes", "bunny.off"))
    vs = float(np.ptp(mesh.vertices, axis=0).max()) / 40
    occ = shapekit.volume.mesh_to_occupancy(mesh, vs)
    assert occ.dtype == "bool"
    dense, origin = occ.to_dense(padding=1)
    g = np.stack(np.meshgrid(*[np.arange(n) for n in dense.shape], indexing="ij"), -1).reshape(-1, 3)
    rng = np.random.default_rng(5)
    pick = rng.choice(len(g), 3000, replace=False)
    centres = origin + vs * g[pick]
    tris = ref.triangulate(mesh.face_offsets, mesh.face_indices)
    inside = ref.winding_number(centres, mesh.vertices, tris) > 0.5
    wrong = dense.reshape(-1)[pick] != inside
    # Disagreements only where OpenVDB's distance is off near the surface (measured on bunny:
    # 10 of 3000 centres, all within 0.11 voxel of it; the level set's worst is 0.34 voxel).
    assert wrong.sum() < 0.01 * len(pick)
    assert np.all(ref.point_triangle_distance(centres[wrong], mesh.vertices, tris) < 0.35 * vs)
    # Volume of the occupied voxels vs the mesh volume (the surface cuts ~1 voxel layer).
    volume = mesh.topology().signed_volume
    assert dense.sum() * vs**3 == pytest.approx(volume, rel=0.03)


def test_occupancy_of_a_lattice_aligned_cube_keeps_its_surface_centres(cube_quads):
    # Every corner, edge and face of the cube lies on voxel centres: the centres on the surface
    # count inside, each exactly once although the column lines run along shared edges.
    vertices, faces = cube_quads
    for vs, shift in ((0.25, (0, 0, 0)), (0.125, (0.5, -0.25, 1.0))):
        occ = shapekit.volume.mesh_to_occupancy((vertices + shift, faces), vs)
        dense, origin = occ.to_dense()
        n = round(1 / vs) + 1
        assert dense.shape == (n, n, n) and dense.all()
        assert np.allclose(origin, shift)
        assert occ.active_voxel_count == n**3


def test_occupancy_of_a_torus_is_the_winding_number_at_every_centre():
    torus = shapekit.primitives.torus(1.0, 0.35, 40)
    vs = 0.061
    occ = shapekit.volume.mesh_to_occupancy(torus, vs)
    lo = np.floor(torus.vertices.min(axis=0) / vs).astype(int) - 1
    hi = np.ceil(torus.vertices.max(axis=0) / vs).astype(int) + 1
    dense, origin = occ.to_dense(np.array([lo, hi]))
    centres = origin + vs * np.indices(dense.shape).reshape(3, -1).T
    tris = ref.triangulate(torus.face_offsets, torus.face_indices)
    inside = ref.winding_number(centres, torus.vertices, tris) > 0.5
    assert inside.sum() > 5000 and np.array_equal(dense.reshape(-1), inside)


def test_occupancy_stores_the_inside_as_tiles(capsys):
    big = shapekit.primitives.icosphere(5)
    occ = shapekit.volume.mesh_to_occupancy(big, 2 / 256)
    mem = occ.memory()
    with capsys.disabled():
        print(
            f"\n   occupancy of a sphere at 256^3: tree {mem['tree_bytes'] / 1e6:.2f} MB, dense bool "
            f"{mem['dense_bytes'] / 1e6:.1f} MB ({mem['active_voxels']} occupied voxels)"
        )
    assert mem["active_voxels"] * (2 / 256) ** 3 == pytest.approx(big.topology().signed_volume, rel=0.01)
    assert mem["tree_bytes"] < 0.25 * mem["dense_bytes"]  # measured 19 %: 3.2 MB vs 17 MB


def test_coverage_of_a_box_is_its_exact_voxel_fractions():
    # A box from 0.3 to 0.7 on voxel size 0.1: its faces cut the voxels centred on 0.3 and 0.7
    # in half, edges leave a quarter and corners an eighth.
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
    faces = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
    box = shapekit.Mesh(0.3 + 0.4 * v, faces)
    cov = shapekit.volume.mesh_to_coverage(box, 0.1, supersample=4)
    assert cov.dtype == "uint8"
    values = cov.values_at([[5, 5, 5], [3, 5, 5], [3, 3, 5], [3, 3, 3], [7, 7, 7], [2, 5, 5], [8, 5, 5]])
    assert values.tolist() == [255, 128, 64, 32, 32, 0, 0]
    dense, _ = cov.to_dense()
    assert dense.astype(float).sum() / 255 * 0.1**3 == pytest.approx(0.4**3, rel=0.01)


def test_coverage_of_a_sphere_sums_to_its_volume():
    sphere = shapekit.primitives.icosphere(5)
    vs = 0.05
    cov = shapekit.volume.mesh_to_coverage(sphere, vs)
    dense, _ = cov.to_dense()
    assert dense.astype(float).sum() / 255 * vs**3 == pytest.approx(sphere.topology().signed_volume, rel=2e-3)
    # Partial voxels sit at the surface: their centres within half a voxel diagonal of it.
    ijk, values = cov.active_voxels()
    r = np.linalg.norm(cov.index_to_world(ijk), axis=1)
    partial = (values > 0) & (values < 255)
    assert np.all(np.abs(r[partial] - 1) < 0.87 * vs + 1e-3)
    assert cov.contains([[0, 0, 0.9], [0, 0, 1.1]]).tolist() == [True, False]


def test_voxelization_refuses_open_meshes():
    mesh = shapekit.load(shared_path("meshes", "halftunnel.off"))
    with pytest.raises(ValueError, match="closed mesh"):
        shapekit.volume.mesh_to_occupancy(mesh, 0.1)
    with pytest.raises(ValueError, match="supersample"):
        shapekit.volume.mesh_to_coverage(shapekit.primitives.icosphere(2), 0.1, supersample=0)


# ---------------------------------------------------------------------- dense exact SDF
def box_sdf(points, lo, hi):
    """Exact signed distance to an axis-aligned box."""
    c, h = (lo + hi) / 2, (hi - lo) / 2
    q = np.abs(points - c) - h
    return np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0)


def test_dense_sdf_of_the_cube_is_the_exact_box_distance(cube_quads):
    vertices, faces = cube_quads
    array, origin = shapekit.volume.mesh_to_dense_sdf((vertices, faces), 0.1, padding=4)
    assert array.shape == (19, 19, 19) and array.dtype == np.float32
    np.testing.assert_allclose(origin, [-0.4, -0.4, -0.4])
    g = origin + 0.1 * np.indices(array.shape).reshape(3, -1).T
    np.testing.assert_allclose(array.reshape(-1), box_sdf(g, np.zeros(3), np.ones(3)), atol=1e-6)


@pytest.mark.parametrize("name", ["bunny.off", "rocker-arm.obj", "fertility.off"])
def test_dense_sdf_of_shared_meshes_matches_brute_force_and_winding(name):
    mesh = shapekit.load(shared_path("meshes", name))
    vs = float(np.ptp(mesh.vertices, axis=0).max()) / 24
    array, origin = shapekit.volume.mesh_to_dense_sdf(mesh, vs, padding=2)
    g = origin + vs * np.indices(array.shape).reshape(3, -1).T
    values = array.reshape(-1)
    tris = ref.triangulate(mesh.face_offsets, mesh.face_indices)
    pick = np.random.default_rng(2).choice(len(g), 300, replace=False)
    expected = ref.signed_distance(g[pick], mesh.vertices, tris)
    # Exact to float32 everywhere, not only in a band.
    np.testing.assert_allclose(values[pick], expected, atol=2e-6 * np.abs(mesh.vertices).max())
    # Every voxel's sign agrees with the winding number (the pseudonormal test is exact).
    inside = shapekit.RayScene()
    inside.add_mesh(mesh)
    w = inside.winding_number(g)
    assert np.array_equal(values < 0, w > 0.5)


def test_dense_sdf_agrees_with_the_narrow_band():
    mesh = shapekit.primitives.icosphere(3)
    vs = 0.05
    array, _origin = shapekit.volume.mesh_to_dense_sdf(mesh, vs, index_bbox=[[-30, -30, -30], [30, 30, 30]])
    band = mesh_to_level_set(mesh, vs, half_width=3)
    ijk, values = band.active_voxels()
    dense_at_band = array[tuple((ijk + 30).T)]
    near = np.abs(values) < 1.4 * vs
    np.testing.assert_allclose(dense_at_band[near], values[near], atol=1e-5)
    assert np.array_equal(np.sign(dense_at_band[np.abs(values) > 0.5 * vs]), np.sign(values[np.abs(values) > 0.5 * vs]))


@pytest.mark.parametrize("half_width", [1.0, 1.2, 2.0, 3.0, 4.5])
def test_exact_band_holds_every_voxel_within_half_width(half_width):
    # The band's candidates are a dilation of the voxels the faces pass through, as small as the
    # bound allows: every voxel the dense exact SDF puts within half_width voxels must be there
    # (one 18-neighbour step fewer loses voxels at half widths 2 and 3).
    mesh = shapekit.load(shared_path("meshes", "bunny.off"))
    vs = float(np.ptp(mesh.vertices, axis=0).max()) / 40
    band = mesh_to_level_set(mesh, vs, half_width=half_width)
    lo, hi = band.index_bbox
    dense, _origin = shapekit.volume.mesh_to_dense_sdf(mesh, vs, index_bbox=[lo - 1, hi + 1])
    within = np.argwhere(np.abs(dense) < (half_width - 1e-4) * vs) + (lo - 1)
    ijk, values = band.active_voxels()
    active = {tuple(v) for v in ijk.tolist()}
    missing = [tuple(v) for v in within.tolist() if tuple(v) not in active]
    assert not missing, f"{len(missing)} voxels within the band are not in it, first {missing[:3]}"
    assert np.all(np.abs(values) < half_width * vs)


def test_dense_sdf_refuses_open_meshes_and_bad_boxes(cube_quads):
    vertices, faces = cube_quads
    with pytest.raises(ValueError, match=r"closed|boundary|open"):
        shapekit.volume.mesh_to_dense_sdf((vertices, faces[:5]), 0.1)
    with pytest.raises(ValueError, match="empty"):
        shapekit.volume.mesh_to_dense_sdf((vertices, faces), 0.1, index_bbox=[[0, 0, 0], [-1, 0, 0]])
    with pytest.raises(ValueError, match="padding"):
        shapekit.volume.mesh_to_dense_sdf((vertices, faces), 0.1, padding=-1)
    with pytest.raises(ValueError, match="padding"):
        shapekit.volume.mesh_to_dense_sdf((vertices, faces), 0.1, padding="x")
    with pytest.raises(ValueError, match=r"index_bbox must be \(2, 3\)"):
        shapekit.volume.mesh_to_dense_sdf((vertices, faces), 0.1, index_bbox=[[0, 0], [1, 1]])
    with pytest.raises(ValueError, match="voxel_size"):
        shapekit.volume.mesh_to_dense_sdf((vertices, faces), 0.0)


def test_checked_mode_compares_the_dense_sdf_with_brute_force(cube_quads):
    vertices, faces = cube_quads
    with shapekit.checked():
        array, _ = shapekit.volume.mesh_to_dense_sdf((vertices, faces), 0.25)
    assert array.min() == pytest.approx(-0.5, abs=1e-6)


@pytest.mark.parametrize("name, resolution", [("fertility.off", 40), ("bunny.off", 48), ("rocker-arm.obj", 24)])
def test_exact_band_is_exact_with_the_winding_numbers_sign(name, resolution):
    # Exact distances and signs on every band voxel (the pseudonormal sign is exact for closed
    # meshes without self-intersections; a fan-triangulated spot control mesh has 26
    # intersecting face pairs, where no sign rule can be right everywhere).
    mesh = shapekit.load(shared_path("meshes", name))
    tri = shapekit.Mesh(mesh.vertices, ref.triangulate(mesh.face_offsets, mesh.face_indices))
    vs = float(np.ptp(mesh.vertices, axis=0).max()) / resolution
    vol = mesh_to_level_set(tri, vs, half_width=3)
    ijk, values = vol.active_voxels()
    centres = vol.index_to_world(ijk)
    tris = tri.face_indices.reshape(-1, 3)
    pick = np.random.default_rng(3).choice(len(ijk), size=min(600, len(ijk)), replace=False)
    np.testing.assert_allclose(
        values[pick], ref.signed_distance(centres[pick], tri.vertices, tris), atol=1e-6 * vs * resolution
    )
    scene = shapekit.RayScene()
    scene.add_mesh(tri)
    inside = scene.winding_number(centres) > 0.5
    assert np.array_equal(values < 0, inside)
    # The band holds exactly the voxels within half_width voxels of the surface.
    assert np.all(np.abs(values) < 3 * vs)
    openvdb = mesh_to_level_set(tri, vs, half_width=3, method="openvdb")
    assert abs(openvdb.active_voxel_count - vol.active_voxel_count) < 0.01 * vol.active_voxel_count


def test_level_set_method_is_checked(cube_quads):
    with pytest.raises(ValueError, match="method"):
        mesh_to_level_set(cube_quads, 0.1, method="fast")
