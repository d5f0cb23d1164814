"""The engines, the operands' argument checks and the extension's CSG bindings, shared by the
Boolean operations, the surface checks and the tree."""

from __future__ import annotations

from types import ModuleType
from typing import Any

from .._optional import cgal
from ..mesh import Mesh, as_mesh

ENGINES = ("auto", "corefine", "nef")
SELF_INTERSECTING = ("refuse", "autorefine")


def _engine(engine: str) -> str:
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")
    return engine


def _self_intersecting(mode: str) -> str:
    if mode not in SELF_INTERSECTING:
        raise ValueError(f"self_intersecting must be one of {SELF_INTERSECTING}, got {mode!r}")
    return mode


def _triangle_mesh(mesh: Any, name: str) -> Mesh:
    converted = as_mesh(mesh, name=name)
    if not converted.is_triangle_mesh:
        raise ValueError(f"{name} is not a triangle mesh; triangulate it first (shapekit.repair.triangulate)")
    return converted


def _cgal_csg(operation: str) -> ModuleType:
    """The extension's CSG bindings (shapekit._cgal.csg); CGALUnavailableError naming ``operation``
    (as "shapekit.csg.union") where the build has no CGAL."""
    module: ModuleType = cgal(operation).csg
    return module
