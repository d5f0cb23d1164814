"""Checked mode itself: the table of limits, the counts of checked and skipped calls, the CLI's
report of them, a wrong C++ result caught in several areas, and references that import nothing
of the facade."""

import dataclasses
import importlib
import threading

import numpy as np
import pytest

import shapekit
from conftest import icosphere, run_isolated
from shapekit import cli
from shapekit.checked import LIMITS, Counts, Limit, checked, counts, reset_counts
from shapekit.errors import CheckError
from shapekit.rays import RayScene, random_rays
from shapekit.topology import Topology

checked_mode = importlib.import_module("shapekit.checked")  # the module: shapekit.checked is also the function


@pytest.fixture
def ball():
    return shapekit.Mesh(*icosphere(1))


def _scene_and_rays(mesh, n=50):
    origins, directions = random_rays(mesh, n, seed=3)
    return RayScene(mesh), origins, directions


def test_every_limit_names_its_unit_and_reason():
    assert LIMITS and all(isinstance(limit, Limit) for limit in LIMITS.values())
    for name, limit in LIMITS.items():
        assert name.split(".")[0] and limit.size > 0 and limit.unit and limit.reason, name


def test_a_call_under_its_limit_counts_as_checked_and_one_over_it_as_skipped(ball, monkeypatch):
    scene, origins, directions = _scene_and_rays(ball)
    reset_counts()
    with checked():
        scene.intersect(origins, directions)
        scene.occluded(origins, directions)
        # 50 rays x 80 triangles = 4000 pairs: a limit of 3999 skips the same call
        monkeypatch.setitem(checked_mode.LIMITS, "rays.pairs", Limit(3999, "pairs", "test"))
        scene.intersect(origins, directions)
        scene.intersect(origins, directions)
    assert counts() == {
        "RayScene.intersect": Counts(checked=1, skipped={"rays.pairs": 2}),
        "RayScene.occluded": Counts(checked=1, skipped={}),
    }
    assert counts()["RayScene.intersect"].n_skipped == 2
    reset_counts()
    assert counts() == {}


def test_nothing_is_counted_outside_checked_mode(ball):
    scene, origins, directions = _scene_and_rays(ball)
    reset_counts()
    with checked(False):
        scene.intersect(origins, directions)
        ball.face_normals()
    assert counts() == {}


