"""Each heavy call repeated many times: resident memory stops growing (no leak per call).

Every call makes an output of a few megabytes, so a leak of its result (or of its input copy)
would add tens of megabytes over the repetitions; allocator noise stays far below that."""

import contextlib
import ctypes
import gc
import os

import numpy as np
import pytest

import shapekit
from shapekit import csg, volume
from shapekit.primitives import icosphere

# Four samples, one every six calls: allocator noise (up to about 1.5 MiB between two samples,
# more under load) rarely climbs three steps in a row.
WARMUP, REPEATS = 3, 24
# The growth allowed between the end of the warm-up and the end of the repetitions.
ALLOWED_GROWTH = 12 * 2**20


def resident_bytes() -> int:
    """Resident set size: psutil where installed, else /proc/self/statm (Linux)."""
    try:
        import psutil
    except ImportError:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    return psutil.Process().memory_info().rss


def _trim() -> None:
    """Return freed heap pages to the system so RSS follows live memory (glibc)."""
    gc.collect()
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL("libc.so.6").malloc_trim(0)


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("memory")
    ball = icosphere(5)  # 20480 triangles
    ball.save(folder / "ball.ply")
    rng = np.random.default_rng(2)
    directions = rng.normal(size=(20000, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    return {
        "folder": folder,
        "ball": ball,
        "small": icosphere(3),
        "other": icosphere(3, center=(0.6, 0, 0)),
        "origins": -3 * directions,
        "directions": directions,
        "camera": shapekit.Camera.framing(ball.vertices, width=320, height=240),
    }


OPERATIONS = {
    "load": lambda d: shapekit.load(d["folder"] / "ball.ply"),
    "topology": lambda d: d["ball"].topology(),
    "subdivide": lambda d: shapekit.subdivide(d["ball"], "loop", 1),
    "ray queries": lambda d: (
        shapekit.RayScene(d["ball"]).intersect(d["origins"], d["directions"]),
        shapekit.RayScene(d["ball"]).all_hits(d["origins"][:2000], d["directions"][:2000]),
    ),
    "mesh_to_level_set": lambda d: volume.mesh_to_level_set(d["small"], voxel_size=0.06).to_mesh(),
    "render": lambda d: shapekit.render(d["ball"], d["camera"], shading="phong", return_buffers=True),
    "boolean": lambda d: csg.union(d["small"], d["other"]),
    "save": lambda d: d["ball"].save(d["folder"] / "out.obj"),
}


@pytest.mark.parametrize("name", list(OPERATIONS))
def test_resident_memory_stops_growing(inputs, name):
    op = OPERATIONS[name]
    with shapekit.checked(False):  # the C++ path; references are not what is measured
        for _ in range(WARMUP):
            op(inputs)
        _trim()
        before = resident_bytes()
        samples = []
        for i in range(REPEATS):
            op(inputs)
            if i % 6 == 5:
                _trim()
                samples.append(resident_bytes() - before)
    growth = samples[-1]
    assert growth < ALLOWED_GROWTH, f"{name}: RSS grew {[s // 1024 for s in samples]} KiB over {REPEATS} calls"
    # And it does not climb steadily: the last samples are not all above the ones before.
    assert not all(b > a + 2**20 for a, b in zip(samples, samples[1:])), (
        f"{name}: RSS keeps growing {[s // 1024 for s in samples]} KiB"
    )


def test_a_leak_would_be_seen(inputs):
    """The measurement itself: keeping every result alive is detected."""
    kept = []
    _trim()
    before = resident_bytes()
    with shapekit.checked(False):
        for _ in range(REPEATS):
            kept.append(shapekit.subdivide(inputs["ball"], "loop", 1))
    _trim()
    assert resident_bytes() - before > ALLOWED_GROWTH
