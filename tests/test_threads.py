"""The heavy operations called from several Python threads at once give the single-threaded
results (no shared mutable state), and they release the GIL while they run."""

import math
import threading
import time
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import shapekit
from shapekit import animate, csg, volume
from shapekit.primitives import icosphere

N_THREADS = 8
ROUNDS = 3


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("threads")
    ball = icosphere(4)
    ball.save(folder / "ball.ply")
    ball.save(folder / "ball.obj")
    spot = shapekit.load(Path(__file__).resolve().parent / "data" / "spot_control_mesh.obj")
    rng = np.random.default_rng(1)
    directions = rng.normal(size=(4000, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    return {
        "folder": folder,
        "ball": ball,
        "spot": spot,
        "origins": -3 * directions,
        "directions": directions,
        "camera": shapekit.Camera.framing(ball.vertices, width=160, height=120),
        "other": icosphere(3, center=(0.7, 0.1, 0.0)),
        "small": icosphere(3),
    }


def _arrays(mesh):
    return mesh.vertices.copy(), mesh.face_offsets.copy(), mesh.face_indices.copy()


def _triangle_set(mesh):
    """The triangles as a sorted (m, 9) array of corner coordinates rounded to 1e-10, each
    triangle rotated to start at its smallest corner (orientation kept). CGAL's output numbering
    varies between calls, even in one thread, and constructed points may round to doubles one
    ulp apart (lazy exact evaluation), while the geometry does not change."""
    corners = np.round(mesh.vertices[mesh.faces], 10)
    first = np.array([min(range(3), key=lambda k: tuple(t[k])) for t in corners])
    rotated = np.stack([np.roll(t, -f, axis=0) for t, f in zip(corners, first)]).reshape(-1, 9)
    return rotated[np.lexsort(rotated.T[::-1])]


def heavy_operations(inputs):
    """name -> a call returning a comparable result (tuples of arrays or Topology)."""
    ball, spot = inputs["ball"], inputs["spot"]

    def intersect():
        # A scene per call, built lazily by the first query: the build itself runs concurrently.
        hits = shapekit.RayScene(ball).intersect(inputs["origins"], inputs["directions"])
        return hits.t, hits.face_id

    def level_set():
        ijk, values = volume.mesh_to_level_set(ball, voxel_size=0.05).active_voxels()
        order = np.lexsort(ijk.T)
        return ijk[order], values[order]

    def cloth():
        sheet = animate.cloth(
            animate.grid_mesh(60, 60),
            stiffness=100.0,
            damping=0.1,
            fixed=[0, 59],
            gravity=animate.STANDARD_GRAVITY,
            colliders=shapekit.RayScene(ball),
        )
        sheet.step(1e-3, 40)
        return sheet.positions, sheet.velocities

    def flock():
        rng = np.random.default_rng(2)
        birds = animate.Flock(
            rng.uniform(-3, 3, (6000, 3)), rng.normal(size=(6000, 3)), radius=0.4, separation_radius=0.2
        )
        birds.step(0.05, 10)
        return birds.positions, birds.velocities

    picture = np.random.default_rng(3).uniform(size=(256, 256, 3)).astype(np.float32)

    def warp():
        return animate.warp_image(
            picture, [[10, 10, 200, 40], [30, 220, 240, 200]], [[20, 5, 210, 50], [25, 230, 235, 190]]
        )

    return {
        "cloth steps": cloth,
        "flock steps": flock,
        "image warp": warp,
        "load ply": lambda: _arrays(shapekit.load(inputs["folder"] / "ball.ply")),
        "load obj": lambda: _arrays(shapekit.load(inputs["folder"] / "ball.obj")),
        "topology": lambda: ball.topology(),
        "vertex normals": lambda: ball.vertex_normals("angle"),
        "subdivide catmull-clark": lambda: _arrays(shapekit.subdivide(spot, "catmull-clark", 3)),
        "subdivide loop": lambda: _arrays(shapekit.subdivide(inputs["small"], "loop", 2)),
        "ray intersect": intersect,
        "closest point": lambda: shapekit.RayScene(ball).closest_point(inputs["origins"][:500]).point,
        "mesh_to_level_set": level_set,
        "render": lambda: shapekit.render(ball, inputs["camera"], shading="phong"),
        "boolean": lambda: _triangle_set(csg.union(inputs["small"], inputs["other"])),
    }


def assert_equal_results(name, got, expected):
    if isinstance(expected, shapekit.Topology):
        assert got == expected, name
        return
    if isinstance(expected, np.ndarray):
        got, expected = (got,), (expected,)
    for g, e in zip(got, expected):
        np.testing.assert_array_equal(g, e, err_msg=name)


def test_concurrent_heavy_calls_equal_the_single_threaded_results(inputs):
    # The C++ paths are what is under test; checked mode (its numpy references) is off here,
    # in every thread (checked() is per thread), to keep the run short under SHAPEKIT_CHECK=1.
    operations = heavy_operations(inputs)
    with shapekit.checked(False):
        expected = {name: op() for name, op in operations.items()}
    # Every operation N_THREADS * ROUNDS times, interleaved, so different operations overlap too.
    jobs = [name for _ in range(N_THREADS * ROUNDS // 2) for name in operations]
    start = threading.Barrier(N_THREADS)

    def call(name):
        with shapekit.checked(False):
            return name, operations[name]()

    def first(name):
        start.wait()  # the first wave starts together
        return call(name)

    with ThreadPoolExecutor(N_THREADS) as pool:
        futures = [pool.submit(first if i < N_THREADS else call, name) for i, name in enumerate(jobs)]
        results = [f.result() for f in futures]
    assert len(results) == len(jobs)
    for name, result in results:
        assert_equal_results(name, result, expected[name])


def test_checked_mode_is_per_thread(inputs):
    """shapekit.checked() in one thread does not switch it on in another."""
    seen = {}
    inside = threading.Event()
    done = threading.Event()

    def checked_thread():
        with shapekit.checked():
            inside.set()
            done.wait(5)
            seen["checked"] = shapekit.is_checked()

    def plain_thread():
        inside.wait(5)
        seen["plain"] = shapekit.is_checked()
        done.set()

    threads = [threading.Thread(target=checked_thread), threading.Thread(target=plain_thread)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    import os

    assert seen["checked"] is True
    assert seen["plain"] is (os.environ.get("SHAPEKIT_CHECK", "") not in ("", "0"))


@pytest.mark.parametrize(
    "name",
    [
        "subdivide catmull-clark",
        "mesh_to_level_set",
        "boolean",
        "ray intersect",
        "cloth steps",
        "flock steps",
        "image warp",
    ],
)
def test_the_gil_is_released_during_heavy_calls(inputs, name):
    """While the call runs in a thread, the main thread keeps running Python: the longest pause
    between its ticks stays well below the call's duration (a held GIL would stop it for all of it)."""
    if shapekit.is_checked():
        pytest.skip("checked mode runs the numpy reference, which holds the GIL")
    op = heavy_operations(inputs)[name]
    # Repeat the call so the window is long enough to measure on a loaded machine.
    repeat = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(repeat):
            op()
        single = time.perf_counter() - t0
        if single > 0.15 or repeat >= 64:
            break
        repeat *= 2
    finished = threading.Event()

    def worker():
        with warnings.catch_warnings():
            for _ in range(repeat):
                op()
        finished.set()

    ticks = []
    thread = threading.Thread(target=worker)
    thread.start()
    while not finished.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    thread.join()
    gaps = np.diff(ticks) if len(ticks) > 1 else np.array([math.inf])
    # Python-side work around each call (argument checks, wrapping) holds the GIL briefly.
    assert np.max(gaps) < 0.5 * single, f"{name}: main thread paused {np.max(gaps):.3f} s of {single:.3f} s"
