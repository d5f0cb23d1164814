"""The ``progress=`` callbacks of long operations: fractions from 0 to 1 that never decrease,
reported from the calling thread during the C++ work; False or an exception cancels the call
(nothing returned, the input unchanged); the result is the one without a callback; threads keep
their own callbacks apart; the CLI shows one bar for one long file."""

import os
import re
import subprocess
import sys
import threading

import numpy as np
import pytest

import shapekit
from shapekit import _progress, csg, pointcloud, primitives, processing, subdivision, volume
from shapekit.errors import Cancelled

# Larger inputs than the rest of the suite (each call runs ~0.2-2 s, so that the callback is
# called during it); checked mode would compare them with the numpy references for minutes.
pytestmark = [pytest.mark.slow, pytest.mark.unchecked]


@pytest.fixture(autouse=True)
def every_poll(monkeypatch):
    """The callback at every poll of the core (50 ms) instead of every 0.1 s: more fractions per call."""
    monkeypatch.setattr(_progress, "INTERVAL", 0.0)


def _sphere_cloud(n, seed=0):
    p = np.random.default_rng(seed).normal(size=(n, 3))
    p /= np.linalg.norm(p, axis=1)[:, None]
    return pointcloud.PointCloud(p, p)


def _ball(n=220):
    x = np.linspace(-1.2, 1.2, n)
    return np.sqrt(x[:, None, None] ** 2 + x[None, :, None] ** 2 + x[None, None, :] ** 2) - 1.0


def _two_spheres():
    # 81,920 faces each: about a second of work, so that reports come during it on a quiet machine
    # too (at 20,480 the difference finished between two 0.1 s reports).
    a = primitives.icosphere(6)
    return a, shapekit.Mesh(a.vertices * 0.8 + [0.5, 0.2, 0.1], a.face_indices.reshape(-1, 3))


def _mesh_arrays(mesh):
    return mesh.vertices, mesh.face_offsets, mesh.face_indices


def _occupancy_arrays(occupancy):
    """The count and bounds of the active voxels and the values at 200k lattice points around the
    sphere (its ~6.5e7 inside voxels, expanded, would take most of a gigabyte)."""
    ijk = np.random.default_rng(0).integers(-260, 260, size=(200_000, 3))
    return [occupancy.active_voxel_count], occupancy.index_bbox, occupancy.values_at(ijk)


