"""Benchmark cases of subdivision: Catmull-Clark on spot, Loop on armadillo, against the peers."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

import shapekit
from run import SHARED, optional
from shapekit.primitives import icosphere

CONTROL_MESH = Path(__file__).resolve().parents[1] / "tests" / "data" / "spot_control_mesh.obj"


def _load(path: Path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return shapekit.load(path)


def run(suite, quick: bool) -> None:
    trimesh, o3d, igl = optional("trimesh"), optional("open3d"), optional("igl")

    # Catmull-Clark: 3 levels of spot's quad mesh (quick: 1 level of its control mesh). No peer
    # here has Catmull-Clark (PyMeshLab does; it is not installed by `make bench`).
    quads = SHARED / "spot_quadrangulated.obj"
    if quick or not quads.is_file():
        mesh, levels = _load(CONTROL_MESH), 1
    else:
        mesh, levels = _load(quads), 3
    out = shapekit.subdivide(mesh, "catmull-clark", levels)
    suite.case(
        f"Catmull-Clark x{levels}, {mesh.n_faces} -> {out.n_faces} faces",
        lambda: shapekit.subdivide(mesh, "catmull-clark", levels),
        {},
    )

    # Catmull-Clark 3 levels of a 100k-quad torus (quick: 2.5k quads), and the same returning
    # arrays (no half-edge Mesh built for the result) to show the Mesh builder's share.
    n_major, n_minor = (50, 50) if quick else (500, 200)
    u, w = np.meshgrid(np.arange(n_major), np.arange(n_minor), indexing="ij")
    a = u * n_minor + w
    b = ((u + 1) % n_major) * n_minor + w
    c = ((u + 1) % n_major) * n_minor + (w + 1) % n_minor
    d = u * n_minor + (w + 1) % n_minor
    theta, phi = 2 * np.pi * u.ravel() / n_major, 2 * np.pi * w.ravel() / n_minor
    tv = np.stack([(2 + np.cos(phi)) * np.cos(theta), (2 + np.cos(phi)) * np.sin(theta), np.sin(phi)], 1)
    torus = shapekit.Mesh(tv, np.stack([a, b, c, d], -1).reshape(-1, 4))
    suite.case(
        f"Catmull-Clark x3, {torus.n_faces // 1000}k-quad torus",
        lambda: shapekit.subdivide(torus, "catmull-clark", 3),
        {},
    )
    suite.case(
        "  same, arrays out (subdivision.subdivide_arrays)",
        lambda: shapekit.subdivision.subdivide_arrays(torus, "catmull-clark", 3),
        {},
    )

    # Loop: 2 levels of armadillo (quick: 1 level of a 1280-face icosphere).
    armadillo = SHARED / "armadillo.obj"
    if quick or not armadillo.is_file():
        tri, levels = icosphere(3), 1
    else:
        tri, levels = _load(armadillo), 2
    v, f = np.ascontiguousarray(tri.vertices), np.ascontiguousarray(tri.faces)
    out = shapekit.subdivide(tri, "loop", levels)
    suite.case(
        f"Loop x{levels}, {tri.n_faces} -> {out.n_faces} faces",
        lambda: shapekit.subdivide(tri, "loop", levels),
        {
            "trimesh": trimesh and (lambda: trimesh.remesh.subdivide_loop(v, f, iterations=levels)),
            "libigl": igl and (lambda: igl.loop(v, f, levels)),
            "open3d": o3d
            and (
                lambda: o3d.geometry.TriangleMesh(
                    o3d.utility.Vector3dVector(v), o3d.utility.Vector3iVector(f)
                ).subdivide_loop(number_of_iterations=levels)
            ),
        },
    )
    suite.case(
        "  same, arrays out (subdivision.subdivide_arrays)",
        lambda: shapekit.subdivision.subdivide_arrays(tri, "loop", levels),
        {
            "trimesh": trimesh and (lambda: trimesh.remesh.subdivide_loop(v, f, iterations=levels)),
            "libigl": igl and (lambda: igl.loop(v, f, levels)),
        },
    )
