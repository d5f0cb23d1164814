"""Benchmark cases of exact Boolean operations (CGAL corefinement, auto and Nef engines) beside
manifold3d, MeshLib and trimesh.boolean, and CSG-tree re-evaluation after an edit beside a fresh one.
Run as a script (``taskset -c 1 python cases_csg.py ROUNDS CALLS``) it prints the CPU-time table of
benchmarks/README.md instead."""

from __future__ import annotations

import numpy as np

import meshlib_peer
import shapekit
from run import SHARED, optional
from shapekit import csg
from shapekit.primitives import uv_sphere


def _manifold(manifold3d, mesh):
    if hasattr(manifold3d, "Mesh64"):
        data = manifold3d.Mesh64(
            vert_properties=np.ascontiguousarray(mesh.vertices, np.float64),
            tri_verts=np.ascontiguousarray(mesh.faces, np.uint64),
        )
    else:
        data = manifold3d.Mesh(vert_properties=mesh.vertices.astype(np.float32), tri_verts=mesh.faces.astype(np.uint32))
    return manifold3d.Manifold(data)


def afresh(*meshes):
    """The meshes with their record of passed operand checks dropped, so that a timed checked
    Boolean checks them as a first call does (a repeated call with the same meshes skips them)."""
    for mesh in meshes:
        mesh._valid_operand = None
    return meshes


def _peers(a, b, op, manifold3d, trimesh, nef: bool):
    def peer_manifold():
        x, y = _manifold(manifold3d, a), _manifold(manifold3d, b)
        return {"union": x + y, "difference": x - y, "intersection": x ^ y}[op].to_mesh()

    def peer_trimesh():
        x, y = trimesh.Trimesh(a.vertices, a.faces, process=False), trimesh.Trimesh(b.vertices, b.faces, process=False)
        return getattr(trimesh.boolean, op)([x, y])

    peers = {"shapekit nef": lambda: getattr(csg, op)(a, b, engine="nef")} if nef else {}
    peers.update(
        {
            "manifold3d (float, not exact)": manifold3d and peer_manifold,
            "meshlib (float, not exact)": meshlib_peer.peer(
                lambda: meshlib_peer.boolean(a.vertices, a.faces, b.vertices, b.faces, op)
            ),
            "trimesh.boolean (manifold)": trimesh and peer_trimesh,
        }
    )
    return peers


