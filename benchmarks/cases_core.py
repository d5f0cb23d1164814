"""Benchmark cases of the mesh core as a user meets it, each from what the user has to what the
user wants, set-up included, against libigl, MeshLib, Open3D and trimesh:

- loading a PLY / STL / OBJ / OFF file into a mesh object (an 80k-face icosphere, a 50k-face
  torus and armadillo, written by shapekit), and shapekit's arrays path (``io.read_arrays``)
  beside the same peer times;
- the topology report from a file (load + ``Mesh.topology()``) against each peer's load plus
  its own topology queries;
- midpoint and Loop subdivision x2 of armadillo returning a mesh, and the arrays-only path;
- vertex normals from vertex and face arrays;
- memory held by a 1M-triangle mesh loaded from PLY, relative to its vertex and face arrays,
  before and after half-edge navigation is asked for (each library in a fresh process).

Quick mode: a 1280-face icosphere and a 400-face torus, one round each.
"""

from __future__ import annotations

import contextlib
import ctypes
import gc
import json
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

import meshlib_peer
import shapekit
from cases_csg import afresh
from run import SHARED, optional, torus
from shapekit.primitives import icosphere

FORMATS = ("ply", "stl", "obj", "off")


def _inputs(quick: bool):
    """(label, Mesh) of the generated meshes and armadillo (full mode, where ../shared has it)."""
    level, (n_major, n_minor) = (3, (20, 10)) if quick else (6, (250, 100))
    sphere = icosphere(level)
    meshes = [
        (f"{sphere.n_faces // 1000}k-face icosphere" if not quick else f"{sphere.n_faces}-face icosphere", sphere),
        (
            f"{2 * n_major * n_minor // 1000}k-face torus" if not quick else f"{2 * n_major * n_minor}-face torus",
            shapekit.Mesh(*torus(n_major, n_minor)),
        ),
    ]
    armadillo = SHARED / "armadillo.obj"
    if not quick and armadillo.is_file():
        meshes.append((f"armadillo ({_quiet_load(armadillo).n_faces // 1000}k faces)", _quiet_load(armadillo)))
    return meshes


def _quiet_load(path, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return shapekit.load(path, **options)


def _load_options(ext: str):
    # STL stores a soup; welded by exact position it is the indexed mesh MeshLib and trimesh give.
    return {"weld": True} if ext == "stl" else {}


def _load_peers(path: Path, igl, o3d, trimesh):
    """Each peer's ordinary call from a file to its mesh object. libigl and Open3D return an STL
    as the soup it stores; MeshLib and trimesh weld it."""
    p = str(path)
    soup = " (soup)" if path.suffix == ".stl" else ""
    return {
        f"libigl{soup}": igl and (lambda: igl.read_triangle_mesh(p)),
        "meshlib": meshlib_peer.peer(lambda: meshlib_peer.load(p)),
        f"open3d{soup}": o3d and (lambda: o3d.io.read_triangle_mesh(p)),
        "trimesh": trimesh and (lambda: trimesh.load(p)),
    }


def _loading(suite, meshes, igl, o3d, trimesh, folder: Path) -> None:
    for label, mesh in meshes:
        for ext in FORMATS:
            path = folder / f"{label.split()[0]}.{ext}"
            mesh.save(path)
            options = _load_options(ext)
            welded = " (welded)" if options else ""
            row = suite.case(
                f"load {ext.upper()}{welded} -> mesh, {label}",
                lambda: _quiet_load(path, **options),
                _load_peers(path, igl, o3d, trimesh),
            )
            if options:
                suite.beside("  same, soup (weld=False)", lambda: _quiet_load(path), row)
            suite.beside(
                f"  same, arrays (io.read_arrays{', weld=True' if options else ''})",
                lambda: shapekit.io.read_arrays(path, **options),
                row,
            )


def _trimesh_topology(trimesh, path):
    peer = trimesh.load(str(path))
    return peer.euler_number, peer.is_watertight, peer.is_winding_consistent, peer.body_count


def _igl_topology(igl, path):
    _, faces = igl.read_triangle_mesh(str(path))
    return (
        igl.euler_characteristic(faces),
        igl.is_edge_manifold(faces)[0],
        igl.is_vertex_manifold(faces).all(),
        len(igl.boundary_loop_all(faces)),
        igl.facet_components(faces)[0],
    )


def _topology(suite, meshes, igl, trimesh, folder: Path) -> None:
    """Each library's file -> topology figures: shapekit the whole report (Euler characteristic,
    genus, boundary loops, components, edge and vertex manifoldness, orientation, volume, area);
    libigl read + Euler characteristic, edge and vertex manifoldness, boundary loops, face
    components; MeshLib load + V - E + F, holes, components, closed; trimesh load (merging
    vertices) + Euler number, watertight, winding consistency, body count."""
    for label, mesh in meshes:
        path = folder / f"{label.split()[0]}.ply"
        mesh.save(path)
        suite.case(
            f"topology report from a PLY file, {label}",
            lambda: _quiet_load(path).topology(),
            {
                "libigl": igl and (lambda: _igl_topology(igl, path)),
                "meshlib": meshlib_peer.peer(lambda: meshlib_peer.load_topology(path)),
                "trimesh": trimesh and (lambda: _trimesh_topology(trimesh, path)),
            },
        )


def _midpoint_arrays():
    """The arrays-only midpoint subdivision: subdivide_arrays where it takes the scheme, else the
    core call that subdivide() wraps (the same work without building the result's Mesh)."""
    probe = icosphere(0)
    try:
        shapekit.subdivision.subdivide_arrays(probe, "midpoint", 1)
        return "subdivision.subdivide_arrays", lambda m, k: shapekit.subdivision.subdivide_arrays(m, "midpoint", k)
    except (TypeError, ValueError):
        from shapekit import _core

        def core(m, k):
            offsets, indices = m.stored_faces()
            return _core.subdivision.subdivide_extra(
                np.ascontiguousarray(m.vertices[: m.n_stored_vertices]), offsets, indices, "midpoint", k
            )

        return "core call, no Mesh", core


def _o3d_mesh(o3d, v, f):
    return o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(v), o3d.utility.Vector3iVector(f))


