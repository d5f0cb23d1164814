"""What the commands of the ``shapekit`` command line share: their inputs (files and folders),
their outputs (one file per input, never overwriting an input), loading and saving (meshio for
the formats shapekit does not read itself), the progress bar and the lines printed above it."""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple

from .._files import replacing
from .._progress import BarFeed, progress
from ..batch import MESH_SUFFIXES, mesh_files
from ..io import _meshio_format, load, save
from ..mesh import Mesh
from ..topology import Topology
from .registry import EXIT_FAILED, EXIT_OK, EXIT_REFUSED, CommandError


def expand_paths(items: Iterable[str], recursive: bool = False) -> List[Path]:
    """Files named on the command line; folders expand to the mesh files they hold (sorted)."""
    return mesh_files(list(items), recursive)


def _load(path: Path, args: argparse.Namespace) -> Mesh:
    """Loads a mesh file as shapekit.load does (STL welded; meshio reads the formats shapekit's
    own readers do not); ``--weld`` welds every format."""
    if not path.exists():
        raise CommandError(f"{path}: no such file")
    return load(path, weld=True if getattr(args, "weld", False) else None)


def _save(mesh: Mesh, path: Path, binary: bool) -> None:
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


def _meshio() -> Any:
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


def _cell(report: Topology, field: Optional[str]) -> str:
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
