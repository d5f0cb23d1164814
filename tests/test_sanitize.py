"""The sanitizer run's findings stay fixed, and the ASan + UBSan driver passes where it is built.

`make sanitize` builds tests/sanitize (the C++ core with AddressSanitizer and
UndefinedBehaviorSanitizer) into build/sanitize; this file replays a short bounded run when that
binary exists and skips otherwise (the sanitizer build takes many minutes)."""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import shapekit
from shapekit import structures

ROOT = Path(__file__).resolve().parents[1]
DRIVER = ROOT / "build" / "sanitize" / "sanitize_driver"


def test_meshes_without_vertices_go_through_the_core():
    """UBSan found HalfEdgeMesh::points() dereferencing OpenMesh's null point array of an empty
    mesh (a reader input whose mutation left no vertices)."""
    empty = shapekit.Mesh(np.zeros((0, 3)), [])
    assert empty.vertices.shape == (0, 3)
    assert structures.triangle_soup(empty).corners.shape == (0, 3, 3)
    assert empty.topology().n_vertices == 0 and len(empty.vertex_normals()) == 0


def test_isolated_vertices_have_empty_rings():
    """The sanitized build's OpenMesh assertions found the counter-clockwise circulators reading
    halfedge -1 at a vertex no face uses (stanford-bunny.obj has 1113 of them)."""
    mesh = shapekit.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]], [[0, 1, 2]])
    assert mesh.vertex_neighbors().row(3).tolist() == [] and mesh.vertex_faces().row(3).tolist() == []
    assert sorted(mesh.vertex_neighbors().row(0).tolist()) == [1, 2] and mesh.vertex_faces().row(0).tolist() == [0]


def test_the_sanitized_driver_replays_the_test_files_cleanly():
    if not DRIVER.exists():
        pytest.skip("the sanitizer build is absent (make sanitize builds it)")
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=1", UBSAN_OPTIONS="halt_on_error=1")
    done = subprocess.run(
        [str(DRIVER), "--mutations", "5", str(ROOT / "tests" / "data")],
        capture_output=True,
        text=True,
        env=env,
        timeout=240,
        check=False,
    )
    assert done.returncode == 0, done.stdout + done.stderr[-4000:]
    assert "0 failures" in done.stdout