def _trimesh_midpoint(trimesh, v, f, levels):
    for _ in range(levels):
        v, f = trimesh.remesh.subdivide(v, f)
    return v, f


def _subdivision(suite, quick: bool, igl, o3d, trimesh) -> None:
    armadillo = SHARED / "armadillo.obj"
    if quick or not armadillo.is_file():
        mesh, levels, label = icosphere(2), 1, "icosphere 320 faces"
    else:
        mesh, levels, label = _quiet_load(armadillo), 2, "armadillo"
    v = np.ascontiguousarray(mesh.vertices, np.float64)
    # Writable copies: Open3D's Vector3iVector refuses the Mesh's read-only face array.
    f32, f64 = np.array(mesh.faces, np.int32), np.array(mesh.faces, np.int64)
    out_faces = mesh.n_faces * 4**levels
    name, midpoint_arrays = _midpoint_arrays()
    row = suite.case(
        f"midpoint x{levels} -> Mesh, {label} {mesh.n_faces} -> {out_faces} faces",
        lambda: shapekit.subdivide(mesh, "midpoint", levels),
        {
            "libigl upsample": igl and (lambda: igl.upsample(v, f64, levels)),
            "open3d subdivide_midpoint": o3d and (lambda: _o3d_mesh(o3d, v, f32).subdivide_midpoint(levels)),
            "trimesh remesh.subdivide": trimesh and (lambda: _trimesh_midpoint(trimesh, v, f64, levels)),
        },
    )
    suite.beside(f"  same, arrays ({name})", lambda: midpoint_arrays(mesh, levels), row)
    row = suite.case(
        f"Loop x{levels} -> Mesh, {label} {mesh.n_faces} -> {out_faces} faces",
        lambda: shapekit.subdivide(mesh, "loop", levels),
        {
            "libigl loop": igl and (lambda: igl.loop(v, f64, levels)),
            "open3d subdivide_loop": o3d and (lambda: _o3d_mesh(o3d, v, f32).subdivide_loop(levels)),
            "trimesh remesh.subdivide_loop": trimesh
            and (lambda: trimesh.remesh.subdivide_loop(v, f64, iterations=levels)),
        },
    )
    suite.beside(
        "  same, arrays (subdivision.subdivide_arrays)",
        lambda: shapekit.subdivision.subdivide_arrays(mesh, "loop", levels),
        row,
    )


