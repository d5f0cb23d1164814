"""What the installed distribution carries: the licence texts and one version everywhere."""

import re
from importlib import metadata
from pathlib import Path

import shapekit
from shapekit import _core

ROOT = Path(__file__).resolve().parents[1]


def _distribution_file(name: str) -> Path:
    dist = metadata.distribution("shapekit")
    matches = [f for f in dist.files or [] if f.name == name and ".dist-info" in str(f)]
    assert matches, f"{name} is not in the installed shapekit distribution's metadata"
    return Path(dist.locate_file(matches[0]))


def test_wheel_carries_the_licence_texts():
    # Apache-2.0 for shapekit, GPL-3.0-or-later for the parts that link CGAL, and the note of
    # which covers what; byte for byte the checked-in files.
    for name, source in [
        ("LICENSE", ROOT / "LICENSE"),
        ("GPL-3.0-or-later.txt", ROOT / "LICENSES" / "GPL-3.0-or-later.txt"),
        ("README.md", ROOT / "LICENSES" / "README.md"),
    ]:
        assert _distribution_file(name).read_bytes() == source.read_bytes(), name
    assert "Apache License" in (ROOT / "LICENSE").read_text() and "Version 2.0" in (ROOT / "LICENSE").read_text()
    assert "GNU GENERAL PUBLIC LICENSE" in (ROOT / "LICENSES" / "GPL-3.0-or-later.txt").read_text()


def test_one_version_everywhere():
    # The source: cmake/shapekit_version.cmake. The wheel's metadata, the C++ core, the Python
    # package and the installed CMake package's version file all state that version.
    source = re.search(r"set\(SHAPEKIT_VERSION (\S+)\)", (ROOT / "cmake" / "shapekit_version.cmake").read_text())[1]
    config = Path(shapekit.__file__).parent / "lib" / "cmake" / "shapekit" / "shapekitConfigVersion.cmake"
    cmake_package = re.search(r'set\(PACKAGE_VERSION "([^"]+)"\)', config.read_text())[1]
    assert re.fullmatch(r"[0-9]+\.[0-9]+\.[0-9]+", source)
    assert metadata.version("shapekit") == _core.version() == shapekit.__version__ == cmake_package == source
