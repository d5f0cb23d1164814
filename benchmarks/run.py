"""shapekit beside its peers, timed in one run, reported as ratios.

    python benchmarks/run.py            # full sizes (make bench)
    python benchmarks/run.py --quick    # small sizes, to keep the code working (make test)

Each case times shapekit and every installed peer on the same input (best of several runs,
fewer for calls of many seconds)
and prints peer_time / shapekit_time: above 1 means shapekit is faster. Results also go to a
JSON file (default benchmarks/results.json). Peers are optional: a missing one is reported
as not installed, never an error. Timings never fail the run.
"""

from __future__ import annotations

import argparse
import importlib
import json
import platform
import sys
import time
import warnings
from pathlib import Path
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

import shapekit

SHARED = Path(__file__).resolve().parents[2] / "shared" / "data" / "meshes"
sys.path.insert(0, str(Path(__file__).parent))


# Timed calls of one function stop early once they add up to this many seconds (at least one
# is made after the warm-up): a 30-second peer gets best of 1, a millisecond one best of `repeats`.
TIME_BUDGET_S = 20.0


def best_time(fn: Callable[[], object], repeats: int) -> float:
    """Best wall time in seconds over up to `repeats` calls (after one warm-up call), fewer when
    they exceed TIME_BUDGET_S together."""
    fn()
    best, spent = float("inf"), 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        seconds = time.perf_counter() - start
        best, spent = min(best, seconds), spent + seconds
        if spent > TIME_BUDGET_S:
            break
    return best


def torus(n_major: int, n_minor: int):
    """A closed genus-1 triangle mesh with 2 * n_major * n_minor faces."""
    u, v = np.meshgrid(
        np.linspace(0, 2 * np.pi, n_major, endpoint=False),
        np.linspace(0, 2 * np.pi, n_minor, endpoint=False),
        indexing="ij",
    )
    vertices = np.stack([(2 + np.cos(v)) * np.cos(u), (2 + np.cos(v)) * np.sin(u), np.sin(v)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n_major), np.arange(n_minor), indexing="ij")
    a = i * n_minor + j
    b = ((i + 1) % n_major) * n_minor + j
    c = ((i + 1) % n_major) * n_minor + (j + 1) % n_minor
    d = i * n_minor + (j + 1) % n_minor
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return vertices, faces


def optional(name: str):
    try:
        return __import__(name)
    except Exception:
        return None


class Suite:
    def __init__(self, repeats: int) -> None:
        self.repeats = repeats
        self.rows: List[Dict[str, object]] = []

    def case(
        self,
        name: str,
        ours: Callable[[], object],
        peers: Dict[str, Optional[Callable[[], object]]],
        limit: Optional[Tuple[str, float]] = None,
    ) -> Dict[str, object]:
        """Times `ours` and each peer on the same input; prints, records and returns the row.
        `limit`: (what, seconds) of the same work done by the underlying library called directly
        (timed outside Python), printed beside the peers as the limit, not as a peer."""
        ours_s = best_time(ours, self.repeats)
        row: Dict[str, object] = {"case": name, "shapekit_s": ours_s, "peers": {}}
        if limit is not None:
            row["limit"] = {"what": limit[0], "seconds": limit[1]}
        for peer, fn in peers.items():
            if fn is None:
                row["peers"][peer] = None
                continue
            try:
                peer_s = best_time(fn, self.repeats)
            except Exception as error:  # a peer that cannot do this input is reported, not fatal
                row["peers"][peer] = {"error": f"{type(error).__name__}: {error}"[:120]}
                continue
            row["peers"][peer] = {"seconds": peer_s, "ratio": peer_s / ours_s}
        self.rows.append(row)
        self.print_row(row)
        return row

    def beside(
        self, name: str, ours: Callable[[], object], row: Dict[str, object], limit: Optional[Tuple[str, float]] = None
    ) -> Dict[str, object]:
        """Times another shapekit path to the same result (an arrays-only variant, say) against
        the peer times already measured for `row`, so that both lines share one set of peer runs;
        `limit` as in case()."""
        ours_s = best_time(ours, self.repeats)
        peers = {
            peer: result
            if result is None or "error" in result
            else {"seconds": result["seconds"], "ratio": result["seconds"] / ours_s}
            for peer, result in row["peers"].items()
        }
        new = {"case": name, "shapekit_s": ours_s, "peers": peers, "beside": row["case"]}
        if limit is not None:
            new["limit"] = {"what": limit[0], "seconds": limit[1]}
        self.rows.append(new)
        self.print_row(new)
        return new

    @staticmethod
    def print_row(row: Dict[str, object]) -> None:
        parts = []
        for peer, result in row["peers"].items():
            if result is None:
                parts.append(f"{peer}: not installed")
            elif "error" in result:
                parts.append(f"{peer}: failed ({result['error']})")
            else:
                parts.append(f"{peer} {result['seconds'] * 1e3:.1f} ms = x{result['ratio']:.2f}")
        timed = {peer: result for peer, result in row["peers"].items() if result and "seconds" in result}
        fastest = (
            f"fastest {min(timed, key=lambda p: timed[p]['seconds'])} x{min(r['ratio'] for r in timed.values()):.2f} | "
            if timed
            else ""
        )
        limit = row.get("limit")
        if limit:
            seconds = limit["seconds"]
            parts.append(f"limit ({limit['what']}) {seconds * 1e3:.1f} ms = x{seconds / row['shapekit_s']:.2f}")
        print(
            f"{row['case']:<40} shapekit {row['shapekit_s'] * 1e3:9.2f} ms | {fastest}" + "; ".join(parts), flush=True
        )


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small inputs (CI)")
    parser.add_argument("--json", default=str(Path(__file__).with_name("results.json")))
    parser.add_argument("--cases", default="", help="comma-separated areas to run (e.g. core,csg; default all)")
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")

    suite = Suite(repeats=2 if args.quick else 5)
    print(
        f"shapekit {shapekit.__version__}, Python {platform.python_version()}"
        + ("" if SHARED.is_dir() else "; ../shared absent, file cases use synthetic meshes")
    )
    print("ratio = peer time / shapekit time (above 1: shapekit is faster)\n")
    # Each area keeps its cases in benchmarks/cases_<area>.py with a run(suite, quick) function.
    wanted = {name.strip() for name in args.cases.split(",") if name.strip()}
    for module_path in sorted(Path(__file__).parent.glob("cases_*.py")):
        if wanted and module_path.stem[len("cases_") :] not in wanted:
            continue
        module = importlib.import_module(module_path.stem)
        print(f"-- {module_path.stem[len('cases_') :]}")
        module.run(suite, args.quick)

    Path(args.json).write_text(json.dumps({"quick": args.quick, "python": sys.version, "cases": suite.rows}, indent=2))
    print(f"\nresults written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