# name -> (inputs, call(inputs, progress) -> result, result -> arrays compared)
CALLS = {
    "smooth_laplacian": (
        lambda: primitives.icosphere(6),
        lambda m, progress: processing.smooth_laplacian(m, 200, measure=False, progress=progress)[0],
        _mesh_arrays,
    ),
    "smooth_taubin cotangent": (
        lambda: primitives.icosphere(5),
        lambda m, progress: processing.smooth_taubin(m, 120, weights="cotangent", measure=False, progress=progress)[0],
        _mesh_arrays,
    ),
    "decimate quadric": (
        lambda: primitives.icosphere(6),
        lambda m, progress: processing.decimate(m, 0.02, measure=False, progress=progress)[0],
        _mesh_arrays,
    ),
    "decimate quadric regions": (
        lambda: subdivision.subdivide(primitives.icosphere(6), "loop", 1),
        lambda m, progress: processing.decimate(m, 0.01, measure=False, progress=progress)[0],
        _mesh_arrays,
    ),
    "decimate openmesh": (
        lambda: primitives.icosphere(5),
        lambda m, progress: processing.decimate(m, 0.05, method="openmesh", measure=False, progress=progress)[0],
        _mesh_arrays,
    ),
    "remesh_isotropic": (
        lambda: primitives.icosphere(3),
        lambda m, progress: processing.remesh_isotropic(m, 0.03, 2, measure=False, progress=progress)[0],
        _mesh_arrays,
    ),
    "subdivide catmull-clark": (
        lambda: primitives.icosphere(6),
        lambda m, progress: subdivision.subdivide(m, "catmull-clark", 2, progress=progress),
        _mesh_arrays,
    ),
    "subdivide loop": (
        # Three levels: the fraction stays 0 through OpenSubdiv's topology refinement (one call)
        # and moves after it, so the work after it must outlast the 50 ms poll: from a level-5
        # icosphere it took less once in a full parallel run ([0.0, 0.0, 0.0, 1.0]).
        lambda: primitives.icosphere(6),
        lambda m, progress: subdivision.subdivide(m, "loop", 3, progress=progress),
        _mesh_arrays,
    ),
    "subdivide sqrt3": (
        # OpenMesh's sqrt3 reports only between its levels, so the levels must outlast the 50 ms
        # poll: from a level-5 icosphere the first two took less on a quiet machine.
        lambda: primitives.icosphere(6),
        lambda m, progress: subdivision.subdivide(m, "sqrt3", 3, progress=progress),
        _mesh_arrays,
    ),
    "reconstruct screened": (
        lambda: _sphere_cloud(60000),
        lambda c, progress: pointcloud.reconstruct(c, depth=8, progress=progress),
        _mesh_arrays,
    ),
    "reconstruct cgal": (
        lambda: _sphere_cloud(8000),
        lambda c, progress: pointcloud.reconstruct(c, solver="cgal", progress=progress),
        _mesh_arrays,
    ),
    "mesh_to_level_set exact": (
        lambda: primitives.icosphere(4),
        lambda m, progress: volume.mesh_to_level_set(m, 0.012, progress=progress),
        lambda v: v.active_voxels(),
    ),
    "mesh_to_level_set openvdb": (
        lambda: primitives.icosphere(4),
        lambda m, progress: volume.mesh_to_level_set(m, 0.006, method="openvdb", progress=progress),
        lambda v: v.active_voxels(),
    ),
    "mesh_to_dense_sdf": (
        lambda: primitives.icosphere(3),
        lambda m, progress: volume.mesh_to_dense_sdf(m, 0.025, progress=progress),
        lambda r: r,
    ),
    "csg difference": (
        lambda: _two_spheres(),
        lambda ab, progress: csg.difference(ab[0], ab[1], progress=progress),
        _mesh_arrays,
    ),
    "marching_cubes": (
        lambda: _ball(),
        lambda a, progress: volume.marching_cubes(a, 0.0, 0.015, progress=progress),
        lambda r: r,
    ),
    "mesh_to_occupancy": (
        lambda: primitives.icosphere(5),
        lambda m, progress: volume.mesh_to_occupancy(m, 0.004, progress=progress),
        _occupancy_arrays,
    ),
    "Volume.smoothed": (
        lambda: volume.mesh_to_level_set(primitives.icosphere(4), 0.02),
        lambda v, progress: v.smoothed("mean", iterations=3, progress=progress),
        lambda v: v.active_voxels(),
    ),
    "Volume.offset": (
        lambda: volume.mesh_to_level_set(primitives.icosphere(4), 0.02),
        lambda v, progress: v.offset(0.05, progress=progress),
        lambda v: v.active_voxels(),
    ),
    "lod_chain": (
        lambda: primitives.icosphere(6),
        lambda m, progress: processing.lod_chain(m, (0.1, 0.02), measure=2000, progress=progress),
        lambda chain: [a for level in chain.levels for a in _mesh_arrays(level.mesh)] + [chain.errors],
    ),
    "subdivide_arrays": (
        lambda: primitives.icosphere(6),
        lambda m, progress: subdivision.subdivide_arrays(m, "catmull-clark", 2, progress=progress),
        lambda r: [r["vertices"], r["face_offsets"], r["face_indices"]],
    ),
    "reconstruct advancing_front": (
        lambda: _sphere_cloud(30000),
        lambda c, progress: pointcloud.reconstruct(c, "advancing_front", progress=progress),
        _mesh_arrays,
    ),
    "reconstruct level_set": (
        lambda: _sphere_cloud(20000),
        lambda c, progress: pointcloud.reconstruct(c, "level_set", radius=0.05, voxel_size=0.01, progress=progress),
        _mesh_arrays,
    ),
}


class Recorder:
    def __init__(self):
        self.fractions = []
        self.threads = set()

    def __call__(self, fraction):
        self.fractions.append(fraction)
        self.threads.add(threading.get_ident())


def _same(a, b):
    for x, y in zip(a, b):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))


@pytest.mark.parametrize("name", list(CALLS))
def test_fractions_rise_from_0_to_1_and_the_result_is_unchanged(name):
    make, call, arrays = CALLS[name]
    data = make()
    recorder = Recorder()
    with_progress = call(data, recorder)
    f = recorder.fractions
    assert f[0] == 0.0 and f[-1] == 1.0, f
    assert all(0.0 <= x <= 1.0 for x in f), f
    assert all(b >= a for a, b in zip(f, f[1:])), f"fractions went down: {f}"
    assert any(0.0 < x < 1.0 for x in f), f"no fraction reported during the work: {f}"
    assert recorder.threads == {threading.get_ident()}
    _same(arrays(with_progress), arrays(call(data, None)))


