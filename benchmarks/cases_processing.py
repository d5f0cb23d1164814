"""Benchmark cases of mesh processing: quadric decimation of a 1M-face mesh to 10k faces, ours
(method="quadric") and OpenMesh's two decimaters, against Open3D, fast-simplification,
PyMeshLab, MeshLib and trimesh (with each result's Hausdorff distance to the input beside the
time), Laplacian and Taubin smoothing of 1M vertices (MeshLib's relaxation beside the Laplacian),
and an LOD chain. Quick mode: a 5k-face sphere to 500 faces."""

from __future__ import annotations

import time
import warnings

import numpy as np

import meshlib_peer
import shapekit
from run import SHARED, optional, torus
from shapekit import processing
from shapekit.primitives import icosphere


def _input_mesh(quick: bool):
    """About 1M triangles: armadillo after two Loop steps (1.38M) where ../shared exists, a
    1M-face torus otherwise; quick: a 20k-face icosphere."""
    if quick:
        return icosphere(4), "icosphere 5k"
    armadillo = SHARED / "armadillo.obj"
    if armadillo.is_file():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            base = shapekit.load(armadillo)
        return shapekit.subdivide(base, "loop", 2), "armadillo (Loop x2)"
    v, f = torus(1000, 500)
    return shapekit.Mesh(v, f), "torus"


def _peers(v, f, target):
    """Each installed peer's quadric decimation of (v, f) to about `target` faces, returning
    (vertices, faces)."""
    o3d, fast, ml, trimesh = (
        optional("open3d"),
        optional("fast_simplification"),
        optional("pymeshlab"),
        optional("trimesh"),
    )
    peers = {}
    if o3d:

        def open3d_run():
            m = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(v), o3d.utility.Vector3iVector(f))
            out = m.simplify_quadric_decimation(target_number_of_triangles=target)
            return np.asarray(out.vertices), np.asarray(out.triangles)

        peers["open3d"] = open3d_run
    else:
        peers["open3d"] = None
    peers["fast-simplification"] = fast and (lambda: fast.simplify(v, f, target_count=target))
    peers["meshlib"] = meshlib_peer.peer(lambda: meshlib_peer.decimate(v, f, target))
    if ml:

        def meshlab_run():
            ms = ml.MeshSet()
            ms.add_mesh(ml.Mesh(v, f))
            ms.meshing_decimation_quadric_edge_collapse(
                targetfacenum=target, preservetopology=True, preserveboundary=True
            )
            out = ms.current_mesh()
            return out.vertex_matrix(), out.face_matrix()

        peers["pymeshlab"] = meshlab_run
    else:
        peers["pymeshlab"] = None
    # trimesh's simplify_quadric_decimation calls fast-simplification: listed for completeness.
    peers["trimesh"] = (
        trimesh
        and fast
        and (
            lambda: (lambda m: (m.vertices, m.faces))(
                trimesh.Trimesh(v, f, process=False).simplify_quadric_decimation(face_count=target)
            )
        )
    )
    return peers


# Our variants: the quadric default (regions decimated concurrently first on large meshes), the
# same in one exact greedy order, and OpenMesh's two decimaters.
OURS = {
    "quadric": dict(method="quadric"),
    "quadric exact greedy": dict(method="quadric", parallel=False),
    "openmesh": dict(method="openmesh"),
    "multiple-choice": dict(method="multiple-choice"),
}


