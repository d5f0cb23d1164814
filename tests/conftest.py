"""Shared fixtures: the data folder beside the checkout and small synthetic meshes."""

from pathlib import Path

import numpy as np
import pytest

SHARED = Path(__file__).resolve().parents[2] / "shared" / "data"


def shared_path(*parts: str) -> Path:
    """A file under ../shared/data, or skip the test where that folder is absent."""
    path = SHARED.joinpath(*parts)
    if not path.exists():
        pytest.skip(f"{path} is not available")
    return path


def shared_files(folder: str, suffixes=(".obj", ".off", ".ply", ".stl")):
    """Sorted mesh files in ../shared/data/<folder> (empty where the folder is absent)."""
    root = SHARED / folder
    return sorted(p for p in root.glob("*") if p.suffix.lower() in suffixes) if root.is_dir() else []


@pytest.fixture
def tetrahedron():
    """The unit corner tetrahedron, wound outward (signed volume 1/6)."""
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    faces = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
    return vertices, faces


@pytest.fixture
def cube_quads():
    """The unit cube as six outward quads."""
    vertices = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
    faces = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]])
    return vertices, faces


def grid(nx: int, ny: int):
    """An open (nx x ny)-quad grid in z = 0, split into triangles: a disk."""
    xs, ys = np.meshgrid(np.arange(nx + 1, dtype=float), np.arange(ny + 1, dtype=float), indexing="ij")
    vertices = np.stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)], axis=1)
    idx = np.arange((nx + 1) * (ny + 1)).reshape(nx + 1, ny + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return vertices, faces


def icosphere(level: int = 2, radius: float = 1.0):
    """(vertices, faces) arrays of shapekit.primitives.icosphere: 20 * 4**level outward triangles."""
    from shapekit.primitives import icosphere as make

    mesh = make(level, radius)
    return mesh.vertices.copy(), mesh.faces.astype(np.int64)


def run_isolated(script: str, timeout: float = 120.0, checked: bool = True, tail: int = 4000):
    """Run a Python script in a fresh interpreter and fail (not crash pytest) if it dies.

    For regression tests of inputs that once crashed or hung the interpreter: the script does
    its own assertions; a signal, a non-zero exit or a timeout fails the calling test with the
    script's stderr. ``checked=False`` runs it outside checked mode (for inputs the numpy
    references cannot compute accurately); ``tail``: how many of stderr's last characters the
    failure shows. Returns the script's stdout."""
    import os
    import subprocess
    import sys
    import textwrap

    env = dict(os.environ)
    if not checked:
        env.pop("SHAPEKIT_CHECK", None)
    try:
        done = subprocess.run(
            [sys.executable, "-c", textwrap.dedent(script)],
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
            env=env,
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"the script did not finish within {timeout} s")
    if done.returncode != 0:
        how = f"signal {-done.returncode}" if done.returncode < 0 else f"exit code {done.returncode}"
        pytest.fail(f"the script ended with {how}:\n{done.stderr[-tail:]}")
    return done.stdout
