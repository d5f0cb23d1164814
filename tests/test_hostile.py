"""Property suite: the main entry points driven with small random and degenerate meshes.

Meshes are built from a few small shapes and then damaged the way hostile input is: NaN and
infinite coordinates, coordinates scaled to 1e300 or 1e-300 or moved 1e15 away, repeated
vertices, zero-area and collapsed faces, faces glued back to back, holes, no faces at all.
Every operation runs in checked mode (its result compared with the numpy reference where one
exists), in a separate interpreter so that a crash fails the test instead of killing pytest.
The only outcomes allowed are a result whose arrays are well formed or a ValueError,
TypeError or MemoryError; a CheckError (result and reference disagree), any other exception,
a signal or a timeout fails. The run prints how many inputs were tried and how each operation
ended. A second part passes arrays in every layout (Fortran order, strided, read-only, other
dtypes, lists: the result must equal that of the contiguous copy) and of wrong shapes and dtypes
(which must raise), each kind once. ``SHAPEKIT_FUZZ_EXAMPLES`` sets the number of meshes
(default 40). In a build without CGAL its operations count as skipped. ``make fuzz SANITIZE=1``
runs the suite on the AddressSanitizer + UndefinedBehaviorSanitizer build, which the report
names."""

import os

import pytest

from conftest import run_isolated

# The worker runs every operation in checked mode itself, so the checked-mode pass leaves it out.
pytestmark = pytest.mark.unchecked

EXAMPLES = int(os.environ.get("SHAPEKIT_FUZZ_EXAMPLES", "40"))
# Set by make fuzz SANITIZE=1 (with PYTHONPATH naming the sanitized package's folder).
SANITIZED = os.environ.get("PYTHONPATH", "") if os.environ.get("SHAPEKIT_FUZZ_SANITIZED") else ""

