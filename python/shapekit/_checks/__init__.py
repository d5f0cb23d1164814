"""The checks of checked mode, one module per area: each takes a facade function's result and
arguments, runs the area's plain-numpy reference (:mod:`shapekit.reference`) when checked mode is
on and the call is within its limit (:data:`shapekit.checked.LIMITS`), compares the two and
returns the result. The facade functions end by handing their result to their check
(``return _checks.rays.intersect(hits, ...)``); an area's module is imported at its first call,
so that importing shapekit imports none of them."""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from . import (
        animate,
        csg,
        curves,
        fractals,
        graph,
        mesh,
        octree,
        pointcloud,
        polygons,
        processing,
        raster,
        rays,
        rendering,
        repair,
        structures,
        subdivision,
        surfaces,
        volume,
    )

__all__ = [
    "animate",
    "csg",
    "curves",
    "fractals",
    "graph",
    "mesh",
    "octree",
    "pointcloud",
    "polygons",
    "processing",
    "raster",
    "rays",
    "rendering",
    "repair",
    "structures",
    "subdivision",
    "surfaces",
    "volume",
]


def __getattr__(name: str) -> ModuleType:
    """The check module of area ``name``, imported now (the import binds it: asked once per area)."""
    try:
        return importlib.import_module(f"{__name__}.{name}")
    except ModuleNotFoundError as error:
        if error.name != f"{__name__}.{name}":
            raise
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
