"""The commands that read mesh files as they are: ``shapekit info`` (topology reports) and
``shapekit convert`` (between formats)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import List, Sequence, Tuple

from ..topology import Topology
from .common import _cell, _for_each, _inputs, _load, _output_plan, _outputs_arguments, _save, expand_paths
from .registry import command

_SUMMARY_COLUMNS = (
    ("V", "n_vertices"),
    ("E", "n_edges"),
    ("F", "n_faces"),
    ("comp", "n_components"),
    ("loops", "n_boundary_loops"),
    ("genus", "genus"),
    ("closed", "is_closed"),
    ("manifold", None),
    ("oriented", "is_consistently_oriented"),
    ("volume", "signed_volume"),
    ("area", "area"),
)


def summary_table(rows: Sequence[Tuple[Path, Topology]]) -> str:
    """One line per (path, Topology) with the main counts, aligned columns."""
    header = ["file"] + [c for c, _ in _SUMMARY_COLUMNS]
    body = [[str(p)] + [_cell(t, f) for _, f in _SUMMARY_COLUMNS] for p, t in rows]
    widths = [max(len(r[i]) for r in [header] + body) for i in range(len(header))]

    def line(r: List[str]) -> str:
        return "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths)))

    return "\n".join([line(header)] + [line(r) for r in body])


def _info_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("inputs", nargs="+", help="mesh files or folders of them (OBJ, OFF, STL, PLY; others via meshio)")
    p.add_argument(
        "--json",
        action="store_true",
        help="print JSON: a list with one object per file (its path and report), for one file too",
    )
    p.add_argument(
        "--weld", action="store_true", help="merge bit-identical vertex positions first (STL files are always welded)"
    )
    p.add_argument("-r", "--recursive", action="store_true", help="search folders recursively")


@command("info", "print the topology report of mesh files", _info_arguments)
def info(args: argparse.Namespace) -> int:
    """Print the topology report (shapekit.Topology) of each file: the full two-column table for
    one file, one summary line per file for several, or JSON with --json."""
    paths = expand_paths(args.inputs, args.recursive)
    reports: List[Tuple[Path, Topology]] = []
    code = _for_each(paths, args, lambda p: reports.append((p, _load(p, args).topology())), "info")
    if args.json:
        items = [{"path": str(p), **t.to_dict()} for p, t in reports]
        print(json.dumps(items, indent=2, default=float))
    elif len(paths) == 1 and reports:
        print(reports[0][1].table())
    elif reports:
        print(summary_table(reports))
    return code


def _convert_arguments(p: argparse.ArgumentParser) -> None:
    _outputs_arguments(p, "output file")
    p.add_argument(
        "-t",
        "--to",
        help="output format for --output-dir (obj, off, stl, ply, or a meshio format "
        "extension such as vtk, vtu, msh); default: the input's",
    )
    p.add_argument("--ascii", action="store_true", help="write ASCII STL / PLY instead of binary")
    p.add_argument(
        "--weld", action="store_true", help="merge bit-identical vertex positions first (STL files are always welded)"
    )
    p.add_argument("-r", "--recursive", action="store_true", help="search folders recursively")


@command("convert", "convert mesh files between formats", _convert_arguments)
def convert(args: argparse.Namespace) -> int:
    """Convert between OBJ, OFF, STL (ascii/binary), PLY (ascii/binary) and, with meshio
    installed, every format meshio reads and writes. The format comes from the extension.
    Nothing is written (exit code 4) if an output would replace one of the inputs or two inputs
    would be written to the same file (part.obj and part.ply with --to off)."""
    paths = _inputs(args)
    suffix = "." + args.to.lower().lstrip(".") if args.to else None
    outputs = _output_plan(paths, args, suffix)

    def work(path: Path) -> None:
        _save(_load(path, args), outputs[path], binary=not args.ascii)

    return _for_each(list(outputs), args, work, "convert")
