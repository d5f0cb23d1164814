"""Round trips through trimesh, meshio, Open3D and PyVista: topology and geometry preserved."""

import warnings

import numpy as np
import pytest

import shapekit
from conftest import shared_path
from shapekit import interop
from shapekit.primitives import icosphere

CUBE_VERTICES = np.array(
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float
)
CUBE_FACES = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]


def mixed_mesh():
    """A closed mesh of a pentagon, triangles and quads in interleaved order (a pentagonal prism
    with its top fanned): exercises polygon blocks and face order."""
    angles = np.linspace(0, 2 * np.pi, 6)[:-1]
    ring = np.stack([np.cos(angles), np.sin(angles), np.zeros(5)], axis=1)
    vertices = np.vstack([ring, ring + [0, 0, 1], [[0, 0, 1]]])
    faces = [[4, 3, 2, 1, 0]]
    for i in range(5):
        j = (i + 1) % 5
        faces.append([5 + i, 5 + j, 10])  # top fan triangle
        faces.append([i, j, 5 + j, 5 + i])  # side quad
    return shapekit.Mesh(vertices, faces)


def assert_same(a: shapekit.Mesh, b: shapekit.Mesh, exact_faces: bool = True):
    """Same vertices, surface, genus and volume; with exact_faces the same faces too (else, after
    triangulation, more edges)."""
    ta, tb = a.topology(), b.topology()
    assert (ta.n_vertices, ta.genus, ta.is_closed, ta.n_boundary_loops, ta.euler_characteristic) == (
        tb.n_vertices,
        tb.genus,
        tb.is_closed,
        tb.n_boundary_loops,
        tb.euler_characteristic,
    )
    assert ta.signed_volume == pytest.approx(tb.signed_volume, rel=1e-12) if ta.signed_volume else True
    assert ta.area == pytest.approx(tb.area, rel=1e-12)
    np.testing.assert_array_equal(a.vertices[: a.n_stored_vertices], b.vertices[: b.n_stored_vertices])
    if exact_faces:
        assert ta.n_edges == tb.n_edges
        for x, y in zip(a.stored_faces(), b.stored_faces()):
            np.testing.assert_array_equal(x, y)


# ------------------------------------------------------------------------------ trimesh


def test_trimesh_round_trip_and_peer_agreement():
    trimesh = pytest.importorskip("trimesh")
    ball = icosphere(3)
    tm = ball.to_trimesh()
    assert isinstance(tm, trimesh.Trimesh)
    assert tm.is_watertight and tm.volume == pytest.approx(ball.topology().signed_volume, rel=1e-12)
    assert tm.euler_number == ball.topology().euler_characteristic
    assert_same(shapekit.Mesh.from_trimesh(tm), ball)


def test_trimesh_shares_vertices_unless_copied():
    pytest.importorskip("trimesh")
    ball = icosphere(1)
    assert np.shares_memory(np.asarray(ball.to_trimesh().vertices), ball.vertices)
    assert not np.shares_memory(np.asarray(ball.to_trimesh(copy=True).vertices), ball.vertices)


def test_trimesh_from_polygons_ear_clips_and_keeps_the_surface():
    pytest.importorskip("trimesh")
    mesh = mixed_mesh()
    tm = mesh.to_trimesh()
    assert len(tm.faces) == 3 + 5 + 10  # pentagon -> 3, quads -> 2 each
    back = shapekit.Mesh.from_trimesh(tm)
    assert_same(back, mesh, exact_faces=False)


def test_trimesh_of_shared_meshes():
    pytest.importorskip("trimesh")
    for name in ("bunny.off", "fertility.off", "camelhead.off"):
        mesh = shapekit.load(shared_path("meshes", name))
        back = shapekit.Mesh.from_trimesh(mesh.to_trimesh())
        assert_same(back, mesh)
        assert back.topology() == mesh.topology()


# ------------------------------------------------------------------------------ meshio


def test_meshio_round_trip_keeps_polygons_and_face_order():
    meshio = pytest.importorskip("meshio")
    mesh = mixed_mesh()
    m = mesh.to_meshio()
    assert isinstance(m, meshio.Mesh)
    assert [block.type for block in m.cells] == ["polygon", "triangle", "quad"]
    assert np.shares_memory(m.points, mesh.vertices)
    assert_same(shapekit.Mesh.from_meshio(m), mesh)