WORKER = r'''
import collections, json, math, sys, tempfile, os
import numpy as np
from hypothesis import HealthCheck, given, settings, strategies as st

import shapekit
from shapekit import csg, primitives, processing, repair, subdivision, volume
from shapekit.errors import CGALUnavailableError, CheckError

ALLOWED = (ValueError, TypeError, MemoryError)
outcomes = collections.defaultdict(collections.Counter)
tried = 0
SHAPES = {
    "tetrahedron": (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]]),
                    np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])),
    "icosphere": (primitives.icosphere(1).vertices, primitives.icosphere(1).faces),
    "box": (primitives.box().vertices, primitives.box().faces),
    "pillow": (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]]), np.array([[0, 1, 2], [0, 2, 1]])),
    "grid": (np.array([[x, y, 0.0] for y in range(3) for x in range(3)]),
             np.array([[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4], [3, 4, 7], [3, 7, 6], [4, 5, 8], [4, 8, 7]])),
    "collapsed face": (np.eye(3), np.array([[0, 0, 0]])),
}
DAMAGE = ["none", "nan", "inf", "huge", "tiny", "far", "repeat vertex", "zero-area face", "flatten",
          "duplicate face", "flip face", "drop face", "no faces", "repeat index"]


@st.composite
def meshes(draw):
    name = draw(st.sampled_from(sorted(SHAPES)))
    v, f = (a.copy() for a in SHAPES[name])
    v = v.astype(float)
    damage = draw(st.lists(st.sampled_from(DAMAGE), min_size=1, max_size=3))
    for d in damage:
        i = draw(st.integers(0, len(v) - 1))
        j = draw(st.integers(0, len(f) - 1)) if len(f) else 0
        if d == "nan":
            v[i, draw(st.integers(0, 2))] = math.nan
        elif d == "inf":
            v[i, draw(st.integers(0, 2))] = draw(st.sampled_from([math.inf, -math.inf]))
        elif d == "huge":
            v = v * draw(st.sampled_from([1e20, 1e150, 1e300]))
        elif d == "tiny":
            v = v * draw(st.sampled_from([1e-20, 1e-150, 1e-300]))
        elif d == "far":
            v = v + np.array([draw(st.sampled_from([5e6, 1e15, 1e19])), 0, 0])
        elif d == "repeat vertex":
            v[i] = v[draw(st.integers(0, len(v) - 1))]
        elif d == "zero-area face" and len(f):
            a, b, c = f[j]
            v[c] = 0.5 * (v[a] + v[b])
        elif d == "flatten":
            v[:, 2] = 0
        elif d == "duplicate face" and len(f):
            f = np.vstack([f, f[j:j + 1]])
        elif d == "flip face" and len(f):
            f[j] = f[j][::-1]
        elif d == "drop face" and len(f):
            f = np.delete(f, j, axis=0)
        elif d == "no faces":
            f = f[:0]
        elif d == "repeat index" and len(f):
            f[j, 2] = f[j, 0]
    return name, damage, v, f


def well_formed(result):
    """Raise AssertionError naming the flaw when a mesh or an array in the result is malformed."""
    items = result if isinstance(result, tuple) else (result,)
    for item in items:
        if isinstance(item, shapekit.Mesh):
            assert item.vertices.ndim == 2 and item.vertices.shape[1] == 3, item.vertices.shape
            idx = item.face_indices
            assert idx.size == 0 or (idx.min() >= 0 and idx.max() < len(item.vertices)), "face index out of range"
            assert np.all(np.diff(item.face_offsets) >= 3), "a face with fewer than 3 corners"


def run(operation, call, record):
    sys.stderr.write(f"  {operation}\n")
    sys.stderr.flush()
    try:
        result = call()
    except CheckError:
        raise
    except CGALUnavailableError:  # a build without CGAL (-DSHAPEKIT_WITH_CGAL=OFF)
        outcomes[operation]["skipped (built without CGAL)"] += 1
        return None
    except ALLOWED as error:
        outcomes[operation][type(error).__name__] += 1
        return None
    except Exception as error:
        raise AssertionError(f"{operation} raised {type(error).__name__}: {error} on {record}") from error
    well_formed(result)
    outcomes[operation]["result"] += 1
    return result


def size_of(v):
    finite = v[np.all(np.isfinite(v), axis=1)]
    if len(finite) == 0:
        return 1.0
    d = float(np.linalg.norm(finite.max(axis=0) - finite.min(axis=0)))
    return d if math.isfinite(d) and d > 0 else 1.0


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck), database=None,
          derandomize=True)
@given(meshes())
def property_suite(case):
    global tried
    tried += 1
    name, damage, v, f = case
    record = f"{name} with {damage}: vertices {v.tolist()}, faces {f.tolist()}"
    sys.stderr.write(f"input {tried}: {record}\n")
    mesh = run("Mesh", lambda: shapekit.Mesh(v, f.reshape(-1, 3)), record)
    if mesh is None:
        return
    h = size_of(v)
    run("topology", mesh.topology, record)
    for scheme in ("loop", "catmull-clark", "sqrt3", "butterfly", "modified-butterfly", "doo-sabin", "midpoint"):
        if scheme in subdivision.SCHEMES:
            run(f"subdivide {scheme}", lambda: subdivision.subdivide(mesh, scheme, 1), record)
    run("smooth_laplacian", lambda: processing.smooth_laplacian(mesh, 2), record)
    run("smooth_taubin", lambda: processing.smooth_taubin(mesh, 2), record)
    run("decimate", lambda: processing.decimate(mesh, 0.5), record)
    run("remesh_isotropic", lambda: processing.remesh_isotropic(mesh, h / 3, iterations=1), record)
    run("fill_holes", lambda: processing.fill_holes(mesh), record)
    run("sample_surface", lambda: processing.sample_surface(mesh, 16), record)
    run("repair.clean", lambda: repair.clean(mesh), record)
    run("repair.triangulate", lambda: repair.triangulate(mesh), record)
    run("repair.orient_outward", lambda: repair.orient_outward(mesh), record)
    run("repair.weld_vertices", lambda: repair.weld_vertices(mesh, 1e-9 * h), record)
    other = primitives.box()
    for check in (True, False):
        run(f"csg.union check={check}", lambda: csg.union(mesh, other, check=check), record)
    scene = run("RayScene", lambda: shapekit.RayScene(mesh), record)
    if scene is not None:
        centre = np.nan_to_num(np.nanmean(np.where(np.isfinite(v), v, np.nan), axis=0))
        origins = centre + np.array([[0, 0, 3 * h], [3 * h, 0, 0], [0, 0, 0]])
        directions = np.array([[0, 0, -1.0], [-1.0, 0, 0], [0, 1.0, 0]])
        run("RayScene.intersect", lambda: scene.intersect(origins, directions), record)
        run("RayScene.contains", lambda: scene.contains(origins), record)
        run("RayScene.signed_distance", lambda: scene.signed_distance(origins), record)
    run("volume.mesh_to_level_set", lambda: volume.mesh_to_level_set(mesh, h / 8, max_memory=2**28), record)
    run("volume.mesh_to_unsigned_distance",
        lambda: volume.mesh_to_unsigned_distance(mesh, h / 8, max_memory=2**28), record)
    with tempfile.TemporaryDirectory() as tmp:
        for fmt in ("obj", "ply", "off", "stl"):
            path = os.path.join(tmp, "mesh." + fmt)
            if run(f"save {fmt}", lambda: shapekit.save(mesh, path), record) is not None or os.path.exists(path):
                run(f"load {fmt}", lambda: shapekit.load(path), record)


# ------------------------------------------------------------------ arrays in every layout
# Views with the same values (another layout, order, dtype or container) must give exactly the
# result of the contiguous float64 / int64 copy; arrays of a wrong shape or dtype must raise.
SAME = ["fortran", "every other row", "column slice", "read-only", "float32", "int64", "big-endian", "list"]
WRONG = ["two columns", "four columns", "extra axis", "flat", "complex", "strings", "object", "datetime"]


def variant(a, kind):
    a = np.asarray(a)
    if kind == "fortran":
        return np.asfortranarray(a)
    if kind == "every other row":
        return np.repeat(a, 2, axis=0)[::2]
    if kind == "column slice":
        wide = np.zeros((len(a), a.shape[1] + 2), a.dtype)
        wide[:, 1:-1] = a
        return wide[:, 1:-1]
    if kind == "read-only":
        b = a.copy()
        b.setflags(write=False)
        return b
    if kind == "float32":
        return a.astype(np.float32)
    if kind == "int64":
        return np.round(a).astype(np.int64)
    if kind == "big-endian":
        return a.astype(a.dtype.newbyteorder(">"))
    if kind == "list":
        return a.tolist()
    if kind == "two columns":
        return a[:, :2]
    if kind == "four columns":
        return np.hstack([a, a[:, :1]])
    if kind == "extra axis":
        return a[:, None, :]
    if kind == "flat":
        return a.ravel()[:-1]
    if kind == "complex":
        return a.astype(complex) + 1j
    if kind == "strings":
        return a.astype(str)
    if kind == "object":
        return np.array([[object()] * a.shape[1]] * len(a), dtype=object)
    if kind == "datetime":
        return np.zeros(a.shape, "datetime64[s]")
    raise AssertionError(kind)


def canonical(a, dtype=float):
    return np.ascontiguousarray(np.asarray(a), dtype=dtype)


def same_result(operation, got, expected, record):
    for g, e in zip(got, expected):
        if not np.array_equal(np.asarray(g), np.asarray(e), equal_nan=True):
            raise AssertionError(f"{operation}: a view gave a different result than its contiguous copy on {record}")


SPHERE = primitives.icosphere(2)
SPHERE_SCENE = shapekit.RayScene(SPHERE)


def array_operations(kind):
    """(name, input arrays, call on them) for each operation taking raw arrays."""
    rng = np.random.default_rng(len(kind))
    origins = rng.uniform(-2, 2, (6, 3)).round(2)
    directions = -origins + rng.uniform(-0.1, 0.1, (6, 3)).round(2)
    v, f = SPHERE.vertices.round(3), SPHERE.faces
    return [
        ("Mesh vertices", (v,), lambda x: (shapekit.Mesh(x, f).vertices,)),
        ("Mesh faces", (f,), lambda x: (shapekit.Mesh(v, x).face_indices,)),
        ("RayScene.intersect origins", (origins,), lambda x: (SPHERE_SCENE.intersect(x, directions).t,)),
        ("RayScene.intersect directions", (directions,), lambda x: (SPHERE_SCENE.intersect(origins, x).t,)),
        ("RayScene.contains", (origins,), lambda x: (SPHERE_SCENE.contains(x),)),
        ("RayScene.closest_point", (origins,), lambda x: (SPHERE_SCENE.closest_point(x).distance,)),
        ("PointCloud", (v,), lambda x: shapekit.PointCloud(x).knn(3)),
    ]


def outcome(call):
    try:
        return "result", call()
    except ALLOWED as error:
        return type(error).__name__, None


def array_suite():
    """Every kind of view and wrong array, once each (an enumeration, not a sample)."""
    global tried
    for kind in SAME + WRONG:
        tried += 1
        sys.stderr.write(f"input {tried}: arrays as {kind}\n")
        for name, (a,), call in array_operations(kind):
            integer = np.issubdtype(np.asarray(a).dtype, np.integer)
            if kind in ("float32", "int64") and integer:
                continue  # float32 face indices are not a view of the same values
            if kind == "four columns" and integer:
                continue  # faces of four corners are quads, a valid polygon mesh
            operation = f"{name} ({'same values' if kind in SAME else 'wrong'})"
            record = f"{name} as {kind}"
            x = variant(a, kind)
            result = run(operation, lambda: call(x), record)
            if kind in SAME:
                how, expected = outcome(lambda: call(canonical(x, np.int64 if integer else float)))
                if (how == "result") != (result is not None):
                    raise AssertionError(f"{operation}: {record} gave {'a result' if result is not None else 'an error'}"
                                         f", its contiguous copy {how}")
                if result is not None:
                    same_result(operation, result, expected, record)
            elif result is not None:
                raise AssertionError(f"{operation} accepted {record}")


with shapekit.checked():
    property_suite()
    array_suite()
with open("/proc/self/maps") as maps:
    sanitized = "libasan" in maps.read()
print(json.dumps({"inputs": tried, "array kinds": len(SAME + WRONG), "sanitized": sanitized,
                  "package": os.path.dirname(shapekit.__file__),
                  "outcomes": {k: dict(c) for k, c in sorted(outcomes.items())}}))
'''


