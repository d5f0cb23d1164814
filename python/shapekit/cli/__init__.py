"""The ``shapekit`` command line (also ``python -m shapekit``).

Each subcommand is one function registered with :func:`command`, which takes the parser set-up
and the action together, so a new capability adds one decorated function. Exit codes: 0 success,
1 a file could not be processed (every file is still tried, each failure is reported on stderr),
2 a bad command line (argparse, or an output name the command cannot write), 3 a checked-mode
disagreement (``shapekit check``), 4 refused before anything was written (``convert`` would
overwrite one of its inputs, or write two inputs to the same file).

The package holds one module per group of commands (``files``: info, convert; ``checking``;
``editing``: repair, subdivide, decimate, remesh; ``solids``: boolean, voxelize; ``images``:
render; ``datasets``: batch), the registry (``registry``) and what they share (``common``).
"""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence

from .. import _core
from .common import _error_text, expand_paths
from .registry import (
    COMMANDS,
    EXIT_DISAGREEMENT,
    EXIT_FAILED,
    EXIT_OK,
    EXIT_REFUSED,
    EXIT_USAGE,
    Command,
    CommandError,
    command,
)

# The command modules register their commands as they are imported, in the order --help lists them.
# isort: off
from .files import convert, info, summary_table
from .checking import CHECKS, DEFAULT_CHECKS, check
from .editing import decimate_command, remesh_command, repair_command, subdivide_command
from .solids import boolean, voxelize
from .images import render
from .datasets import batch_command

# isort: on

__all__ = [
    "CHECKS",
    "COMMANDS",
    "DEFAULT_CHECKS",
    "EXIT_DISAGREEMENT",
    "EXIT_FAILED",
    "EXIT_OK",
    "EXIT_REFUSED",
    "EXIT_USAGE",
    "Command",
    "CommandError",
    "batch_command",
    "boolean",
    "build_parser",
    "check",
    "command",
    "convert",
    "decimate_command",
    "expand_paths",
    "info",
    "main",
    "remesh_command",
    "render",
    "repair_command",
    "subdivide_command",
    "summary_table",
    "voxelize",
]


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