def decimation(
    suite, quick: bool, mesh=None, label: str = "", variants=tuple(OURS), peer_names=None, target=None, repeats: int = 1
) -> None:
    """The decimation rows: each of our `variants` and each peer (`peer_names`, default all) run
    `repeats` times (the best time counts) on the same input to `target` faces (default 10k,
    quick 500), with time and Hausdorff distance to the input."""
    if mesh is None:
        mesh, label = _input_mesh(quick)
    if target is None:
        target = 500 if quick else 10000
    # Writable copies: a Mesh's face array is read-only, which fast-simplification refuses.
    v, f = np.array(mesh.vertices, np.float64), np.array(mesh.faces)
    # Decimation runs once per library (seconds at full size) and the same result gives the
    # quality: the symmetric Hausdorff distance to the input, same sampling for everyone.
    peers = {name: fn for name, fn in _peers(v, f, target).items() if peer_names is None or name in peer_names}
    ours = {name: (lambda o=OURS[name]: processing.decimate(mesh, target, measure=False, **o)[0]) for name in variants}
    diagonal = float(np.linalg.norm(np.ptp(v, axis=0)))
    timed = {}
    for name, fn in {**{f"shapekit {k}": f_ for k, f_ in ours.items()}, **peers}.items():
        if fn is None:
            timed[name] = None
            continue
        try:
            # Best of `repeats` calls, and of more (up to 5x) while they take under 0.3 s in all:
            # a 20 ms call needs more than three tries on a shared machine to show its time.
            seconds, spent, calls = float("inf"), 0.0, 0
            while calls < repeats or (spent < 0.3 and calls < 5 * repeats):
                start = time.perf_counter()
                result = fn()
                took = time.perf_counter() - start
                seconds, spent, calls = min(seconds, took), spent + took, calls + 1
            out = result if isinstance(result, shapekit.Mesh) else shapekit.Mesh(*result)
            h = processing.hausdorff(mesh, out, samples=100000)
            timed[name] = {
                "seconds": seconds,
                "faces": out.n_faces,
                "hausdorff_max": h.max / diagonal,
                "hausdorff_mean": h.mean / diagonal,
            }
        except Exception as error:  # a peer that cannot do this input is reported, not fatal
            timed[name] = {"error": f"{type(error).__name__}: {error}"[:120]}
    for variant in ours:
        mine = timed[f"shapekit {variant}"]
        row = {
            "case": f"decimate {label} {mesh.n_faces // 1000}k -> {target}, {variant}",
            "shapekit_s": mine["seconds"],
            "quality": timed,
            "peers": {},
        }
        for name in peers:
            theirs = timed[name]
            row["peers"][name] = (
                theirs
                if theirs is None or "error" in theirs
                else {"seconds": theirs["seconds"], "ratio": theirs["seconds"] / mine["seconds"]}
            )
        suite.rows.append(row)
        suite.print_row(row)
    for name, q in timed.items():
        if q and "error" not in q:
            print(
                f"    quality {name:<33} {q['faces']:>7} faces {q['seconds']:6.2f} s  Hausdorff max "
                f"{q['hausdorff_max']:.2e}, mean {q['hausdorff_mean']:.2e} (of the bbox diagonal)"
            )


def _tenth(suite, quick: bool, inputs) -> None:
    """Our default decimation of each (mesh, label) to a tenth of its faces against
    fast-simplification and Open3D, best of 3."""
    for mesh, label in inputs:
        target = mesh.n_faces // 10
        target -= (mesh.n_faces - target) % 2  # closed meshes lose faces in pairs
        decimation(
            suite,
            quick,
            mesh,
            label,
            variants=("quadric",),
            peer_names=("fast-simplification", "open3d"),
            target=target,
            repeats=3,
        )


def ten_percent(suite, quick: bool) -> None:
    """Issue 22's rows: our default decimation to a tenth of the faces against fast-simplification
    (and Open3D) on armadillo (86k), an icosphere of level 6 (82k) and a 50k-face torus; quick:
    an icosphere of level 4."""
    inputs = [(icosphere(4), "icosphere")] if quick else [(icosphere(6), "icosphere")]
    if not quick:
        if (SHARED / "armadillo.obj").is_file():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                inputs.insert(0, (shapekit.load(SHARED / "armadillo.obj"), "armadillo"))
        inputs.append((shapekit.Mesh(*torus(250, 100)), "torus"))
    _tenth(suite, quick, inputs)


def large_regular(suite, quick: bool) -> None:
    """The same on large regular meshes: an icosphere of level 8 (1.31M faces) and a 1M-face
    torus; nothing in quick mode."""
    if not quick:
        _tenth(suite, quick, [(icosphere(8), "icosphere"), (shapekit.Mesh(*torus(1000, 500)), "torus")])


