"""The ``shapekit`` command line (also ``python -m shapekit``).

Each subcommand is one function registered with :func:`command`, which takes the parser set-up
and the action together, so a new capability adds one decorated function. Exit codes: 0 success,
1 a file could not be processed (every file is still tried, each failure is reported on stderr),
2 a bad command line (argparse, or an output name the command cannot write), 3 a checked-mode
disagreement (``shapekit check``), 4 refused before anything was written (``convert`` would
overwrite one of its inputs, or write two inputs to the same file).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from . import _core, batch, csg, repair, structures, volume
from ._files import replacing
from ._progress import BarFeed, progress
from .batch import MESH_SUFFIXES, mesh_files, voxel_size_for
from .checked import LIMITS, checked, counts, reset_counts
from .errors import CheckError
from .io import _meshio_format, load, save
from .processing import decimate, remesh_isotropic
from .rays import RayScene
from .rendering import Camera, render_mesh, save_image, three_point_lights
from .subdivision import subdivide
from .volume import mesh_to_level_set

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_DISAGREEMENT, EXIT_REFUSED = 0, 1, 2, 3, 4


class CommandError(Exception):
    """A problem with the user's input: printed as ``shapekit <command>: <message>``, exit code
    ``code`` (1 unless given)."""

    def __init__(self, message: str, code: int = EXIT_FAILED) -> None:
        super().__init__(message)
        self.code = code


@dataclass(frozen=True)
class Command:
    name: str
    help: str
    configure: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


COMMANDS: Dict[str, Command] = {}


def command(name: str, help: str, configure: Callable[[argparse.ArgumentParser], None]):
    """Register ``run(args) -> exit code`` as the subcommand ``name``; ``configure(parser)`` adds
    its arguments. The docstring of ``run`` becomes the subcommand's ``--help`` description."""

    def register(run: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
        COMMANDS[name] = Command(name, help, configure, run)
        return run

    return register


# ------------------------------------------------------------------------------ shared helpers


def expand_paths(items: Iterable[str], recursive: bool = False) -> List[Path]:
    """Files named on the command line; folders expand to the mesh files they hold (sorted)."""
    return mesh_files(list(items), recursive)


def _load(path: Path, args: argparse.Namespace):
    """Loads a mesh file as shapekit.load does (STL welded; meshio reads the formats shapekit's
    own readers do not); ``--weld`` welds every format."""
    if not path.exists():
        raise CommandError(f"{path}: no such file")
    return load(path, weld=True if getattr(args, "weld", False) else None)


def _save(mesh, path: Path, binary: bool) -> None:
    """Writes a mesh file; meshio writes the formats shapekit's own writers do not. Either way
    the file is replaced only once the new one is complete."""
    if path.suffix.lower() in MESH_SUFFIXES:
        save(mesh, path, binary=binary)
        return
    meshio = _meshio()
    file_format = _meshio_format("".join(path.suffixes).lower().lstrip(".")) or _meshio_format(
        path.suffix.lower().lstrip(".")
    )
    if file_format is None:
        raise CommandError(
            f"{path}: cannot write {path.suffix or 'files without an extension'!r}: not a format of shapekit or meshio"
        )
    with replacing(path) as temp:
        meshio.write(temp, mesh.to_meshio(), file_format=file_format)


def _meshio():
    try:
        import meshio
    except ImportError:
        raise CommandError("formats other than OBJ, OFF, STL and PLY need meshio (pip install meshio)") from None
    return meshio


def _error_text(error: BaseException) -> str:
    text = str(error) or type(error).__name__
    return text if isinstance(error, (CommandError, ValueError, OSError)) else f"{type(error).__name__}: {text}"


def _say(args: argparse.Namespace, text: str, error: bool = False) -> None:
    """Print one result or message line above the progress bar (tqdm.write), not through it."""
    stream = sys.stderr if error else sys.stdout
    try:
        from tqdm.auto import tqdm
    except ImportError:
        print(text, file=stream)
    else:
        tqdm.write(text, file=stream)


def _for_each(paths: Sequence[Path], args: argparse.Namespace, work: Callable[[Path], None], desc: str) -> int:
    """Runs ``work`` on every path with a progress bar; failures are reported, never stop the
    run. Warnings become one line each, ``shapekit <command>: <file>: warning: <message>``
    (none with --quiet)."""
    if not paths:
        raise CommandError("no input files")
    failed = 0
    # One bar: files done plus the fraction of the current file's long operation (its progress=
    # callback, args.operation_progress); for one file it shows once the work takes half a second.
    bar = progress(
        total=len(paths),
        desc=desc,
        enabled=not args.no_progress,
        force=args.progress,
        delay=0.0 if len(paths) > 1 else 0.5,
    )
    args.operation_progress = BarFeed(bar)
    for path in paths:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("ignore" if args.quiet else "always")
            try:
                work(path)
            except (KeyboardInterrupt, SystemExit):
                raise
            except BaseException as error:  # one bad file is reported, the rest still run
                failed += 1
                _say(
                    args,
                    f"shapekit {args.command}: {path}: {_error_text(error)}"
                    if str(path) not in str(error)
                    else f"shapekit {args.command}: {_error_text(error)}",
                    error=True,
                )
        for warning in caught:
            text = str(warning.message)
            text = text[len(f"{path}: ") :] if text.startswith(f"{path}: ") else text
            _say(args, f"shapekit {args.command}: {path}: warning: {text}", error=True)
        args.operation_progress.file_done()
    bar.close()
    return EXIT_FAILED if failed else EXIT_OK


def _output_for(path: Path, args: argparse.Namespace, suffix: Optional[str] = None) -> Path:
    """The output path of one input: ``--output`` itself for a single input, else a file in the
    ``--output-dir`` folder named after the input, with ``suffix`` if given."""
    name = path.with_suffix(suffix).name if suffix else path.name
    if getattr(args, "output", None):
        return Path(args.output)
    return Path(args.output_dir) / name


def _outputs_arguments(parser: argparse.ArgumentParser, what: str) -> None:
    parser.add_argument("inputs", nargs="+", help="mesh files or folders of them")
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("-o", "--output", help=f"the {what} (one input only)")
    where.add_argument("-d", "--output-dir", help=f"a folder for the {what}s, one per input, named after it")


def _inputs(args: argparse.Namespace) -> List[Path]:
    """The input files; refuses --output (one file) for several inputs."""
    paths = expand_paths(args.inputs, args.recursive)
    if getattr(args, "output", None) and len(paths) != 1:
        raise CommandError(f"--output names one file but {len(paths)} inputs were given; use --output-dir")
    return paths


# ------------------------------------------------------------------------------ info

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


def _cell(report, field: Optional[str]) -> str:
    if field is None:
        return "yes" if report.is_edge_manifold and report.is_vertex_manifold else "no"
    value = getattr(report, field)
    if isinstance(value, bool):
        return "yes" if value else "no"
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def summary_table(rows: Sequence[tuple]) -> str:
    """One line per (path, Topology) with the main counts, aligned columns."""
    header = ["file"] + [c for c, _ in _SUMMARY_COLUMNS]
    body = [[str(p)] + [_cell(t, f) for _, f in _SUMMARY_COLUMNS] for p, t in rows]
    widths = [max(len(r[i]) for r in [header] + body) for i in range(len(header))]

    def line(r):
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
    reports: List[tuple] = []
    code = _for_each(paths, args, lambda p: reports.append((p, _load(p, args).topology())), "info")
    if args.json:
        items = [{"path": str(p), **t.to_dict()} for p, t in reports]
        print(json.dumps(items, indent=2, default=float))
    elif len(paths) == 1 and reports:
        print(reports[0][1].table())
    elif reports:
        print(summary_table(reports))
    return code


# ------------------------------------------------------------------------------ convert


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


def _file_key(path: Path) -> Tuple[str, Optional[Tuple[int, int]]]:
    """(resolved path, (device, inode) if the file exists): two names of one file share one."""
    try:
        st = path.stat()
        return os.path.realpath(path), (st.st_dev, st.st_ino)
    except OSError:
        return os.path.realpath(path), None


def _output_plan(paths: Sequence[Path], args: argparse.Namespace, suffix: Optional[str] = None) -> Dict[Path, Path]:
    """{input: output} of a command writing one file per input; refuses (exit 4), before
    anything is written, an output that is one of the inputs and two inputs that would be
    written to the same file (part.obj and part.ply into one folder), and creates the output
    folder."""
    unique: Dict[str, Path] = {}
    for path in paths:  # a file named twice is converted once
        unique.setdefault(_file_key(path)[0], path)
    plan = [(path, _output_for(path, args, suffix)) for path in unique.values()]
    inputs = {key for path in unique.values() for key in _file_key(path) if key is not None}
    writers: Dict[str, Path] = {}
    for source, out in plan:
        name, inode = _file_key(out)
        if name in inputs or (inode is not None and inode in inputs):
            raise CommandError(
                f"refusing to write {source} to {out}: that is an input file; nothing was written", EXIT_REFUSED
            )
        if name in writers:
            raise CommandError(
                f"refusing to write both {writers[name]} and {source} to {out}; nothing was written "
                "(write them into different folders)",
                EXIT_REFUSED,
            )
        writers[name] = source
    if getattr(args, "output_dir", None):
        Path(args.output_dir).mkdir(parents=True, exist_ok=True)
    return dict(plan)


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


# ------------------------------------------------------------------------------ check


def _check_topology(mesh) -> None:
    mesh.topology()


def _check_normals(mesh) -> None:
    mesh.face_normals()
    mesh.face_planes()
    for weighting in ("unweighted", "area", "angle"):
        mesh.vertex_normals(weighting)


def _check_adjacency(mesh) -> None:
    mesh.vertex_neighbors()
    mesh.vertex_faces()


def _check_repair(mesh) -> None:
    repair.orient_consistently(mesh)
    repair.weld_vertices(mesh)
    repair.remove_unreferenced_vertices(mesh)


def _check_structures(mesh) -> None:
    structures.triangle_soup(mesh)
    if mesh.is_triangle_mesh and not mesh.split:
        structures.corner_table(mesh)


def _check_rays(mesh) -> None:
    # 64 rays from a sphere around the mesh towards its centre: the reference is brute force.
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    centre, radius = (lo + hi) / 2, float(np.linalg.norm(hi - lo)) + 1e-9
    directions = np.random.default_rng(0).normal(size=(64, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    scene = RayScene(mesh)
    scene.intersect(centre + radius * directions, -directions)


def _check_subdivision(mesh) -> None:
    subdivide(mesh, "loop" if mesh.is_triangle_mesh else "catmull-clark", 1)


def _check_volume(mesh) -> None:
    if mesh.topology().is_closed:  # level sets need a closed surface; open meshes have nothing to check
        mesh_to_level_set(mesh, voxel_size_for(mesh, 32))


def _counted() -> str:
    """What checked mode counted since the last reset: "12 calls checked, 1 skipped (RayScene.intersect
    over rays.pairs: 5e+07 rays (or points) x triangles)"."""
    found = counts()
    skipped = [
        f"{operation} over {name}: {LIMITS[name].size:g} {LIMITS[name].unit}" + (f", {n} calls" if n > 1 else "")
        for operation, c in found.items()
        for name, n in c.skipped.items()
    ]
    text = f"{sum(c.checked for c in found.values())} calls checked, {sum(c.n_skipped for c in found.values())} skipped"
    return text + (f" ({'; '.join(skipped)})" if skipped else "")


CHECKS: Dict[str, Callable] = {
    "topology": _check_topology,
    "normals": _check_normals,
    "adjacency": _check_adjacency,
    "repair": _check_repair,
    "structures": _check_structures,
    "rays": _check_rays,
    "subdivision": _check_subdivision,
    "volume": _check_volume,
}
# subdivision and volume take seconds per 10k faces (their references are brute force), and a
# level set 32 voxels across misses features thinner than a voxel: opt-in with --only / --all.
DEFAULT_CHECKS = ("topology", "normals", "adjacency", "repair", "structures", "rays")


def _check_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("inputs", nargs="+", help="mesh files or folders of them")
    areas = p.add_mutually_exclusive_group()
    areas.add_argument(
        "--only",
        action="append",
        choices=sorted(CHECKS),
        metavar="AREA",
        help=f"run only these areas (repeatable): {', '.join(CHECKS)}; default: {', '.join(DEFAULT_CHECKS)}",
    )
    areas.add_argument("--all", action="store_true", help="every area, the slow ones too")
    p.add_argument(
        "--weld", action="store_true", help="merge bit-identical vertex positions first (STL files are always welded)"
    )
    p.add_argument("-r", "--recursive", action="store_true", help="search folders recursively")


@command(
    "check", "compare the C++ results with the numpy reference on files (exit 3 on disagreement)", _check_arguments
)
def check(args: argparse.Namespace) -> int:
    """Run checked mode (shapekit.checked) on each file: every operation of the chosen areas is
    computed in C++ and by the plain-numpy reference, and compared. Prints one line per file with
    the calls checked and those skipped over a size limit (named), and the areas whose operations
    refuse the mesh (saying why); exits 3 if any result disagrees, 1 if a file could not be read,
    0 when all agree."""
    paths = expand_paths(args.inputs, args.recursive)
    areas = list(CHECKS) if args.all else args.only or list(DEFAULT_CHECKS)
    disagreements = 0
    args.quiet = True

    def work(path: Path) -> None:
        nonlocal disagreements
        start = time.perf_counter()
        reset_counts()
        refused: Dict[str, str] = {}  # area -> why its operations refuse this mesh: nothing to compare
        with checked():
            mesh = _load(path, args)
            for area in areas:
                try:
                    CHECKS[area](mesh)
                except CheckError as error:
                    disagreements += 1
                    _say(args, f"DIFFERS {path} [{area}]: {error}")
                    return
                except ValueError as error:
                    refused[area] = str(error)
        ran = [area for area in areas if area not in refused]
        _say(
            args,
            f"ok      {path} ({', '.join(ran)}; {time.perf_counter() - start:.2f} s; {_counted()}"
            + "".join(f"; {area} not run: {why}" for area, why in refused.items())
            + ")",
        )

    code = _for_each(paths, args, work, "check")
    return EXIT_DISAGREEMENT if disagreements else code


# ------------------------------------------------------------------------------ repair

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
    operations = {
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


def _map_meshes(args: argparse.Namespace, desc: str, operation: Callable[[Any], Tuple[Any, str]]) -> int:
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

    def operation(mesh):
        reduced, report = decimate(
            mesh, target, max_error=args.max_error, boundary=args.boundary, progress=args.operation_progress
        )
        return reduced, f", Hausdorff {report.hausdorff.max:.6g}"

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

    def operation(mesh):
        remeshed, report = remesh_isotropic(mesh, args.edge_length, args.iterations, progress=args.operation_progress)
        return remeshed, f", Hausdorff {report.hausdorff.max:.6g}"

    return _map_meshes(args, "remesh", operation)


# ------------------------------------------------------------------------------ boolean


def _boolean_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("operation", choices=("union", "difference", "intersection", "symmetric_difference"))
    p.add_argument("a", help="first operand: a closed, outward triangle mesh")
    p.add_argument("b", help="second operand")
    p.add_argument("-o", "--output", required=True, help="the result mesh file")


@command("boolean", "exact union, difference or intersection of two closed meshes (CGAL)", _boolean_arguments)
def boolean(args: argparse.Namespace) -> int:
    """Compute A op B exactly (CGAL corefinement). Operands must be closed, free of
    self-intersections and wound outward; the first failed check is reported."""
    a, b = _load(Path(args.a), args), _load(Path(args.b), args)
    bar = progress(total=1, desc="boolean", enabled=not args.no_progress, force=args.progress, delay=0.5)
    try:
        result = getattr(csg, args.operation)(a, b, progress=BarFeed(bar))
    finally:
        bar.close()
    _save(result, Path(args.output), binary=True)
    t = result.topology()
    print(
        f"{args.output}: {result.n_vertices} vertices, {result.n_faces} faces, volume "
        f"{_cell(t, 'signed_volume')}, genus {_cell(t, 'genus')}"
    )
    return EXIT_OK


# ------------------------------------------------------------------------------ voxelize


def _voxelize_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("inputs", nargs="+", help="closed mesh files or folders of them")
    where = p.add_mutually_exclusive_group()
    where.add_argument("-o", "--output", help="the .vdb file (one input only)")
    where.add_argument("-d", "--output-dir", help="a folder for one .vdb file per input")
    size = p.add_mutually_exclusive_group()
    size.add_argument("--voxel-size", type=float, help="voxel edge length (length units)")
    size.add_argument(
        "--resolution",
        type=int,
        default=64,
        help="voxels along the longest bounding-box side when --voxel-size is not given (default 64)",
    )
    p.add_argument("--half-width", type=float, default=3.0, help="narrow band half width in voxels (default 3)")
    p.add_argument("--mesh", action="store_true", help="also write the level set's surface as <output>.obj")
    p.add_argument("-r", "--recursive", action="store_true", help="search folders recursively")


@command("voxelize", "signed-distance level sets of closed meshes (OpenVDB)", _voxelize_arguments)
def voxelize(args: argparse.Namespace) -> int:
    """Convert each closed mesh to an OpenVDB narrow-band signed distance level set and print
    its voxel count and enclosed volume; write it as .vdb with --output/--output-dir."""
    if args.voxel_size is not None and not (args.voxel_size > 0 and math.isfinite(args.voxel_size)):
        raise CommandError(f"--voxel-size must be positive, got {args.voxel_size}")
    if args.resolution < 1:
        raise CommandError(f"--resolution must be >= 1, got {args.resolution}")
    paths = _inputs(args)
    outputs = _output_plan(paths, args, ".vdb") if args.output or args.output_dir else dict.fromkeys(paths)

    def work(path: Path) -> None:
        mesh = _load(path, args)
        size = voxel_size_for(mesh, args.resolution, args.voxel_size)
        grid = volume.mesh_to_level_set(mesh, size, args.half_width, progress=args.operation_progress)
        text = (
            f"{path}: voxel size {size:.6g}, {grid.active_voxel_count} active voxels, enclosed volume "
            f"{grid.enclosed_volume():.6g} (mesh {_cell(mesh.topology(), 'signed_volume')})"
        )
        out = outputs[path]
        if out is not None:
            grid.save(out)
            text += f" -> {out}"
            if args.mesh:
                _save(grid.to_mesh(), out.with_suffix(".obj"), binary=True)
        _say(args, text)

    return _for_each(list(outputs), args, work, "voxelize")


# ------------------------------------------------------------------------------ render


def _render_arguments(p: argparse.ArgumentParser) -> None:
    _outputs_arguments(p, "image")
    p.add_argument("--size", default="512x512", help="WIDTHxHEIGHT in pixels, or N for N x N (default 512x512)")
    p.add_argument(
        "--format",
        default="png",
        help="the image format with --output-dir: png (default), jpg or webp; "
        "with --output the file's extension decides",
    )
    p.add_argument("--samples", type=int, default=2, help="anti-aliasing: samples x samples per pixel (default 2)")
    p.add_argument("--shading", default="phong", choices=("flat", "gouraud", "phong"), help="default: phong")
    p.add_argument("--view", default="1,0.8,1.6", help="direction from the mesh towards the eye, x,y,z")
    p.add_argument("--color", default="0.8,0.8,0.8", help="base colour r,g,b in [0, 1]")
    p.add_argument("--no-cull", action="store_true", help="draw back faces too (open meshes)")
    p.add_argument("-r", "--recursive", action="store_true", help="search folders recursively")


def _floats(text: str, n: int, name: str) -> List[float]:
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        values = []
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise CommandError(f"{name} needs {n} comma-separated numbers, got {text!r}")
    return values


_IMAGE_FORMATS = {".png": "PNG", ".jpg": "JPEG", ".jpeg": "JPEG", ".webp": "WEBP"}


@command("render", "render meshes to images (z-buffer; PNG, JPEG or WebP)", _render_arguments)
def render(args: argparse.Namespace) -> int:
    """Render each mesh with a camera framing it from --view, three-point lights, Phong shading
    with hard edges kept and --samples anti-aliasing, to the image format of the file name."""
    parts = args.size.lower().split("x")
    try:
        width, height = (int(parts[0]), int(parts[0])) if len(parts) == 1 else (int(x) for x in parts)
    except ValueError:
        raise CommandError(f"--size must be WIDTHxHEIGHT or N, e.g. 512x512 or 512, got {args.size!r}") from None
    if width < 1 or height < 1:
        raise CommandError(f"--size must be positive, got {args.size!r}")
    view, color = _floats(args.view, 3, "--view"), _floats(args.color, 3, "--color")
    suffix = Path(args.output).suffix.lower() if args.output else "." + args.format.lower().lstrip(".")
    if suffix not in _IMAGE_FORMATS:
        raise CommandError(f"render writes {', '.join(sorted(_IMAGE_FORMATS))} images, not {suffix!r}", EXIT_USAGE)
    outputs = _output_plan(_inputs(args), args, suffix)

    def work(path: Path) -> None:
        mesh = _load(path, args)
        camera = Camera.framing(mesh.vertices, direction=view, width=width, height=height)
        image = render_mesh(
            mesh,
            camera,
            shading=args.shading,
            color=color,
            cull_backfaces=not args.no_cull,
            lights=three_point_lights(camera),
            samples=args.samples,
        )
        save_image(outputs[path], image)
        _say(args, f"{path} -> {outputs[path]}")

    return _for_each(list(outputs), args, work, "render")


# ------------------------------------------------------------------------------ batch


def _batch_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("inputs", nargs="+", help="mesh files or folders of them")
    p.add_argument("-o", "--output", required=True, help="the Parquet dataset folder (rows are added to it)")
    p.add_argument(
        "--operation",
        default="topology",
        choices=("topology", "convert", "voxelize", "thumbnail"),
        help="what to do per file besides the topology report (default: topology only)",
    )
    p.add_argument("-d", "--output-dir", help="where convert and thumbnail write their files")
    p.add_argument("--to", default="ply", help="convert: the output format (default ply)")
    p.add_argument(
        "--scheduler",
        help="a dask.distributed scheduler address, or threads / processes / synchronous "
        "for Dask's local schedulers (default: local worker processes, a crash costs one file)",
    )
    p.add_argument("-j", "--workers", type=int, help="local worker processes (default: the CPU count)")
    p.add_argument("--retry-errors", action="store_true", help="process files whose earlier row has an error again")
    p.add_argument("-r", "--recursive", action="store_true", help="search folders recursively")


@command("batch", "map an operation over many files on Dask, one Parquet row per file", _batch_arguments)
def batch_command(args: argparse.Namespace) -> int:
    """Run shapekit.batch: every file's size, sha256, topology report, timings and error go to
    the Parquet dataset --output; files already there are skipped, so a rerun resumes. Exits 1
    if any file failed (its row says why)."""
    options: Dict[str, object] = {}
    if args.operation in ("convert", "thumbnail"):
        if not args.output_dir:
            raise CommandError(f"--operation {args.operation} needs --output-dir")
        options["output_dir"] = args.output_dir
        if args.operation == "convert":
            options["format"] = args.to

    def report(row: Dict[str, Any]) -> None:
        """A line per failed file and per warning, printed above the bar."""
        if row.get("error"):
            _say(args, f"shapekit batch: {row['path']}: {row['error']}", error=True)
        for text in [] if args.quiet else row.get("warnings") or []:
            _say(args, f"shapekit batch: {row['path']}: warning: {text}", error=True)

    try:
        summary = batch.run(
            args.inputs,
            args.output,
            args.operation,
            options=options,
            scheduler=args.scheduler,
            workers=args.workers,
            recursive=args.recursive,
            retry_errors=args.retry_errors,
            progress=False if args.no_progress else "always" if args.progress else True,
            on_row=report,
        )
    except ImportError as error:
        raise CommandError(f"batch runs need the 'batch' extra (dask, distributed, pyarrow): {error}") from None
    print(
        f"{summary.dataset}: {summary.processed} processed ({summary.errors} errors), {summary.skipped} skipped "
        f"as done, {summary.seconds:.2f} s"
    )
    return EXIT_FAILED if summary.errors else EXIT_OK


# ------------------------------------------------------------------------------ entry point


def build_parser() -> argparse.ArgumentParser:
    """The argparse parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="shapekit",
        description="Geometric modeling from the shell: topology reports, conversion, checked "
        "mode, repair, subdivision, exact Booleans, voxelization and rendering of mesh files.",
        epilog="exit codes: 0 success, 1 a file failed, 2 bad command line, 3 checked-mode disagreement, "
        "4 refused before writing (convert would overwrite an input or merge two inputs into one file)",
    )
    parser.add_argument("--version", action="version", version=f"shapekit {_core.version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for cmd in COMMANDS.values():
        p = sub.add_parser(cmd.name, help=cmd.help, description=(cmd.run.__doc__ or cmd.help).strip())
        cmd.configure(p)
        p.add_argument("-q", "--quiet", action="store_true", help="hide warnings about skipped file content")
        shown = p.add_mutually_exclusive_group()
        shown.add_argument("--no-progress", action="store_true", help="no progress bar")
        shown.add_argument(
            "--progress",
            action="store_true",
            help="show the progress bar even when stderr is not a terminal (by default it shows on terminals only)",
        )
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the command line; returns the exit code (see the module docstring)."""
    args = build_parser().parse_args(argv)
    try:
        return COMMANDS[args.command].run(args)
    except CommandError as error:
        print(f"shapekit {args.command}: {error}", file=sys.stderr)
        return error.code
    except (ValueError, OSError) as error:  # single-file commands (boolean): a clear line, no traceback
        print(f"shapekit {args.command}: {_error_text(error)}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