def _o3d_normals(o3d, v, f):
    peer = _o3d_mesh(o3d, v, f)
    peer.compute_vertex_normals()
    return np.asarray(peer.vertex_normals)


def _normals(suite, meshes, igl, o3d, trimesh) -> None:
    for label, mesh in meshes:
        v = np.ascontiguousarray(mesh.vertices, np.float64)
        f32, f64 = np.array(mesh.faces, np.int32), np.array(mesh.faces, np.int64)  # writable, as Open3D needs
        suite.case(
            f"vertex normals from arrays, {label}",
            lambda: shapekit.Mesh(v, f32).vertex_normals(),
            {
                "libigl per_vertex_normals": igl and (lambda: igl.per_vertex_normals(v, f64)),
                "meshlib computePerVertNormals": meshlib_peer.peer(lambda: meshlib_peer.vertex_normals(v, f32)),
                "open3d compute_vertex_normals": o3d and (lambda: _o3d_normals(o3d, v, f32)),
                "trimesh vertex_normals": trimesh and (lambda: trimesh.Trimesh(v, f64, process=False).vertex_normals),
            },
        )


# ------------------------------------------------------------------ memory


def _resident_bytes() -> int:
    """This process's resident set after a collection, with freed heap handed back to the system
    so that the figure is what is held, not what malloc keeps cached."""
    import psutil

    gc.collect()
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    return psutil.Process().memory_info().rss


def _probe_holders(library: str):
    """(load, navigate) for `library`: load returns the mesh object; navigate asks it for what
    needs connectivity (shapekit: a half-edge step; Open3D: its adjacency list; trimesh: face
    adjacency), None where the object has nothing more to build (MeshLib loads into a half-edge
    structure; libigl returns plain arrays)."""
    if library == "shapekit":
        return (lambda p: _quiet_load(p)), (lambda m: m.next_halfedge(0))
    if library == "libigl":
        import igl

        return (lambda p: igl.read_triangle_mesh(p)), None
    if library == "meshlib":
        if not meshlib_peer.available():
            raise ImportError("meshlib")
        return meshlib_peer.load, None  # a half-edge structure from the start
    if library == "open3d":
        import open3d as o3d

        return (lambda p: o3d.io.read_triangle_mesh(p)), (lambda m: m.compute_adjacency_list())
    if library == "trimesh":
        import trimesh

        return (lambda p: trimesh.load(p)), (lambda m: m.face_adjacency)
    raise ValueError(f"unknown library {library!r}")


def _memory_probe(library: str, path: str) -> dict:
    """Run in a fresh process: bytes held after loading `path`, and after navigation."""
    try:
        load, navigate = _probe_holders(library)
    except ImportError:
        return {"not_installed": True}
    before = _resident_bytes()
    mesh = load(path)
    loaded = _resident_bytes() - before
    result = {"loaded_bytes": loaded}
    if navigate is not None:
        navigate(mesh)
        result["navigated_bytes"] = _resident_bytes() - before
    del mesh
    return result


def _memory(suite, quick: bool, folder: Path) -> None:
    if optional("psutil") is None:
        print("   memory row skipped: psutil is not installed")
        return
    n_major, n_minor = (100, 50) if quick else (1000, 500)
    v, f = torus(n_major, n_minor)
    path = folder / "memory.ply"
    shapekit.Mesh(v, f).save(path)
    arrays = len(v) * 3 * 8 + len(f) * 3 * 4  # float64 vertices and int32 triangles
    held = {}
    for library in ("shapekit", "libigl", "meshlib", "open3d", "trimesh"):
        try:
            done = subprocess.run(
                [sys.executable, __file__, "--memory-probe", library, str(path)],
                capture_output=True,
                text=True,
                timeout=600,
                cwd=str(Path(__file__).parent),
            )
            held[library] = (
                json.loads(done.stdout.strip().splitlines()[-1])
                if done.returncode == 0
                else {"error": (done.stderr.strip().splitlines() or ["failed"])[-1][:120]}
            )
        except (subprocess.TimeoutExpired, IndexError, json.JSONDecodeError) as error:
            held[library] = {"error": f"{type(error).__name__}: {error}"[:120]}
    for result in held.values():
        for key in ("loaded", "navigated"):
            if f"{key}_bytes" in result:
                result[f"{key}_ratio"] = result[f"{key}_bytes"] / arrays
    row = {
        "case": f"memory held, {len(f) // 1000}k-triangle PLY",
        "kind": "memory",
        "array_bytes": arrays,
        "libraries": held,
    }
    suite.rows.append(row)
    print(f"{row['case']:<40} arrays {arrays / 1e6:.1f} MB (float64 vertices, int32 triangles); held / arrays:")
    for library, result in held.items():
        if result.get("not_installed"):
            print(f"    {library:<10} not installed")
            continue
        if "error" in result:
            print(f"    {library:<10} failed ({result['error']})")
            continue
        text = f"loaded {result['loaded_bytes'] / 1e6:7.1f} MB = x{result['loaded_ratio']:.2f}"
        if "navigated_bytes" in result:
            text += f"; after navigation {result['navigated_bytes'] / 1e6:7.1f} MB = x{result['navigated_ratio']:.2f}"
        print(f"    {library:<10} {text}", flush=True)


