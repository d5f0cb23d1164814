"""The CSG tree figures of benchmarks/README.md: re-evaluation after one leaf's transform changes
beside a fresh evaluation of the edited tree, process CPU ms, the minimum over rounds, with
where the time of each goes (every ExactSolid call timed).

    taskset -c 1 .venv/bin/python benchmarks/figures_csg_tree.py 16 3 [sphere_resolution box_resolution]

A balanced union of N boxes and spheres (cases_csg.tree_leaf: uv-spheres of resolution 142 and
boxes of resolution 41 by default, about 20k faces each), leaf 5 moved by a new offset in each
round three times, a little further each time: the first edit is evaluated along its path, the
second makes the tree's local plan for the leaf, the third reuses it (csg.Tree local_updates). Pinned to one core, TBB runs one thread and the CPU time is the work done.
"""

import sys
import time
import warnings
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from cases_csg import afresh, balanced_union, tree_leaf
from shapekit import csg
from shapekit.csg import local_update

N = int(sys.argv[1]) if len(sys.argv) > 1 else 16
ROUNDS = int(sys.argv[2]) if len(sys.argv) > 2 else 3
SPHERE, BOX = (int(sys.argv[3]), int(sys.argv[4])) if len(sys.argv) > 4 else (142, 41)

spent: "defaultdict[str, float]" = defaultdict(float)


def timed(name, method):
    def call(self, *args, **kwargs):
        start = time.process_time()
        try:
            return method(self, *args, **kwargs)
        finally:
            spent[name] += time.process_time() - start

    return call


for name in ("boolean", "transformed", "to_mesh"):
    setattr(csg.ExactSolid, name, timed(name, getattr(csg.ExactSolid, name)))
csg.ExactSolid.__init__ = timed("from_mesh", csg.ExactSolid.__init__)  # type: ignore[method-assign]
# A local update's join and its arrays (the rest of its time is the Booleans above).
_local_evaluate, _local_to_mesh = local_update.evaluate, local_update.to_mesh


def _join(plan, edited, engine):
    outside = plan.outside
    rejoined = outside.rejoined

    class Timed:  # the join alone, inside evaluate
        def rejoined(self, inside):
            start = time.process_time()
            try:
                return rejoined(inside)
            finally:
                spent["join"] += time.process_time() - start

    plan.outside = Timed()
    try:
        return _local_evaluate(plan, edited, engine)
    finally:
        plan.outside = outside


def _arrays(plan, solid):
    if plan is None:
        return _local_to_mesh(plan, solid)  # timed as to_mesh
    start = time.process_time()
    try:
        return _local_to_mesh(plan, solid)
    finally:
        spent["arrays near the box"] += time.process_time() - start


local_update.evaluate, local_update.to_mesh = _join, _arrays


def evaluate(tree):
    spent.clear()
    start = time.process_time()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mesh = tree.evaluate()
    return time.process_time() - start, dict(spent), mesh


best = {}
for r in range(ROUNDS):
    root = balanced_union(tree_leaf(i, SPHERE, BOX) for i in range(N))
    tree = csg.Tree(root)
    for i in range(N):  # the primitives' meshes are built outside the timings
        tree.node(f"leaf{i}").child.mesh()
    tree.evaluate()
    # A drag: the leaf's first edit is evaluated along its path, the second makes its local
    # plan, the third (a little further) reuses it.
    edits = []
    for step in range(3):
        tree.replace("leaf5", tree_leaf(5, SPHERE, BOX, 0.01 * (r + 1) + 0.002 * step))
        edits.append(evaluate(tree))
    afresh(*(tree.node(f"leaf{i}").child.mesh() for i in range(N)))  # the leaves checked as in a new process
    fresh_tree = csg.Tree(tree.root)
    fresh = evaluate(fresh_tree)
    same = tree.exact_solid().volume == fresh_tree.exact_solid().volume
    print(f"round {r}: the re-evaluated solid has the fresh one's exact volume: {same}")
    labelled = zip(("first edit", "second edit (plan made)", "third edit (plan reused)", "afresh"), [*edits, fresh])
    for label, (seconds, parts, mesh) in labelled:
        if label not in best or seconds < best[label][0]:
            best[label] = (seconds, parts, mesh.n_faces)
for label, (seconds, parts, n_faces) in best.items():
    shares = ", ".join(f"{k} {v * 1e3:.0f}" for k, v in sorted(parts.items(), key=lambda kv: -kv[1]))
    print(f"{label}: {seconds * 1e3:.0f} ms CPU ({shares}); {n_faces} faces")
for label in list(best)[:3]:
    print(f"{N} leaves: afresh / {label} = x{best['afresh'][0] / best[label][0]:.2f}")
