"""Benchmark cases of the half-edge mesh: building it, adjacency, the topology report on a built
mesh, copying. File loading, normals from arrays and the topology report from a file are in
cases_core.py."""

from __future__ import annotations

import meshlib_peer
import shapekit
from run import SHARED, optional, torus


def run(suite, quick: bool) -> None:
    trimesh, igl = optional("trimesh"), optional("igl")
    n_major, n_minor = (100, 50) if quick else (1000, 500)  # 10k or 1M triangles
    vertices, faces = torus(n_major, n_minor)
    label = f"{len(faces) // 1000}k-face torus"

    mesh = shapekit.Mesh(vertices, faces)
    suite.case(
        f"build half-edge mesh, {label}",
        lambda: shapekit.Mesh(vertices, faces),
        {
            "trimesh (face adjacency)": trimesh
            and (lambda: trimesh.Trimesh(vertices, faces, process=False).face_adjacency),
        },
    )
    _direct_builder_cases(suite, quick, trimesh, mesh)
    suite.case(
        f"one-ring adjacency, {label}",
        lambda: mesh.vertex_neighbors(),
        {
            "trimesh": trimesh and (lambda: trimesh.Trimesh(vertices, faces, process=False).vertex_neighbors),
            "libigl": igl and (lambda: igl.adjacency_list(faces)),
        },
    )
    suite.case(
        f"topology report (all fields), {label}",
        lambda: mesh.topology(),
        {
            "meshlib (from arrays: V-E+F, holes, components, closed)": meshlib_peer.peer(
                lambda: meshlib_peer.topology(meshlib_peer.mesh(vertices, faces))
            ),
            "trimesh (euler, watertight, winding, bodies)": trimesh
            and (lambda: _trimesh_topology(trimesh, vertices, faces)),
        },
    )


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
    suite.case(
        f"Mesh from arrays, {label}",
        lambda: shapekit.Mesh(vertices, (offsets, indices)),
        {
            "general builder (the fallback, core only)": lambda: _core.mesh.HalfEdgeMesh(
                vertices, offsets, indices, general_builder=True
            ),
            "trimesh (process=False) + edges + face adjacency": trimesh
            and (lambda: _trimesh_tables(trimesh, vertices, faces)),
        },
    )
    suite.case(
        f"Mesh.copy, {label}",
        lambda: big.copy(),
        {
            "numpy copy of the arrays": lambda: (np.copy(vertices), np.copy(faces)),
        },
    )


def _trimesh_tables(trimesh, vertices, faces):
    peer = trimesh.Trimesh(vertices, faces, process=False)
    return peer.edges_unique, peer.face_adjacency, peer.edges_face
