"""The CSG figures of benchmarks/README.md: shapekit's Booleans (checked and check=False) beside
manifold3d and MeshLib on two overlapping spheres, best of several calls after a warm-up, as
wall ms with the process CPU ms.

    .venv/bin/python benchmarks/figures_csg.py uv 142 [union,difference,intersection]
    .venv/bin/python benchmarks/figures_csg.py icosphere 5

``uv R``: two uv-spheres of resolution R (142, 448, 1002: about 20k, 200k and 1M faces), the
second moved by (0.6, 0.2, 0.1), best of 5 below 200k faces and of 1 above; ``icosphere L``: a
level-L icosphere and its moved copy, best of 5.
"""

import sys
import time
from pathlib import Path

import manifold3d

sys.path.insert(0, str(Path(__file__).parent))
import meshlib_peer
import shapekit
from cases_csg import _manifold, afresh
from shapekit import csg
from shapekit.primitives import icosphere, uv_sphere

PEER_OPERATIONS = {"union": lambda x, y: x + y, "difference": lambda x, y: x - y, "intersection": lambda x, y: x ^ y}


def best(call, repeats: int) -> str:
    """The fastest of ``repeats`` calls after one warm-up: wall ms (its CPU ms)."""
    call()
    wall, cpu = 1e9, 1e9
    for _ in range(repeats):
        t, p = time.perf_counter(), time.process_time()
        call()
        dw, dc = time.perf_counter() - t, time.process_time() - p
        if dw < wall:
            wall, cpu = dw, dc
    return f"{wall * 1e3:.1f} ({cpu * 1e3:.1f} CPU)"


def main(argv: list) -> None:
    kind, size = argv[0], int(argv[1])
    operations = argv[2].split(",") if len(argv) > 2 else list(PEER_OPERATIONS)
    if kind == "uv":
        a, b = uv_sphere(1.0, resolution=size), uv_sphere(1.0, center=(0.6, 0.2, 0.1), resolution=size)
    elif kind == "icosphere":
        a = icosphere(size)
        b = shapekit.Mesh(a.vertices + [0.6, 0.2, 0.1], a.faces)
    else:
        raise SystemExit(f"unknown mesh kind {kind!r}: uv or icosphere")
    repeats = 5 if a.n_faces < 200_000 else 1
    print("| faces each | operation | shapekit (checked) | shapekit check=False | manifold3d | MeshLib |")
    for op in operations:
        row = [
            best(lambda: getattr(csg, op)(*afresh(a, b)), repeats),
            best(lambda: getattr(csg, op)(a, b, check=False), repeats),
            best(lambda: PEER_OPERATIONS[op](_manifold(manifold3d, a), _manifold(manifold3d, b)).to_mesh(), repeats),
            best(lambda: meshlib_peer.boolean(a.vertices, a.faces, b.vertices, b.faces, op), repeats)
            if meshlib_peer.available()
            else "not installed",
        ]
        print(f"| {a.n_faces:,} | {op} | " + " | ".join(row) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