def _mesh_results(suite, quick: bool) -> None:
    """Operations that return a ``Mesh`` beside the same work as a core call on arrays. The only
    "peer" of these rows is that core call, so the ratio is core time / Mesh time: 1 means the
    wrapper costs nothing, 0.91 is the 1.1x bound. Decimation and smoothing run on the mesh's
    half-edge structure in both paths (built by the warm-up call)."""
    from shapekit import _cgal, _core, processing
    from shapekit.primitives import icosphere as sphere

    mesh = sphere(4 if quick else 7)
    other = sphere(4 if quick else 6).transformed(np.diag([1.0, 1.0, 1.0, 1.0]) + np.eye(4, k=3) * 0.5)
    target = mesh.n_faces // 10
    options = processing.decimation._decimation_options(None, "lock", None, 90.0, None, "quadric", 8)
    suite.case(
        f"decimate -> Mesh, {mesh.n_faces} -> {target} faces (no report distance)",
        lambda: processing.decimate(mesh, target, measure=False),
        {"core call": lambda: _core.processing.decimate_levels(mesh._he, [target], **options, parallel=True)},
    )
    suite.case(
        f"Laplacian smoothing x10 -> Mesh, {mesh.n_vertices} vertices",
        lambda: processing.smooth_laplacian(mesh, 10, measure=False),
        {"core call": lambda: _core.processing.smooth(mesh._he, 10, 0.5, 0.0, "uniform", True)},
    )
    suite.case(
        f"union -> Mesh, {mesh.n_faces} + {other.n_faces} faces",
        lambda: shapekit.csg.union(*afresh(mesh, other)),  # checked as the core call does
        {
            "core call": lambda: _cgal.csg.boolean(
                mesh.vertices,
                mesh.face_offsets,
                mesh.face_indices,
                other.vertices,
                other.face_offsets,
                other.face_indices,
                "union",
                "auto",
                True,
            )
        },
    )
    n = 48 if quick else 192
    x = np.linspace(-1.2, 1.2, n, dtype=np.float32)
    field = np.sqrt(x[:, None, None] ** 2 + x[None, :, None] ** 2 + x[None, None, :] ** 2) - 1.0
    step = float(x[1] - x[0])
    suite.case(
        f"marching cubes -> Mesh, {n}^3 samples",
        lambda: shapekit.volume.marching_cubes(field, 0.0, step),
        {"core call": lambda: _core.volume.marching_cubes(field, 0.0, step, (0.0, 0.0, 0.0))},
    )


def run(suite, quick: bool) -> None:
    igl, o3d, trimesh = optional("igl"), optional("open3d"), optional("trimesh")
    meshes = _inputs(quick)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        _loading(suite, meshes, igl, o3d, trimesh, folder)
        _topology(suite, meshes, igl, trimesh, folder)
        _subdivision(suite, quick, igl, o3d, trimesh)
        _normals(suite, meshes, igl, o3d, trimesh)
        _mesh_results(suite, quick)
        _memory(suite, quick, folder)


if __name__ == "__main__" and sys.argv[1:2] == ["--memory-probe"]:
    # A library not installed fails its probe with ImportError; the row then says so.
    print(json.dumps(_memory_probe(sys.argv[2], sys.argv[3])))
