"""The optional extension module shapekit._cgal (GPL-3.0-or-later through CGAL), absent from a
build with -DSHAPEKIT_WITH_CGAL=OFF. Everything that runs CGAL reaches it through cgal()."""

from __future__ import annotations

import importlib
from types import ModuleType

from .errors import CGALUnavailableError


def cgal(operation: str) -> ModuleType:
    """The shapekit._cgal module; CGALUnavailableError naming ``operation`` where the build has none."""
    try:
        return importlib.import_module("shapekit._cgal")
    except ModuleNotFoundError as error:
        if error.name != "shapekit._cgal":
            raise
        raise CGALUnavailableError(operation) from None


def has_cgal() -> bool:
    """Whether this build has the CGAL module (exact CSG, CGAL reconstruction and remeshing)."""
    try:
        cgal("has_cgal")
    except CGALUnavailableError:
        return False
    return True
