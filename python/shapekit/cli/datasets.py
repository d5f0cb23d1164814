"""``shapekit batch``: an operation over many files on Dask, one Parquet row per file."""

from __future__ import annotations

import argparse
from typing import Any, Dict

from .. import batch
from .common import _say
from .registry import EXIT_FAILED, EXIT_OK, CommandError, command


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
