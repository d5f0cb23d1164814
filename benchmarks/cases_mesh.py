"""Benchmark cases of the mesh core: building, normals, adjacency, topology, file loading."""
from __future__ import annotations

import tempfile
from pathlib import Path

import shapekit
from run import SHARED, optional, torus


def run(suite, quick: bool) -> None:
    trimesh, o3d, igl, pymeshlab = optional("trimesh"), optional("open3d"), optional("igl"), optional("pymeshlab")
    n_major, n_minor = (100, 50) if quick else (1000, 500)  # 10k or 1M triangles
    vertices, faces = torus(n_major, n_minor)
    label = f"{len(faces) // 1000}k-face torus"

    mesh = shapekit.Mesh(vertices, faces)
    suite.case(f"build half-edge mesh, {label}", lambda: shapekit.Mesh(vertices, faces), {
        "trimesh (face adjacency)": trimesh and (lambda: trimesh.Trimesh(vertices, faces, process=False).face_adjacency),
    })
    _direct_builder_cases(suite, quick, trimesh, mesh)
    suite.case(f"vertex normals (area), {label}", lambda: mesh.vertex_normals("area"), {
        "trimesh": trimesh and (lambda: trimesh.Trimesh(vertices, faces, process=False).vertex_normals),
        "open3d": o3d and (lambda: o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(vertices),
                                                             o3d.utility.Vector3iVector(faces)).compute_vertex_normals()),
        "libigl": igl and (lambda: igl.per_vertex_normals(vertices, faces)),
    })
    suite.case(f"one-ring adjacency, {label}", lambda: mesh.vertex_neighbors(), {
        "trimesh": trimesh and (lambda: trimesh.Trimesh(vertices, faces, process=False).vertex_neighbors),
        "libigl": igl and (lambda: igl.adjacency_list(faces)),
    })
    suite.case(f"topology report (all fields), {label}", lambda: mesh.topology(), {
        "trimesh (euler, watertight, winding, bodies)": trimesh and (lambda: _trimesh_topology(trimesh, vertices, faces)),
    })

    # File loading on armadillo where ../shared has it (the torus otherwise), written by shapekit.
    source = SHARED / "armadillo.obj"
    files_mesh = shapekit.load(source) if source.is_file() and not quick else mesh
    with tempfile.TemporaryDirectory() as tmp:
        for ext in ("obj", "ply", "stl"):
            path = Path(tmp) / f"mesh.{ext}"
            files_mesh.save(path)
            # Peers parse into arrays; so does read_arrays. load() also builds the half-edge mesh.
            suite.case(f"read {ext.upper()} to arrays ({files_mesh.n_faces // 1000}k faces)", lambda p=path: shapekit.read_arrays(p), {
                "trimesh": trimesh and (lambda p=path: trimesh.load(p, process=False)),
                "open3d": o3d and (lambda p=path: o3d.io.read_triangle_mesh(str(p))),
                "libigl": igl and (lambda p=path: igl.read_triangle_mesh(str(p))),
                "pymeshlab": pymeshlab and (lambda p=path: pymeshlab.MeshSet().load_new_mesh(str(p))),
            })
            suite.case(f"load {ext.upper()} into a half-edge Mesh", lambda p=path: shapekit.load(p), {
                "trimesh (process=False)": trimesh and (lambda p=path: trimesh.load(p, process=False)),
            })


def _trimesh_topology(trimesh, vertices, faces):
    peer = trimesh.Trimesh(vertices, faces, process=False)
    return peer.euler_number, peer.is_watertight, peer.is_winding_consistent, peer.body_count, peer.area, peer.bounds


def _direct_builder_cases(suite, quick: bool, trimesh, torus_mesh) -> None:
    """Mesh from arrays on armadillo after two Loop steps (1.38M triangles; the torus in quick
    mode or where ../shared lacks it): the direct manifold builder against the general (splitting) one it
    falls back to, and trimesh building its edge and adjacency tables."""
    import numpy as np

    from shapekit import _core

    source = SHARED / "armadillo.obj"
    big = torus_mesh if quick or not source.is_file() else shapekit.subdivide(shapekit.load(source), "loop", 2)
    vertices, faces = big.vertices.copy(), big.faces.copy()
    offsets, indices = big.face_offsets.copy(), big.face_indices.copy()
    label = f"{big.n_faces / 1e6:.2f}M triangles" if big.n_faces >= 1e6 else f"{big.n_faces // 1000}k triangles"
    suite.case(f"Mesh from arrays, {label}", lambda: shapekit.Mesh(vertices, (offsets, indices)), {
        "general builder (the fallback, core only)":
            lambda: _core.HalfEdgeMesh(vertices, offsets, indices, general_builder=True),
        "trimesh (process=False) + edges + face adjacency":
            trimesh and (lambda: _trimesh_tables(trimesh, vertices, faces)),
    })
    suite.case(f"Mesh.copy, {label}", lambda: big.copy(), {
        "numpy copy of the arrays": lambda: (np.copy(vertices), np.copy(faces)),
    })


def _trimesh_tables(trimesh, vertices, faces):
    peer = trimesh.Trimesh(vertices, faces, process=False)
    return peer.edges_unique, peer.face_adjacency, peer.edges_face