def test_property_suite_over_degenerate_meshes():
    import json

    # A sanitizer's report (a stack per thread) is long: the tail shown reaches back to the input.
    out = run_isolated(f"EXAMPLES = {EXAMPLES}\n" + WORKER, timeout=60 + 10 * EXAMPLES, tail=30000)
    report = json.loads(out.strip().splitlines()[-1])
    if SANITIZED:  # make fuzz SANITIZE=1: the instrumented package, not the virtual environment's
        assert report["sanitized"] and report["package"].startswith(SANITIZED), report["package"]
    build = f" on the ASan + UBSan build in {report['package']}" if report["sanitized"] else ""
    print(f"\nproperty suite{build}: {report['inputs']} inputs")
    for operation, counts in report["outcomes"].items():
        print(f"  {operation}: {counts}")
    assert report["inputs"] == EXAMPLES + report["array kinds"]
    for name, counts in report["outcomes"].items():
        if name.endswith("(wrong)"):  # wrong shapes and dtypes: refused every time, never a result
            assert "result" not in counts and sum(counts.values()) > 0, (name, counts)
        elif not any(outcome.startswith("skipped") for outcome in counts):
            # Every operation ran at least once to a result: the suite exercises the code, not
            # only its checks.
            assert counts.get("result", 0) > 0, (name, counts)