@pytest.mark.parametrize(
    "name",
    [
        "smooth_laplacian",
        "decimate quadric",
        "reconstruct screened",
        "mesh_to_dense_sdf",
        "mesh_to_occupancy",
        "Volume.smoothed",
        "Volume.offset",
        "lod_chain",
        "subdivide_arrays",
        "reconstruct advancing_front",
        "reconstruct level_set",
    ],
)
def test_false_cancels_and_leaves_the_input_intact(name):
    make, call, arrays = CALLS[name]
    data = make()
    before = [np.array(a, copy=True) for a in _inputs(data)]
    seen = []

    def stop_during_the_work(fraction):
        seen.append(fraction)
        return fraction == 0.0 or fraction == 1.0  # False at the first report from inside the C++ call

    with pytest.raises(Cancelled) as raised:
        call(data, stop_during_the_work)
    assert 0.0 <= raised.value.fraction < 1.0
    assert seen[-1] == raised.value.fraction and 1.0 not in seen
    for a, b in zip(before, _inputs(data)):
        np.testing.assert_array_equal(a, b)
    # The core is usable again, and the same call gives the result it gives without a callback.
    recorder = Recorder()
    _same(arrays(call(data, recorder)), arrays(call(data, None)))
    assert recorder.fractions[-1] == 1.0


def _inputs(data):
    if isinstance(data, volume.Volume):
        return list(data.active_voxels())
    if isinstance(data, pointcloud.PointCloud):
        return [data.points, data.normals]
    if isinstance(data, np.ndarray):
        return [data]
    return [data.vertices, data.face_offsets, data.face_indices]


def test_renormalized_reports_its_ends_and_cancels_before_the_work():
    # OpenVDB's re-solve has no steps to count: 0 and 1 around it; False at 0 does no work.
    band = volume.mesh_to_level_set(primitives.icosphere(4), 0.02)
    before = [np.array(a, copy=True) for a in _inputs(band)]
    recorder = Recorder()
    _same(band.renormalized(progress=recorder).active_voxels(), band.renormalized().active_voxels())
    assert recorder.fractions[0] == 0.0 and recorder.fractions[-1] == 1.0
    with pytest.raises(Cancelled) as raised:
        band.renormalized(progress=lambda f: False)
    assert raised.value.fraction == 0.0
    for a, b in zip(before, _inputs(band)):
        np.testing.assert_array_equal(a, b)


def test_an_exception_in_the_callback_propagates_from_the_call():
    mesh = primitives.icosphere(6)

    class Stop(Exception):
        pass

    def fail_during_the_work(fraction):
        if 0.0 < fraction:
            raise Stop(fraction)

    with pytest.raises(Stop) as raised:
        processing.smooth_laplacian(mesh, 10**6, measure=False, progress=fail_during_the_work)
    assert 0.0 < raised.value.args[0] < 1.0


def test_false_at_the_start_does_no_work():
    with pytest.raises(Cancelled) as raised:
        processing.smooth_laplacian(primitives.icosphere(7), 10**7, progress=lambda f: False)
    assert raised.value.fraction == 0.0


def test_the_final_call_comes_after_the_work_and_its_result_is_ignored():
    mesh = primitives.icosphere(3)
    smoothed, _ = processing.smooth_laplacian(mesh, 5, measure=False, progress=lambda f: f < 1.0)
    reference, _ = processing.smooth_laplacian(mesh, 5, measure=False)
    np.testing.assert_array_equal(smoothed.vertices, reference.vertices)


def test_a_progress_that_is_not_callable_is_a_type_error():
    with pytest.raises(TypeError, match="progress must be a callable"):
        processing.smooth_laplacian(primitives.icosphere(1), 1, progress=0.5)


def test_the_callback_comes_at_most_every_interval(monkeypatch):
    monkeypatch.setattr(_progress, "INTERVAL", 0.25)
    import time

    times = []
    processing.smooth_laplacian(
        primitives.icosphere(6), 3000, measure=False, progress=lambda f: times.append(time.perf_counter())
    )
    gaps = np.diff(times[1:-1])  # the first and last calls come from Python, before and after the work
    assert len(times) >= 4, times
    assert gaps.min() >= 0.24, gaps