@pytest.mark.parametrize("suffix", [".vtk", ".vtu", ".obj", ".ply", ".msh"])
def test_meshio_file_formats(tmp_path, suffix):
    meshio = pytest.importorskip("meshio")
    cube = shapekit.Mesh(CUBE_VERTICES, CUBE_FACES, attributes={"vertex_normals": CUBE_VERTICES - 0.5})
    path = tmp_path / f"cube{suffix}"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        meshio.write(path, cube.to_meshio())
        back = shapekit.Mesh.from_meshio(meshio.read(path))
    assert_same(back, cube, exact_faces=True)
    if suffix in (".vtk", ".vtu"):
        np.testing.assert_allclose(back.attributes["vertex_normals"], CUBE_VERTICES - 0.5)


def test_meshio_volume_cells_are_refused():
    meshio = pytest.importorskip("meshio")
    tet = meshio.Mesh(CUBE_VERTICES[:4], [("tetra", np.array([[0, 1, 2, 3]]))])
    with pytest.raises(ValueError, match=r"block 0 .*'tetra'"):
        shapekit.Mesh.from_meshio(tet)


def test_meshio_2d_points_and_split_meshes_go_out_as_stored():
    meshio = pytest.importorskip("meshio")
    flat = meshio.Mesh(np.array([[0, 0], [1, 0], [0, 1]], float), [("triangle", np.array([[0, 1, 2]]))])
    assert shapekit.Mesh.from_meshio(flat).vertices[:, 2].tolist() == [0, 0, 0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        book = shapekit.Mesh(
            [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], [[0, 1, 2], [1, 0, 3], [0, 1, 4]]
        )
        book.halfedges  # the split happens where the half-edge structure is built
    assert book.n_vertices > 5
    m = book.to_meshio()
    assert len(m.points) == 5 and m.cells[0].data.tolist() == [[0, 1, 2], [1, 0, 3], [0, 1, 4]]


# ------------------------------------------------------------------------------ Open3D and PyVista


def test_open3d_round_trip():
    o3d = pytest.importorskip("open3d")
    ball = icosphere(2)
    m = ball.to_open3d()
    assert isinstance(m, o3d.geometry.TriangleMesh) and m.is_watertight()
    assert m.get_volume() == pytest.approx(ball.topology().signed_volume, rel=1e-9)
    assert_same(shapekit.Mesh.from_open3d(m), ball)


def test_pyvista_round_trip_keeps_polygons():
    pv = pytest.importorskip("pyvista")
    mesh = mixed_mesh()
    poly = mesh.to_pyvista()
    assert isinstance(poly, pv.PolyData) and poly.n_cells == mesh.n_faces
    assert poly.volume == pytest.approx(mesh.topology().signed_volume, rel=1e-9)
    assert np.shares_memory(np.asarray(poly.points), mesh.vertices)
    assert_same(shapekit.Mesh.from_pyvista(poly), mesh)


def test_pyvista_peer_mesh_to_shapekit():
    pv = pytest.importorskip("pyvista")
    sphere = pv.Sphere(theta_resolution=16, phi_resolution=12)
    mesh = shapekit.Mesh.from_pyvista(sphere)
    assert mesh.n_faces == sphere.n_cells
    assert mesh.topology().is_closed and mesh.topology().genus == 0
    assert mesh.topology().area == pytest.approx(sphere.area, rel=1e-9)


def test_missing_peer_raises_import_error_naming_the_package(monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_open3d(name, *args, **kwargs):
        if name == "open3d":
            raise ImportError("not here")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_open3d)
    monkeypatch.delitem(__import__("sys").modules, "open3d", raising=False)
    with pytest.raises(ImportError, match="pip install open3d"):
        icosphere(0).to_open3d()


def test_wrong_types_are_refused():
    with pytest.raises(TypeError, match=r"trimesh.Trimesh"):
        interop.from_trimesh(object())
    with pytest.raises(TypeError, match=r"meshio.Mesh"):
        interop.from_meshio(object())
    with pytest.raises(TypeError, match=r"shapekit.Mesh"):
        interop.to_meshio("cube.obj")
