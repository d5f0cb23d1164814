"""Ctrl-C during long C++ calls: SIGINT sent to a subprocess while it runs one raises
KeyboardInterrupt within a second, the call returns nothing, and the next call works."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

# Each test times how soon Ctrl-C takes effect: make test runs them alone (see pyproject.toml).
pytestmark = pytest.mark.serial

# name -> (setup, the long call, a short call afterwards). Each long call is one call into the
# core that runs for several seconds or more uninterrupted on this machine (the test checks it
# was still running when the signal came); the short one checks that the core is usable again.
CALLS = {
    "smooth_laplacian": (
        "from shapekit import processing, primitives\nmesh = primitives.icosphere(6)",
        "processing.smooth_laplacian(mesh, 10**7)",
        "processing.smooth_laplacian(primitives.icosphere(1), 2)",
    ),
    "decimate quadric": (
        "from shapekit import processing, subdivision, primitives\n"
        "mesh = subdivision.subdivide(primitives.icosphere(7), 'loop', 2)",
        "processing.decimate(mesh, 0.001)",
        "processing.decimate(primitives.icosphere(2), 0.5)",
    ),
    "decimate openmesh": (
        "from shapekit import processing, primitives\nmesh = primitives.icosphere(7)",
        "processing.decimate(mesh, 0.01, method='openmesh')",
        "processing.decimate(primitives.icosphere(2), 0.5, method='openmesh')",
    ),
    "remesh_isotropic": (
        "from shapekit import processing, primitives\nmesh = primitives.icosphere(3)",
        "processing.remesh_isotropic(mesh, 0.004, iterations=50)",
        "processing.remesh_isotropic(primitives.icosphere(1), 0.5, iterations=1)",
    ),
    "poisson screened": (
        "import numpy as np\nfrom shapekit import pointcloud, primitives\n"
        "rng = np.random.default_rng(0)\np = rng.normal(size=(400000, 3))\np /= np.linalg.norm(p, axis=1)[:, None]\n"
        "cloud = pointcloud.PointCloud(p, p)",
        "pointcloud.reconstruct(cloud, depth=10)",
        "pointcloud.reconstruct(pointcloud.PointCloud(p[:2000], p[:2000]), depth=4)",
    ),
    "poisson cgal": (
        "import numpy as np\nfrom shapekit import pointcloud, primitives\n"
        "rng = np.random.default_rng(0)\np = rng.normal(size=(100000, 3))\np /= np.linalg.norm(p, axis=1)[:, None]\n"
        "cloud = pointcloud.PointCloud(p, p)",
        "pointcloud.reconstruct(cloud, solver='cgal')",
        "pointcloud.reconstruct(pointcloud.PointCloud(p[:2000], p[:2000]), solver='cgal')",
    ),
    # OpenSubdiv: the last level (15.7M quads) is one topology refinement and one interpolation
    # of several seconds each; the call stops within either.
    "subdivide catmull-clark": (
        "from shapekit import subdivision, primitives\nmesh = primitives.icosphere(6)",
        "subdivision.subdivide(mesh, 'catmull-clark', 4)",
        "subdivision.subdivide(primitives.icosphere(1), 'catmull-clark', 1)",
    ),
    "mesh_to_level_set exact": (
        "from shapekit import volume, primitives\nmesh = primitives.icosphere(5)",
        "volume.mesh_to_level_set(mesh, 0.004)",
        "volume.mesh_to_level_set(primitives.icosphere(2), 0.1)",
    ),
    "mesh_to_level_set openvdb": (
        "from shapekit import volume, primitives\nmesh = primitives.icosphere(5)",
        "volume.mesh_to_level_set(mesh, 0.0025, method='openvdb')",
        "volume.mesh_to_level_set(primitives.icosphere(2), 0.1, method='openvdb')",
    ),
    # One signed_distance_lattice call of 256^3 closest-point queries, polled per row.
    "mesh_to_dense_sdf": (
        "from shapekit import volume, primitives\nmesh = primitives.icosphere(4)",
        "volume.mesh_to_dense_sdf(mesh, 0.008)",
        "volume.mesh_to_dense_sdf(primitives.icosphere(1), 0.1)",
    ),
    "reconstruct advancing_front": (
        "import numpy as np\nfrom shapekit import pointcloud\n"
        "rng = np.random.default_rng(0)\np = rng.normal(size=(600000, 3))\np /= np.linalg.norm(p, axis=1)[:, None]\n"
        "cloud = pointcloud.PointCloud(p)",
        "pointcloud.reconstruct(cloud, 'advancing_front')",
        "pointcloud.reconstruct(pointcloud.PointCloud(p[:2000]), 'advancing_front')",
    ),
    "Volume.smoothed": (
        "from shapekit import volume, primitives\nvol = volume.mesh_to_level_set(primitives.icosphere(4), 0.01)",
        "vol.smoothed('median', width=3, iterations=10**6)",
        "vol.smoothed('mean', iterations=1)",
    ),
    "mesh_to_occupancy": (
        "from shapekit import volume, primitives\nmesh = primitives.icosphere(6)",
        "volume.mesh_to_occupancy(mesh, 0.001)",
        "volume.mesh_to_occupancy(primitives.icosphere(2), 0.1)",
    ),
    "Volume.offset": (
        "from shapekit import volume, primitives\nvol = volume.mesh_to_level_set(primitives.icosphere(4), 0.01)",
        "vol.offset(1.0)",
        "vol.offset(0.01)",
    ),
}

CHILD = r"""
import sys, time
{setup}
print("ready", flush=True)
start = time.time()
try:
    {call}
except KeyboardInterrupt:
    caught = time.time()
    {after}
    print(f"interrupted {{caught!r}} {{caught - start!r}}", flush=True)
else:
    print(f"returned {{time.time() - start!r}}", flush=True)
"""


@pytest.mark.parametrize("name", list(CALLS))
def test_ctrl_c_stops_a_long_call_within_a_second(name):
    setup, call, after = CALLS[name]
    script = textwrap.dedent(CHILD).format(setup=setup, call=call, after=after)
    env = dict(os.environ)
    env.pop("SHAPEKIT_CHECK", None)  # the numpy references would run in Python, not in the C++ call
    child = subprocess.Popen(
        [sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env
    )
    try:
        assert child.stdout.readline().strip() == "ready", child.stderr.read()
        time.sleep(1.5)  # well inside the C++ call
        sent = time.time()
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 0, err[-3000:]
    words = out.split()
    assert words[0] == "interrupted", f"the call {words[0]} (after {words[1]} s) instead of stopping"
    caught, ran = float(words[1]), float(words[2])
    assert ran > 1.4  # the call was still running when the signal came
    assert caught - sent < 1.0, f"KeyboardInterrupt came {caught - sent:.2f} s after SIGINT"