def tree_leaf(i: int, sphere: int, box: int, dx: float = 0.0):
    """Leaf i of the benchmark's CSG tree: a box (even i) or a sphere (odd i) of ``box`` or
    ``sphere`` resolution, placed by a transform on a 4-wide grid so that it overlaps its
    neighbours (no coplanar faces); ``dx`` moves it along x."""
    from shapekit import transform

    shape = (
        csg.Primitive("uv_sphere", radius=0.5, resolution=sphere)
        if i % 2
        else csg.Primitive("box", size=0.8, resolution=box)
    )
    place = transform.translation([0.7 * (i % 4) + 0.03 * (i // 4) + dx, 0.7 * (i // 4), 0.04 * (i % 3)])
    return csg.Transform(place, shape, name=f"leaf{i}")


def balanced_union(nodes):
    """The balanced binary union of ``nodes``."""
    nodes = list(nodes)
    while len(nodes) > 1:
        nodes = [nodes[k] | nodes[k + 1] if k + 1 < len(nodes) else nodes[k] for k in range(0, len(nodes), 2)]
    return nodes[0]


def _tree_case(suite, quick: bool) -> None:
    n, sphere, box = (8, 46, 13) if quick else (32, 142, 41)  # ~2k or ~20k faces a leaf
    leaves = [tree_leaf(i, sphere, box) for i in range(n)]
    root = balanced_union(leaves)
    tree = csg.Tree(root)
    tree.evaluate()
    shift = [0.0]

    def edit_and_evaluate():
        shift[0] += 1e-3  # a placement never seen before, so the leaf's whole path is recomputed
        tree.replace("leaf5", tree_leaf(5, sphere, box, shift[0]))
        tree.evaluate()

    def fresh():
        afresh(*(leaf.child.mesh() for leaf in leaves))  # the leaves checked as in a new process
        csg.Tree(root).evaluate()

    suite.case(
        f"CSG tree of {n} boxes and spheres: re-evaluate after moving one leaf (vs a fresh evaluation)",
        edit_and_evaluate,
        {"shapekit, whole tree afresh": fresh},
    )


def run(suite, quick: bool) -> None:
    manifold3d, trimesh = optional("manifold3d"), optional("trimesh")
    if trimesh is not None and not hasattr(trimesh, "boolean"):
        trimesh = None
    sizes = [46] if quick else [46, 142, 448, 1002]  # uv-sphere resolutions: ~2k, 20k, 200k, 1M triangles each
    for resolution in sizes:
        a = uv_sphere(1.0, resolution=resolution)
        b = uv_sphere(1.0, center=(0.6, 0.2, 0.1), resolution=resolution)
        for op in ["union", "difference", "intersection"]:
            row = suite.case(
                f"{op} of two spheres ({a.n_faces} + {b.n_faces} triangles), exact auto",
                lambda a=a, b=b, op=op: getattr(csg, op)(*afresh(a, b)),
                _peers(a, b, op, manifold3d, trimesh, nef=not quick and resolution <= 46),
            )
            # Operands that passed the checks in an earlier call (a chain's previous result):
            # only the cheap checks and the result's self-intersection test run.
            suite.beside("  same, operands checked before", lambda a=a, b=b, op=op: getattr(csg, op)(a, b), row)
            # The same without the operands' checks (closed, oriented, self-intersection free...)
            # and the result's self-intersection test: what the exact operation itself costs.
            suite.beside("  same, check=False", lambda a=a, b=b, op=op: getattr(csg, op)(a, b, check=False), row)
    if not quick and (SHARED / "armadillo.obj").is_file():
        armadillo = shapekit.load(str(SHARED / "armadillo.obj"))
        extent = armadillo.vertices.max(axis=0) - armadillo.vertices.min(axis=0)
        moved = shapekit.Mesh(armadillo.vertices + 0.2 * extent * [1, 0.3, 0.1], armadillo.faces)
        suite.case(
            f"union of armadillo and a moved copy ({armadillo.n_faces} triangles each), exact auto",
            lambda: csg.union(*afresh(armadillo, moved)),
            _peers(armadillo, moved, "union", manifold3d, trimesh, nef=False),
        )
    _tree_case(suite, quick)


def _cpu_rows(rounds: int, calls: int) -> None:
    """The CPU-time table of benchmarks/README.md: union, difference and intersection of two
    ~20k-face uv-spheres, the armadillo union and the union of two ~200k-face uv-spheres (one
    call a round), shapekit (checked and check=False) beside
    manifold3d and MeshLib, each the minimum process CPU ms over ``rounds`` rounds of ``calls``
    calls after a warm-up, the rounds alternating between the implementations (run it pinned to
    one core, so that CPU time is the work done rather than idle TBB workers spinning)."""
    import time

    manifold3d = optional("manifold3d")
    a = uv_sphere(1.0, resolution=142)
    b = uv_sphere(1.0, center=(0.6, 0.2, 0.1), resolution=142)
    pairs = [(f"{op}, two uv-spheres of {a.n_faces} faces", a, b, op) for op in ("union", "difference", "intersection")]
    if (SHARED / "armadillo.obj").is_file():
        armadillo = shapekit.load(str(SHARED / "armadillo.obj"))
        extent = armadillo.vertices.max(axis=0) - armadillo.vertices.min(axis=0)
        moved = shapekit.Mesh(armadillo.vertices + 0.2 * extent * [1, 0.3, 0.1], armadillo.faces)
        pairs.append((f"union, armadillo and a moved copy ({armadillo.n_faces} faces each)", armadillo, moved, "union"))
    large_a = uv_sphere(1.0, resolution=448)
    large_b = uv_sphere(1.0, center=(0.6, 0.2, 0.1), resolution=448)
    pairs.append((f"union, two uv-spheres of {large_a.n_faces} faces", large_a, large_b, "union"))
    print("| case | shapekit | shapekit check=False | manifold3d | MeshLib | ratio to manifold3d |")
    print("|---|---|---|---|---|---|")
    for name, x, y, op in pairs:
        peers = _peers(x, y, op, manifold3d, None, nef=False)
        calls_of = {
            "checked": lambda x=x, y=y, op=op: getattr(csg, op)(*afresh(x, y)),
            "unchecked": lambda x=x, y=y, op=op: getattr(csg, op)(x, y, check=False),
            "manifold3d": peers["manifold3d (float, not exact)"],
            "meshlib": peers["meshlib (float, not exact)"],
        }
        best = {k: float("inf") for k, f in calls_of.items() if f}
        for f in calls_of.values():
            if f:
                f()  # warm-up
        for _ in range(rounds):
            for key in best:
                for _ in range(calls if x.n_faces < 100_000 else 1):
                    start = time.process_time()
                    calls_of[key]()
                    best[key] = min(best[key], time.process_time() - start)
        cell = {k: f"{best[k] * 1e3:.1f}" if k in best else "-" for k in calls_of}
        ratio = (
            f"x{best['checked'] / best['manifold3d']:.2f} (check=False x{best['unchecked'] / best['manifold3d']:.2f})"
            if "manifold3d" in best
            else "-"
        )
        print(
            f"| {name} | {cell['checked']} | {cell['unchecked']} | {cell['manifold3d']} | {cell['meshlib']} | {ratio} |"
        )


if __name__ == "__main__":
    import sys

    _cpu_rows(int(sys.argv[1]) if len(sys.argv) > 1 else 3, int(sys.argv[2]) if len(sys.argv) > 2 else 3)