def core_cpu(repeats: int = 15) -> None:
    """CPU time (all threads, best of `repeats`) of the core decimation call alone on issue 22's
    meshes, regions and exact greedy, beside fast-simplification's and the half-edge build's."""
    from shapekit import _core

    fast = optional("fast_simplification")
    inputs = [(icosphere(6), "icosphere level 6"), (shapekit.Mesh(*torus(250, 100)), "torus 250 x 100")]
    if (SHARED / "armadillo.obj").is_file():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            inputs.insert(0, (shapekit.load(SHARED / "armadillo.obj"), "armadillo"))
    options = dict(
        max_error=-1.0,
        lock_boundary=True,
        feature_angle=-1.0,
        max_normal_deviation=90.0,
        min_aspect_ratio=-1.0,
        method="quadric",
        random_samples=8,
    )

    def cpu(fn):
        best = float("inf")
        for _ in range(repeats):
            start = time.process_time()
            fn()
            best = min(best, time.process_time() - start)
        return f"{best * 1e3:.0f} ms"

    print("| input | regions (default) | exact greedy | fast-simplification | building the half-edge mesh |")
    for mesh, label in inputs:
        v, f = np.array(mesh.vertices), np.array(mesh.faces, dtype=np.int32)
        target = mesh.n_faces // 10
        target -= (mesh.n_faces - target) % 2
        he = mesh._he
        cells = [cpu(lambda: shapekit.Mesh(v, f)._he)]
        for parallel in (True, False):
            cells.insert(-1, cpu(lambda: _core.processing.decimate_levels(he, [target], **options, parallel=parallel)))
        cells.insert(-1, cpu(lambda: fast.simplify(v, f, target_count=target)) if fast else "-")
        print(f"| {label} | " + " | ".join(cells) + " |", flush=True)


def run(suite, quick: bool) -> None:
    mesh, label = _input_mesh(quick)
    # Writable copies: Open3D refuses the Mesh's read-only face array.
    v, f = np.array(mesh.vertices, np.float64), np.array(mesh.faces)
    decimation(suite, quick, mesh, label)
    ten_percent(suite, quick)
    large_regular(suite, quick)

    # Smoothing 1M vertices (quick: 10k), 10 iterations.
    smooth_mesh = mesh
    o3d = optional("open3d")
    o3d_mesh = o3d and o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(v), o3d.utility.Vector3iVector(f))
    n_k = smooth_mesh.n_vertices // 1000
    suite.case(
        f"Laplacian smoothing x10, {n_k}k vertices",
        lambda: processing.smooth_laplacian(smooth_mesh, 10, 0.5, measure=False),
        {
            "open3d": o3d and (lambda: o3d_mesh.filter_smooth_laplacian(number_of_iterations=10, lambda_filter=0.5)),
            "meshlib relax (from arrays)": meshlib_peer.peer(lambda: meshlib_peer.smooth_relax(v, f, 10, 0.5)),
            "trimesh": optional("trimesh")
            and (
                lambda: optional("trimesh").smoothing.filter_laplacian(
                    optional("trimesh").Trimesh(v, f, process=False),
                    lamb=0.5,
                    iterations=10,
                    implicit_time_integration=False,
                    volume_constraint=False,
                )
            ),
        },
    )
    suite.case(
        f"Taubin smoothing x10, {n_k}k vertices",
        lambda: processing.smooth_taubin(smooth_mesh, 10, 0.5, -0.53, measure=False),
        {
            "open3d": o3d
            and (lambda: o3d_mesh.filter_smooth_taubin(number_of_iterations=10, lambda_filter=0.5, mu=-0.53)),
            "trimesh": optional("trimesh")
            and (
                lambda: optional("trimesh").smoothing.filter_taubin(
                    optional("trimesh").Trimesh(v, f, process=False), lamb=0.5, nu=0.53, iterations=10
                )
            ),
        },
    )
    suite.case(
        f"cotangent Laplacian x10, {n_k}k vertices",
        lambda: processing.smooth_laplacian(smooth_mesh, 10, 0.5, weights="cotangent", measure=False),
        {},
    )

    # The LOD chain once: one decimation pass plus a Hausdorff measure per level.
    start = time.perf_counter()
    processing.lod_chain(mesh, [0.5, 0.25, 0.125, 0.0625], measure=20000)
    row = {
        "case": f"LOD chain 1/2..1/16 with errors, {mesh.n_faces // 1000}k faces",
        "shapekit_s": time.perf_counter() - start,
        "peers": {},
    }
    suite.rows.append(row)
    suite.print_row(row)


if __name__ == "__main__":
    # Only the decimation rows to a tenth: python benchmarks/cases_processing.py [--quick] [--large];
    # --cpu: the CPU time of the core call alone
    import sys

    from run import Suite

    if "--cpu" in sys.argv:
        core_cpu()
    else:
        (large_regular if "--large" in sys.argv else ten_percent)(Suite(repeats=3), "--quick" in sys.argv)
