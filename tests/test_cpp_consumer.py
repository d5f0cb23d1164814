"""The installed wheel is also a CMake package: C++ programs find it and link shapekit::core.

Two are built here the way a consumer builds them: tests/cpp_consumer, a small program, and
tests/cpp, the GoogleTest tests of the public C++ API (Debian's libgtest-dev)."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

import shapekit

HERE = Path(__file__).parent
PREFIX = Path(shapekit.__file__).parent  # site-packages/shapekit holds lib/cmake/shapekit

pytestmark = [pytest.mark.slow, pytest.mark.skipif(shutil.which("cmake") is None, reason="cmake not installed")]


def build_against_package(source: Path, build: Path) -> None:
    """Configure and build the CMake project in `source` against the installed shapekit package."""
    assert (PREFIX / "lib" / "cmake" / "shapekit" / "shapekitConfig.cmake").is_file()
    generator = ["-G", "Ninja"] if shutil.which("ninja") else []
    for command in (
        [
            "cmake",
            "-S",
            str(source),
            "-B",
            str(build),
            *generator,
            f"-DCMAKE_PREFIX_PATH={PREFIX}",
            "-DCMAKE_BUILD_TYPE=Release",
        ],
        ["cmake", "--build", str(build)],
    ):
        done = subprocess.run(command, capture_output=True, text=True)
        assert done.returncode == 0, f"{' '.join(command)} failed:\n{done.stdout}\n{done.stderr}"


def test_cpp_consumer_builds_and_runs(tmp_path):
    build_against_package(HERE / "cpp_consumer", tmp_path)
    out = subprocess.run([str(tmp_path / "consumer")], check=True, capture_output=True, text=True).stdout.splitlines()
    # A cube: V - E + F = 8 - 12 + 6 = 2, each corner vertex meets 3 edges.
    assert out[0] == "vertices 8 edges 12 faces 6 halfedges 24 valence0 3"
    assert dict(line.split(" ", 1) for line in out[1:]) == dict(shapekit.library_versions())


def test_cpp_api_tests_pass(tmp_path):
    if not any(Path(root, "gtest", "gtest.h").is_file() for root in ("/usr/include", "/usr/local/include")):
        pytest.skip("GoogleTest is not installed (Debian: libgtest-dev; make test installs it)")
    build_against_package(HERE / "cpp", tmp_path)
    report = tmp_path / "report.json"
    done = subprocess.run(
        [str(tmp_path / "shapekit_core_tests"), f"--gtest_output=json:{report}"],
        capture_output=True,
        text=True,
        env={**os.environ, "TMPDIR": str(tmp_path)},
    )
    assert done.returncode == 0, done.stdout[-20000:] + done.stderr[-5000:]
    tests = [test for suite in json.loads(report.read_text())["testsuites"] for test in suite["testsuite"]]
    # Every test ran to completion (none disabled or skipped) without a failure.
    assert len(tests) >= 20
    assert [t["name"] for t in tests if t["result"] != "COMPLETED" or t.get("failures")] == []