def test_counts_from_many_threads_add_up(ball):
    reset_counts()

    def work():
        with checked():  # checked mode is per thread
            for _ in range(5):
                ball.face_normals()

    threads = [threading.Thread(target=work) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert counts() == {"Mesh.face_normals": Counts(checked=40, skipped={})}


def test_check_prints_the_calls_checked_and_those_skipped_over_a_limit(tmp_path, capsys, monkeypatch):
    path = tmp_path / "ball.stl"
    shapekit.save(shapekit.Mesh(*icosphere(1)), path)
    assert cli.main(["check", "--only", "normals", str(path)]) == 0
    # face_normals, face_planes and three vertex_normals weightings: five calls, none skipped
    assert "5 calls checked, 0 skipped)" in capsys.readouterr().out
    monkeypatch.setitem(checked_mode.LIMITS, "rays.pairs", Limit(10, "rays (or points) x triangles", "test"))
    assert cli.main(["check", "--only", "rays", str(path)]) == 0
    out = capsys.readouterr().out
    assert "0 calls checked, 1 skipped (RayScene.intersect over rays.pairs: 10 rays (or points) x triangles)" in out


def _wrong(function, change):
    """``function`` with its result passed through ``change``: a C++ call gone wrong."""
    return lambda *args, **kwargs: change(function(*args, **kwargs))


def test_wrong_normals_and_topology_raise(ball, monkeypatch):
    monkeypatch.setattr(
        shapekit._core.mesh, "face_normals", _wrong(shapekit._core.mesh.face_normals, lambda n: n[:, [1, 0, 2]])
    )
    monkeypatch.setattr(
        shapekit._core.topology,
        "report",
        _wrong(
            shapekit._core.topology.report,
            lambda r: dataclasses.replace(Topology.from_report(r), n_edges=r.n_edges + 1),
        ),
    )
    with checked(False):
        ball.face_normals()  # unchecked: nothing compares
    with checked():
        with pytest.raises(CheckError, match=r"(?s)Mesh\.face_normals: .*face_normals\["):
            ball.face_normals()
        with pytest.raises(CheckError, match=r"(?s)Mesh\.topology: .*n_edges: a 121 != b 120"):
            ball.topology()


class _Farther:
    """The core's hits with every t 10% larger."""

    def __init__(self, hits):
        self._hits = hits
        self.t = hits.t * 1.1

    def __getattr__(self, name):
        return getattr(self._hits, name)


class _WrongHits:
    """A scene whose first hits are all 10% farther than they are."""

    def __init__(self, scene):
        self._scene = scene

    def intersect(self, *args):
        return _Farther(self._scene.intersect(*args))

    def __getattr__(self, name):
        return getattr(self._scene, name)


def test_wrong_ray_hits_raise(ball):
    scene, origins, directions = _scene_and_rays(ball)
    scene._scene = _WrongHits(scene._scene)
    with checked(), pytest.raises(CheckError, match=r"(?s)RayScene\.intersect: .*ray \d+: t "):
        scene.intersect(origins, directions)


def test_wrong_marching_cubes_raise(monkeypatch):
    from shapekit import _core, volume

    x = np.linspace(-1, 1, 12)
    values = np.sqrt(sum(np.square(c) for c in np.meshgrid(x, x, x, indexing="ij"))) - 0.7
    monkeypatch.setattr(
        _core.volume, "marching_cubes", _wrong(_core.volume.marching_cubes, lambda r: (r[0] + 1e-3, r[1]))
    )
    with checked(), pytest.raises(CheckError, match=r"(?s)marching_cubes: .*triangle "):
        volume.marching_cubes(values)


@pytest.mark.slow
def test_a_wrong_boolean_raises(monkeypatch):
    from shapekit import csg
    from shapekit.primitives import box

    a, b = box(2.0, (1, 1, 1)), box(2.0, (2, 2, 2))

    class WrongCgal:
        """The union answers operand a alone."""

        def __init__(self, module):
            self._module = module

        def boolean(self, *args, **kwargs):
            clean = self._module.boolean(*args, **kwargs)[2]
            return a.vertices, (a.face_offsets, a.face_indices), clean

    real = csg.booleans._cgal_csg
    monkeypatch.setattr(csg.booleans, "_cgal_csg", lambda what: WrongCgal(real(what)))
    with checked(), pytest.raises(CheckError, match=r"(?s)csg\.union: .*inside result False, expected True"):
        csg.union(a, b)


@pytest.mark.unchecked  # a subprocess that imports the references alone
def test_references_import_numpy_alone():
    out = run_isolated("""
        import importlib, pkgutil, sys
        from importlib.machinery import PathFinder

        class Refuse:
            '''Refuses every module but the standard library's, numpy's and shapekit.reference's.'''
            def find_spec(self, name, path=None, target=None):
                top = name.split(".")[0]
                if top == "shapekit":
                    allowed = name == "shapekit" or name.startswith("shapekit.reference")
                else:
                    allowed = top in sys.stdlib_module_names or top == "numpy"
                if not allowed:
                    raise ImportError(f"{name} is not for references")
                return None

        sys.meta_path.insert(0, Refuse())
        # shapekit's own __init__ would import the facade: a bare package object stands in for it
        import types
        spec = PathFinder.find_spec("shapekit")
        package = types.ModuleType("shapekit")
        package.__path__ = list(spec.submodule_search_locations)
        sys.modules["shapekit"] = package
        import shapekit.reference as reference
        names = [m.name for m in pkgutil.iter_modules(reference.__path__)]
        for name in names:
            importlib.import_module(f"shapekit.reference.{name}")
        loaded = sorted(n for n in sys.modules if n.startswith("shapekit"))
        assert all(n == "shapekit" or n.startswith("shapekit.reference") for n in loaded), loaded
        print(len(names))
    """)
    assert int(out) >= 17


def _flock():
    from shapekit import animate

    rng = np.random.default_rng(0)
    return animate.Flock(rng.uniform(-5, 5, (40, 3)), rng.normal(size=(40, 3)))


def _skin():
    from shapekit import animate

    mesh = shapekit.Mesh(*icosphere(1))
    one = np.ones((mesh.n_vertices, 1))
    animate.skin(mesh, one.astype(np.int32), one, np.tile(np.eye(4), (2, 1, 1)), np.tile(np.eye(4), (2, 1, 1)))


def _warp():
    from shapekit import animate

    image = np.random.default_rng(0).uniform(size=(12, 16)).astype(np.float32)
    lines = np.array([[[2.0, 2.0], [10.0, 3.0]]])
    animate.warp_image(image, lines, lines + 1.0)


def _particles():
    from shapekit import animate

    rng = np.random.default_rng(0)
    animate.ParticleSystem(rng.normal(size=(10, 3)), rng.normal(size=(10, 3))).accelerations()


def _camera():
    return shapekit.rendering.Camera(position=(0.5, 1.0, 3.0), target=(0, 0, 0), width=24, height=20)


def _rasterize(algorithm):
    mesh = shapekit.Mesh(*icosphere(1))
    tris = mesh.face_indices.reshape(-1, 3)
    colours = np.tile(np.float32([0.8, 0.4, 0.2, 0.7]), (mesh.n_vertices, 1))
    shapekit.rendering.rasterize(_camera(), mesh.vertices, tris, None, colours, algorithm=algorithm)


def _cloud():
    from shapekit.pointcloud import PointCloud

    return PointCloud(np.random.default_rng(0).normal(size=(300, 3)) * [1.0, 1.0, 0.05])


# (call, operation its check counts, the limit that skips it or None): every area's check
COUNTED = {
    "graph.edges": (lambda: shapekit.graph.edges(shapekit.Mesh(*icosphere(1))), "graph.edges", None),
    "graph.shortest_path": (
        lambda: shapekit.graph.shortest_path(shapekit.Mesh(*icosphere(1)), 0, 5),
        "graph.shortest_path",
        None,
    ),
    "graph.distances": (lambda: shapekit.graph.distances(shapekit.Mesh(*icosphere(1)), 0), "graph.distances", None),
    "graph.components": (lambda: shapekit.graph.components(shapekit.Mesh(*icosphere(1))), "graph.components", None),
    "animate.warp_image": (_warp, "warp_image", None),
    "animate.skin": (_skin, "skin", None),
    "animate.particles": (_particles, "ParticleSystem.accelerations", None),
    "animate.flock": (lambda: _flock().steering(), "Flock.steering", "flock.agents"),
    "fractals.koch": (lambda: shapekit.fractals.koch_curve(2), "fractals.koch", "fractals.elements"),
    "fractals.chaos_game": (
        lambda: shapekit.fractals.chaos_game(shapekit.fractals.SIERPINSKI_IFS, 100),
        "fractals.chaos_game",
        "fractals.chaos_points",
    ),
    "fractals.pyramid_subdivision": (
        lambda: shapekit.fractals.pyramid_subdivision(1),
        "fractals.pyramid_subdivision",
        "fractals.elements",
    ),
    "fractals.box_counting": (
        lambda: shapekit.fractals.box_counting(np.random.default_rng(0).uniform(size=(50, 2))),
        "fractals.box_counting",
        "fractals.elements",
    ),
    "pointcloud.knn": (lambda: _cloud().knn(4), "PointCloud.knn", "pointcloud.pairs"),
    "pointcloud.radius_neighbors": (
        lambda: _cloud().radius_neighbors(0.3),
        "PointCloud.radius_neighbors",
        "pointcloud.pairs",
    ),
    "pointcloud.normals": (
        lambda: _cloud().estimate_normals(8),
        "PointCloud.estimate_normals(pca)",
        "pointcloud.points",
    ),
    "pointcloud.orient": (
        lambda: _cloud().estimate_normals(8).orient_normals(8),
        "PointCloud.orient_normals",
        "pointcloud.points",
    ),
    "subdivision": (lambda: shapekit.subdivide(shapekit.Mesh(*icosphere(1)), "loop"), "subdivide('loop')", None),
    "subdivision.extra": (
        lambda: shapekit.subdivide(shapekit.Mesh(*icosphere(1)), "midpoint"),
        "subdivide('midpoint')",
        None,
    ),
    "repair.weld": (lambda: shapekit.repair.weld_vertices(shapekit.Mesh(*icosphere(1))), "repair.weld_vertices", None),
    "repair.orient": (
        lambda: shapekit.repair.orient_outward(shapekit.Mesh(*icosphere(1))),
        "repair.orient_outward",
        None,
    ),
    "structures.winged_edge": (
        lambda: shapekit.structures.winged_edge(shapekit.Mesh(*icosphere(1))),
        "structures.winged_edge",
        None,
    ),
    "structures.triangle_fans": (
        lambda: shapekit.structures.triangle_fans(shapekit.Mesh(*icosphere(1))),
        "structures.triangle_fans",
        None,
    ),
    "processing.hausdorff": (
        lambda: shapekit.processing.hausdorff(shapekit.Mesh(*icosphere(1)), shapekit.Mesh(*icosphere(2)), samples=50),
        "hausdorff distances",
        "processing.pairs",
    ),
    "processing.smooth": (
        lambda: shapekit.processing.smooth_laplacian(shapekit.Mesh(*icosphere(1)), 2, measure=False),
        "laplacian smoothing",
        None,
    ),
    "processing.decimate": (
        lambda: shapekit.processing.decimate(shapekit.Mesh(*icosphere(2)), 100, measure=False),
        "decimate",
        None,
    ),
    "processing.quadric_collapses": (
        lambda: shapekit.processing.decimate(shapekit.Mesh(*icosphere(2)), 100, measure=False),
        "quadric collapses",
        "processing.collapse_faces",
    ),
    "rendering.rasterize": (lambda: _rasterize("zbuffer"), "render.rasterize (zbuffer)", "rendering.pixels"),
    "rendering.abuffer": (lambda: _rasterize("abuffer"), "render A-buffer colours", "rendering.triangles"),
    "rendering.bsp": (
        lambda: shapekit.rendering.BSPTree(shapekit.Mesh(*icosphere(1))).rasterize(_camera()),
        "render BSP tree",
        "rendering.triangles",
    ),
    "rendering.shade_image": (
        lambda: shapekit.rendering.render_mesh(shapekit.Mesh(*icosphere(1)), _camera()),
        "render shade_image",
        "rendering.pixels",
    ),
    "raster.line_pixels": (
        lambda: shapekit.raster.line_pixels((0, 0), (30, 7)),
        "raster.line_pixels",
        "raster.line_length",
    ),
    "raster.lines": (
        lambda: shapekit.raster.lines(np.zeros((20, 30), np.uint8), [[0, 0, 29, 19], [3, 15, 20, 2]], 255),
        "raster.lines",
        "raster.segments",
    ),
    "raster.aa_line": (
        lambda: shapekit.raster.aa_line(np.zeros((20, 30)), (0.5, 0.5), (28.2, 17.9), 1.0),
        "raster.aa_line",
        "raster.coordinates",
    ),
    "raster.circle": (
        lambda: shapekit.raster.circle(np.zeros((30, 30), np.uint8), (15, 15), 9, 255, filled=True),
        "raster.filled",
        "raster.conic_radius",
    ),
    "raster.polygon": (
        lambda: shapekit.raster.polygon(np.zeros((30, 30), np.uint8), [[2, 2], [27, 5], [12, 26]], 255),
        "raster.polygon_mask",
        "raster.polygon_corners",
    ),
    "raster.fill": (
        lambda: shapekit.raster.flood_fill(np.zeros((20, 30), np.uint8), (3, 3), 255),
        "raster.fill",
        "raster.pixels",
    ),
    "octree.morton": (lambda: shapekit.octree.morton([[1, 2, 3], [4, 5, 6]]), "octree.morton", None),
    "octree.from_points": (
        lambda: shapekit.octree.from_points(np.random.default_rng(0).uniform(size=(100, 3)), 4),
        "octree.from_points",
        "octree.cells",
    ),
    "octree.contains": (
        lambda: shapekit.octree.from_points(np.random.default_rng(0).uniform(size=(100, 3)), 4).contains([[0.5] * 3]),
        "octree.contains",
        "octree.cells",
    ),
}


@pytest.mark.parametrize("case", sorted(COUNTED))
def test_each_area_counts_its_check_and_a_call_over_its_limit_as_skipped(case, monkeypatch):
    call, operation, limit = COUNTED[case]
    reset_counts()
    with checked():
        call()
    assert counts()[operation].checked >= 1, counts()
    assert counts()[operation].n_skipped == 0, counts()
    if limit is None:
        return
    monkeypatch.setitem(checked_mode.LIMITS, limit, Limit(0, LIMITS[limit].unit, "test"))
    reset_counts()
    with checked():
        call()
    assert counts()[operation] == Counts(checked=0, skipped={limit: counts()[operation].skipped[limit]}), counts()
    assert counts()[operation].skipped[limit] >= 1
