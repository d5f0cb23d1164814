"""A build without CGAL (-DSHAPEKIT_WITH_CGAL=OFF, the Apache-2.0-only wheel) has no
shapekit._cgal: the package still imports and everything else works, and each function that
needs CGAL raises CGALUnavailableError naming itself. The missing module is simulated here by
blocking its import, which is what an OFF build's wheel looks like to Python; the CMake side
is checked by configuring the project with the option off (a configure takes seconds, a second
build would take as long as the first)."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import shapekit
from shapekit import csg, pointcloud, processing
from shapekit.errors import CGALUnavailableError
from shapekit.primitives import icosphere


@pytest.fixture
def without_cgal(monkeypatch):
    monkeypatch.setitem(sys.modules, "shapekit._cgal", None)  # import raises ModuleNotFoundError


def test_the_package_imports_without_the_cgal_module():
    code = (
        "import sys; sys.modules['shapekit._cgal'] = None\n"
        "import shapekit\n"
        "from shapekit._optional import has_cgal\n"
        "print(has_cgal(), shapekit.primitives.icosphere(1).topology().genus)"
    )
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    assert out.split() == ["False", "0"]


def test_every_cgal_function_names_itself(without_cgal):
    sphere = icosphere(2)
    moved = shapekit.Mesh(sphere.vertices + 0.5, sphere.faces)
    cloud = pointcloud.sample_mesh(sphere, 500, seed=1).estimate_normals().orient_normals()
    calls = {
        "shapekit.csg.union": lambda: csg.union(sphere, moved),
        "shapekit.csg.difference": lambda: sphere - moved,
        "shapekit.csg.ExactSolid": lambda: csg.ExactSolid(sphere),
        "shapekit.csg.self_intersections": lambda: csg.self_intersections(sphere),
        "shapekit.csg.repair": lambda: csg.repair(sphere),
        "shapekit.csg.cgal_version": csg.cgal_version,
        "shapekit.processing.remesh_isotropic": lambda: processing.remesh_isotropic(sphere, 0.2),
        "shapekit.processing.fill_holes": lambda: processing.fill_holes(sphere),
        "shapekit.pointcloud.reconstruct(solver='cgal')": lambda: cloud.reconstruct("poisson", solver="cgal"),
        "shapekit.pointcloud.reconstruct(method='advancing_front')": lambda: cloud.reconstruct("advancing_front"),
    }
    for operation, call in calls.items():
        with pytest.raises(CGALUnavailableError) as raised:
            call()
        assert raised.value.operation == operation
        message = str(raised.value)
        assert message.startswith(f"{operation} needs CGAL") and "SHAPEKIT_WITH_CGAL=OFF" in message, message


def test_what_does_not_need_cgal_still_runs(without_cgal):
    sphere = icosphere(3)
    cloud = pointcloud.sample_mesh(sphere, 3000, seed=2).estimate_normals().orient_normals()
    surface = cloud.reconstruct("poisson", depth=6)  # shapekit's own screened Poisson
    assert surface.topology().is_closed
    smaller, _ = processing.decimate(sphere, 320)
    assert smaller.n_faces == 320 and smaller.topology().genus == 0


def test_a_real_import_error_is_not_hidden(monkeypatch):
    # Only the absence of shapekit._cgal itself means "built without CGAL"; a module that is
    # there but fails to load (a missing libshapekit_cgal.so, say) keeps its own error.
    class BrokenLoad:
        @staticmethod
        def find_spec(name, path=None, target=None):
            if name == "shapekit._cgal":
                raise ImportError("libshapekit_cgal.so: cannot open shared object file", name=name)
            return None

    monkeypatch.delitem(sys.modules, "shapekit._cgal", raising=False)
    monkeypatch.setattr(sys, "meta_path", [BrokenLoad(), *sys.meta_path])
    with pytest.raises(ImportError, match=r"libshapekit_cgal\.so") as raised:
        csg.cgal_version()
    assert not isinstance(raised.value, CGALUnavailableError)


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("cmake") is None or shutil.which("ninja") is None, reason="cmake or ninja missing")
def test_cmake_without_cgal_defines_no_cgal_target(tmp_path):
    pybind11 = pytest.importorskip("pybind11")
    root = Path(__file__).resolve().parents[1]
    configure = [
        "cmake",
        "-S",
        str(root),
        "-B",
        str(tmp_path),
        "-G",
        "Ninja",
        "-DSHAPEKIT_WITH_CGAL=OFF",
        "-DSKBUILD=ON",
        f"-DPython_EXECUTABLE={sys.executable}",
        f"-Dpybind11_DIR={pybind11.get_cmake_dir()}",
    ]
    done = subprocess.run(configure, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout[-5000:] + done.stderr[-5000:]
    targets = subprocess.run(
        ["ninja", "-C", str(tmp_path), "-t", "targets", "all"], check=True, capture_output=True, text=True
    ).stdout
    built = {line.split(":")[0].rsplit("/", 1)[-1] for line in targets.splitlines()}
    assert "libshapekit_core.so" in built and any(name.startswith("_core.") for name in built)
    assert not [name for name in built if "cgal" in name.lower()]
    # Nothing in the configured build refers to CGAL: no include path, no library.
    assert "CGAL" not in (tmp_path / "build.ninja").read_text()
    # The headers of the CGAL code are not installed either.
    install = (tmp_path / "cpp" / "cmake_install.cmake").read_text()
    for header in ("csg", "reconstruction", "remeshing"):
        assert f'REGEX "/{header}\\\\.hpp$" EXCLUDE' in install, header
