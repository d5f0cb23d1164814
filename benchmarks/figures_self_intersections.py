"""The self-intersection figures of benchmarks/README.md: `csg.self_intersections` and checked
unions on uv-spheres, a box and armadillo, process CPU ms, the best of CALLS calls after one
warm-up (the 199,808-face union: a third as many), each line tab-separated and labelled LABEL.

    PYTHONPATH=<a package folder> taskset -c 1 .venv/bin/python benchmarks/figures_self_intersections.py LABEL CALLS

Run it alternately on two builds of the package (each installed with pip --target into its own
folder) to compare them; pinned to one core, TBB runs one thread and the CPU time is the work done.
"""

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import shapekit
from cases_csg import afresh
from run import SHARED
from shapekit import csg, primitives


def main(label: str, calls: int) -> None:
    armadillo = shapekit.load(SHARED / "armadillo.obj")
    moved = shapekit.Mesh(armadillo.vertices + 0.2 * np.ptp(armadillo.vertices, axis=0), armadillo.faces)
    small = [
        primitives.uv_sphere(1.0, resolution=141),
        primitives.uv_sphere(1.0, center=(0.6, 0.2, 0.1), resolution=141),
    ]
    large = [
        primitives.uv_sphere(1.0, resolution=448),
        primitives.uv_sphere(1.0, center=(0.6, 0.2, 0.1), resolution=448),
    ]
    box = primitives.box(0.8, resolution=41)
    cases = {
        "self_intersections sphere 19,458": lambda: csg.self_intersections(small[0]),
        "self_intersections box 20,172": lambda: csg.self_intersections(box),
        "self_intersections armadillo": lambda: csg.self_intersections(armadillo),
        "self_intersections sphere 199,808": lambda: csg.self_intersections(large[0]),
        "union spheres 19,458 checked": lambda: csg.union(*afresh(*small)),
        "union armadillo checked": lambda: csg.union(*afresh(armadillo, moved)),
        "union spheres 199,808 checked": lambda: csg.union(*afresh(*large)),
    }
    for name, case in cases.items():
        case()
        best = float("inf")
        for _ in range(max(1, calls // 3) if "199,808 checked" in name else calls):
            start = time.process_time()
            case()
            best = min(best, time.process_time() - start)
        print(f"{label}\t{name}\t{best * 1e3:.1f}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
