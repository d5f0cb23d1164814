"""Two builds of shapekit's Booleans side by side: the old build (its installed package
directory, copied aside, in OLD_BUILD) and the current one alternately, each round in fresh
processes, on two uv-spheres of resolution R; prints the minimum wall and CPU ms per
operation over the rounds. Pin it to one core (taskset) so that TBB runs one thread and the
CPU time is the work done:

    OLD_BUILD=/path/to/old/site-packages taskset -c 1 .venv/bin/python benchmarks/ab_csg.py \\
        142 union,difference,intersection 6 2      # R, operations, calls per round, rounds
"""

import json
import os
import subprocess
import sys

CHILD = r"""
import json, sys, time
from shapekit import csg
from shapekit.primitives import uv_sphere
r, ops, n = int(sys.argv[1]), sys.argv[2].split(","), int(sys.argv[3])
a = uv_sphere(1.0, resolution=r)
b = uv_sphere(1.0, center=(0.6, 0.2, 0.1), resolution=r)
out = {}
for op in ops:
    for check in (True, False):
        f = getattr(csg, op)
        f(a, b, check=check)
        wall = cpu = 1e9
        for _ in range(n):
            a._valid_operand = b._valid_operand = None  # checked afresh on every call
            t, p = time.perf_counter(), time.process_time()
            f(a, b, check=check)
            wall, cpu = min(wall, time.perf_counter() - t), min(cpu, time.process_time() - p)
        out[f"{op} {'checked' if check else 'check=False'}"] = (wall * 1e3, cpu * 1e3)
print(json.dumps(out))
"""


def main(resolution: str, operations: str, calls: str, rounds: int) -> None:
    results: dict = {"old": [], "new": []}
    for _ in range(rounds):
        for which in ("new", "old"):
            env = dict(os.environ, **({"PYTHONPATH": os.environ["OLD_BUILD"]} if which == "old" else {}))
            run = subprocess.run(
                [sys.executable, "-c", CHILD, resolution, operations, calls],
                env=env,
                capture_output=True,
                text=True,
                cwd=os.sep,  # not the checkout, whose python/ folder would shadow the builds
                check=True,
            )
            results[which].append(json.loads(run.stdout.strip().splitlines()[-1]))
    print("| operation | old | new |")
    for key in results["new"][0]:
        wall = {k: min(r[key][0] for r in v) for k, v in results.items()}
        cpu = {k: min(r[key][1] for r in v) for k, v in results.items()}
        print(f"| {key} | {wall['old']:.1f} ({cpu['old']:.1f} CPU) | {wall['new']:.1f} ({cpu['new']:.1f} CPU) |")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]))