def test_threads_keep_their_own_callbacks_and_cancel_only_their_own_call():
    meshes = [primitives.icosphere(6), primitives.icosphere(6)]
    recorders = [Recorder(), Recorder()]
    outcome = {}
    start = threading.Barrier(3)

    def run(i, cancel):
        def callback(fraction):
            recorders[i](fraction)
            return not (cancel and fraction > 0.2)

        start.wait()
        try:
            outcome[i] = processing.smooth_laplacian(meshes[i], 120, measure=False, progress=callback)[0]
        except Cancelled as error:
            outcome[i] = error

    threads = [threading.Thread(target=run, args=(0, True)), threading.Thread(target=run, args=(1, False))]
    for t in threads:
        t.start()
    start.wait()
    for t in threads:
        t.join()
    assert isinstance(outcome[0], Cancelled)
    reference = processing.smooth_laplacian(meshes[1], 120, measure=False)[0]
    np.testing.assert_array_equal(outcome[1].vertices, reference.vertices)
    for r in recorders:
        assert len(r.threads) == 1 and all(b >= a for a, b in zip(r.fractions, r.fractions[1:]))
    assert recorders[0].threads != recorders[1].threads
    assert recorders[1].fractions[-1] == 1.0 and 1.0 not in recorders[0].fractions
    assert any(0.0 < x < 1.0 for x in recorders[1].fractions)


def test_the_cli_shows_one_bar_for_one_long_file(tmp_path):
    source = tmp_path / "sphere.ply"
    primitives.icosphere(7).save(source)
    out = tmp_path / "small.ply"
    env = dict(os.environ)
    env.pop("SHAPEKIT_CHECK", None)
    run = subprocess.run(
        [sys.executable, "-m", "shapekit", "decimate", str(source), "-o", str(out), "-t", "0.01", "--progress"],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    percents = [int(p) for p in re.findall(r"(\d+)%\|", run.stderr)]
    assert any(0 < p < 100 for p in percents), run.stderr
    assert all(b >= a for a, b in zip(percents, percents[1:])), percents
    # The result line goes to stdout whole, not into the bar.
    assert re.fullmatch(
        rf"{re.escape(str(source))} -> {re.escape(str(out))}: 327680 -> \d+ faces, Hausdorff \S+\n", run.stdout
    )
    assert out.exists()


def test_the_cli_prints_each_result_line_whole_beside_the_bar(tmp_path):
    for i in range(3):
        primitives.icosphere(5).save(tmp_path / f"s{i}.ply")
    env = dict(os.environ)
    env.pop("SHAPEKIT_CHECK", None)
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "shapekit",
            "decimate",
            str(tmp_path / "s0.ply"),
            str(tmp_path / "s1.ply"),
            str(tmp_path / "s2.ply"),
            "-d",
            str(tmp_path / "out"),
            "-t",
            "0.1",
            "--progress",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert len(lines) == 3 and all(
        re.fullmatch(r"\S+s\d\.ply -> \S+: 20480 -> \d+ faces, Hausdorff \S+", x) for x in lines
    ), run.stdout
    assert "%|" in run.stderr


@pytest.mark.serial
def test_the_remesher_polls_through_its_projection(monkeypatch):
    """CGAL's projection onto the input reads one point per closest-point query: at one poll
    every 4096 reads the core went 0.4-0.5 s (once per iteration and at its end) without a poll,
    deaf to Ctrl-C and cancelling; at one every 64 the longest gaps were ~0.2 s, in the tangential
    relaxation's vertex normals (scalar products of face normals only, no point read), which
    poll every 256 products now: the longest gap is the 50 ms between two reports (0.07 s on a
    2-core machine at a load of 13)."""
    import time

    times = []
    remeshed, _ = processing.remesh_isotropic(
        primitives.icosphere(4), 0.02, 2, measure=False, progress=lambda f: times.append(time.perf_counter())
    )
    gaps = np.diff(times[1:-1])  # the first and last calls come from Python, before and after the work
    assert remeshed.n_faces > 50000 and len(times) > 5  # ~0.7 s of work on a quiet machine, reports 50 ms apart
    assert gaps.max() < 0.15, np.sort(gaps)[-5:]
