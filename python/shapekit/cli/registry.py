"""The command registry of the ``shapekit`` command line: the exit codes, the error a command
raises for bad input, and :func:`command`, which registers a subcommand with its arguments."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import Callable, Dict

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


Run = Callable[[argparse.Namespace], int]


def command(name: str, help: str, configure: Callable[[argparse.ArgumentParser], None]) -> Callable[[Run], Run]:
    """Register ``run(args) -> exit code`` as the subcommand ``name``; ``configure(parser)`` adds
    its arguments. The docstring of ``run`` becomes the subcommand's ``--help`` description."""

    def register(run: Run) -> Run:
        COMMANDS[name] = Command(name, help, configure, run)
        return run

    return register
