"""Smoke suite for the self-contained wheel (`make wheel-test`): run by the python of a fresh
virtual environment that has only the wheel and its Python dependencies installed. It checks
that every shared library the extension modules load comes from the wheel itself or from the
system libraries the manylinux policy allows, then calls one operation per C++ library the wheel
bundles (OpenMesh, OpenSubdiv, OpenVDB, Embree, CGAL, TBB) against known values."""

import math
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

import shapekit
from shapekit import RayScene, primitives

PACKAGE = Path(shapekit.__file__).resolve().parent
# auditwheel's manylinux_2_35 policy: the libraries every such system provides (plus the
# kernel's vDSO and the dynamic loader, which are not files a wheel could carry).
SYSTEM_LIBRARIES = {
    "libatomic.so.1",
    "libgcc_s.so.1",
    "libstdc++.so.6",
    "libm.so.6",
    "libmvec.so.1",
    "libanl.so.1",
    "libdl.so.2",
    "librt.so.1",
    "libc.so.6",
    "libnsl.so.1",
    "libutil.so.1",
    "libpthread.so.0",
    "libresolv.so.2",
    "libexpat.so.1",
    "libz.so.1",
    "linux-vdso.so.1",
    "ld-linux-x86-64.so.2",
}


def test_shapekit_comes_from_the_environment_not_the_checkout():
    assert Path(sys.prefix).resolve() in PACKAGE.parents
    assert (PACKAGE.parent / "shapekit.libs").is_dir()


def test_every_loaded_library_is_bundled_or_a_manylinux_system_library():
    modules = sorted(PACKAGE.glob("*.so")) + sorted((PACKAGE / "lib").glob("*.so*"))
    assert {m.name.split(".")[0] for m in modules} >= {"_core", "_cgal", "libshapekit_core", "libshapekit_cgal"}
    for module in modules:
        listing = subprocess.run(["ldd", str(module)], capture_output=True, text=True, check=True).stdout
        for line in listing.splitlines():
            name, _, rest = line.strip().partition(" => ")
            name = name.split()[0]
            path = rest.split(" (")[0].strip() if rest else ""
            assert path != "not found", f"{module.name}: {name} is not found"
            inside = path and Path(sys.prefix).resolve() in Path(path).resolve().parents
            assert inside or Path(name).name in SYSTEM_LIBRARIES, (
                f"{module.name} loads {name} from {path or 'the system'}"
            )


def test_every_bundled_library_carries_its_licence():
    dist = metadata.distribution("shapekit")
    index = next(f for f in dist.files or [] if f.name == "INDEX.txt" and "bundled" in str(f))
    folder = Path(dist.locate_file(index)).parent
    rows = [line.split("\t") for line in Path(dist.locate_file(index)).read_text().splitlines()]
    bundled = sorted(p.name for p in (PACKAGE.parent / "shapekit.libs").iterdir())
    assert [row[0] for row in rows] == bundled
    for library, package, licence in rows:
        text = (folder / licence).read_text(errors="replace")
        assert "Copyright" in text or "copyright" in text, f"{library} ({package}): {licence} names no copyright"


def test_one_operation_per_bundled_library(tmp_path):
    ball = primitives.icosphere(3)
    assert ball.topology().genus == 0 and ball.topology().euler_characteristic == 2  # OpenMesh
    finer = ball.subdivide("catmull-clark", 1)  # OpenSubdiv
    assert finer.n_faces == 3 * ball.n_faces
    volume = shapekit.volume.sphere(1.0, voxel_size=0.05)  # OpenVDB
    assert volume.to_mesh().topology().signed_volume == pytest.approx(4 / 3 * math.pi, rel=0.02)
    hit = RayScene(ball).intersect([[0, 0, 5.0]], [[0, 0, -1.0]])  # Embree
    assert hit.t[0] == pytest.approx(4.0, abs=1e-6)  # the icosphere's vertex (0, 0, 1) is on the ray
    other = primitives.icosphere(3, 1.0, (0.5, 0, 0))
    union = shapekit.csg.union(ball, other)  # CGAL
    assert union.topology().is_closed and union.topology().genus == 0
    assert ball.topology().signed_volume < union.topology().signed_volume < 2 * ball.topology().signed_volume
    path = tmp_path / "union.ply"
    shapekit.save(union, path)
    np.testing.assert_array_equal(shapekit.load(path).vertices, union.vertices)
