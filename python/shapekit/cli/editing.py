"""The commands that write a changed mesh per input: ``shapekit repair``, ``subdivide``,
``decimate`` and ``remesh``."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any, Callable, Dict, Optional, Tuple

from .. import repair
from ..mesh import Mesh
from ..processing import HausdorffDistance, decimate, remesh_isotropic
from ..subdivision import subdivide
from .common import _for_each, _inputs, _load, _output_plan, _outputs_arguments, _save, _say
from .registry import CommandError, command


def _hausdorff_note(distance: Optional[HausdorffDistance]) -> str:
    return "" if distance is None else f", Hausdorff {distance.max:.6g}"


_REPAIR_STEPS = ("weld", "unreferenced", "degenerate", "orient", "triangulate")


def _repair_arguments(p: argparse.ArgumentParser) -> None:
    _outputs_arguments(p, "repaired mesh")
    p.add_argument(
        "--steps",
        default="weld,unreferenced,degenerate,orient",
        help=f"comma-separated steps in order, from: {', '.join(_REPAIR_STEPS)} "
        "(default: weld,unreferenced,degenerate,orient)",
    )
    p.add_argument("--tolerance", type=float, default=0.0, help="welding distance (length units; 0 = exact)")
    p.add_argument("-r", "--recursive", action="store_true", help="search folders recursively")


@command("repair", "weld, clean, orient outward and triangulate meshes", _repair_arguments)
def repair_command(args: argparse.Namespace) -> int:
    """Apply shapekit.repair steps in order and print what each changed: weld (vertices within
    --tolerance), unreferenced (drop unused vertices), degenerate (drop zero-area faces), orient
    (consistent, outward where closed), triangulate (ear clipping)."""
    steps = [s.strip() for s in args.steps.split(",") if s.strip()]
    unknown = [s for s in steps if s not in _REPAIR_STEPS]
    if unknown:
        raise CommandError(f"unknown repair step {unknown[0]!r}; choose from {', '.join(_REPAIR_STEPS)}")
    if args.tolerance < 0 or not math.isfinite(args.tolerance):
        raise CommandError(f"--tolerance must be a finite number >= 0, got {args.tolerance}")
    paths = _inputs(args)
    operations: Dict[str, Callable[[Mesh], Tuple[Mesh, Any]]] = {
        "weld": lambda m: repair.weld_vertices(m, args.tolerance, remove_degenerate=True),
        "unreferenced": repair.remove_unreferenced_vertices,
        "degenerate": repair.remove_degenerate_faces,
        "orient": lambda m: repair.orient_outward(m) if m.topology().is_closed else repair.orient_consistently(m),
        "triangulate": repair.triangulate,
    }

    outputs = _output_plan(paths, args)

    def work(path: Path) -> None:
        mesh = _load(path, args)
        lines = []
        for step in steps:
            mesh, report = operations[step](mesh)
            lines.append(f"  {step}: {str(report).splitlines()[0] if str(report) else 'done'}")
        _save(mesh, outputs[path], binary=True)
        _say(args, f"{path} -> {outputs[path]}\n" + "\n".join(lines))

    return _for_each(list(outputs), args, work, "repair")


# ------------------------------------------------------------------------------ subdivide

_SCHEMES = ("catmull-clark", "loop", "bilinear", "sqrt3", "butterfly", "midpoint", "doo-sabin")


def _subdivide_arguments(p: argparse.ArgumentParser) -> None:
    _outputs_arguments(p, "subdivided mesh")
    p.add_argument("-s", "--scheme", default="catmull-clark", choices=_SCHEMES, help="default: catmull-clark")
    p.add_argument("-l", "--levels", type=int, default=1, help="refinement levels (default 1)")
    p.add_argument("-r", "--recursive", action="store_true", help="search folders recursively")


@command("subdivide", "refine meshes by subdivision (OpenSubdiv, OpenMesh)", _subdivide_arguments)
def subdivide_command(args: argparse.Namespace) -> int:
    """Subdivide each mesh --levels times with --scheme; OpenSubdiv tags in OBJ files (creases,
    corners, holes) are honoured."""
    if args.levels < 0:
        raise CommandError(f"--levels must be >= 0, got {args.levels}")
    return _map_meshes(
        args,
        "subdivide",
        lambda mesh: (subdivide(mesh, args.scheme, args.levels, progress=args.operation_progress), ""),
    )


def _map_meshes(args: argparse.Namespace, desc: str, operation: Callable[[Mesh], Tuple[Mesh, str]]) -> int:
    """Load each input, apply ``operation(mesh) -> (result, note)``, save the result to its
    output path and print the face counts and the note."""
    outputs = _output_plan(_inputs(args), args)

    def work(path: Path) -> None:
        mesh = _load(path, args)
        result, note = operation(mesh)
        _save(result, outputs[path], binary=True)
        _say(args, f"{path} -> {outputs[path]}: {mesh.n_faces} -> {result.n_faces} faces{note}")

    return _for_each(list(outputs), args, work, desc)


# ------------------------------------------------------------------------------ decimate, remesh


def _decimate_arguments(p: argparse.ArgumentParser) -> None:
    _outputs_arguments(p, "decimated mesh")
    p.add_argument(
        "-t",
        "--target",
        type=float,
        default=0.5,
        help="faces to keep: a count (> 1) or a ratio of the input's faces (<= 1; default 0.5)",
    )
    p.add_argument("--max-error", type=float, default=None, help="a distance bound no input vertex may exceed")
    p.add_argument("--boundary", choices=("lock", "free"), default="lock", help="keep boundary vertices (default lock)")
    p.add_argument("-r", "--recursive", action="store_true", help="search folders recursively")


@command("decimate", "reduce meshes by quadric-error edge collapses (Garland-Heckbert)", _decimate_arguments)
def decimate_command(args: argparse.Namespace) -> int:
    """Decimate each mesh to --target faces (a count or a ratio) and print the faces kept and the
    Hausdorff distance to the input; genus, closedness and boundary loops never change."""
    if not args.target > 0:
        raise CommandError(f"--target must be positive, got {args.target}")
    target = args.target if args.target <= 1 else int(args.target)

    def operation(mesh: Mesh) -> Tuple[Mesh, str]:
        reduced, report = decimate(
            mesh, target, max_error=args.max_error, boundary=args.boundary, progress=args.operation_progress
        )
        return reduced, _hausdorff_note(report.hausdorff)

    return _map_meshes(args, "decimate", operation)


def _remesh_arguments(p: argparse.ArgumentParser) -> None:
    _outputs_arguments(p, "remeshed mesh")
    p.add_argument("-e", "--edge-length", type=float, required=True, help="target edge length (units of length)")
    p.add_argument("-i", "--iterations", type=int, default=3, help="rounds of split, collapse, flip, relax (default 3)")
    p.add_argument("-r", "--recursive", action="store_true", help="search folders recursively")


@command("remesh", "isotropic remeshing towards a target edge length (CGAL, GPL)", _remesh_arguments)
def remesh_command(args: argparse.Namespace) -> int:
    """Remesh each mesh isotropically (CGAL PMP, boundaries protected) and print the face counts
    and the Hausdorff distance to the input."""
    if not args.edge_length > 0:
        raise CommandError(f"--edge-length must be positive, got {args.edge_length}")

    def operation(mesh: Mesh) -> Tuple[Mesh, str]:
        remeshed, report = remesh_isotropic(mesh, args.edge_length, args.iterations, progress=args.operation_progress)
        return remeshed, _hausdorff_note(report.hausdorff)

    return _map_meshes(args, "remesh", operation)
