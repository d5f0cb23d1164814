"""Checked mode: run the plain-numpy reference beside every C++ result and compare.

Switch it on for a block with ``with shapekit.checked():`` or for a whole process with the
environment variable ``SHAPEKIT_CHECK=1``. A disagreement raises :class:`shapekit.CheckError`
listing the differences. Each capability's check (``shapekit._checks.<area>``) calls
:func:`verify` with its reference; checked mode costs the reference's run time, so it is off by
default. A reference runs only up to the size named in :data:`LIMITS`; in checked mode every call
is counted, as checked or as skipped over its limit (:func:`counts`).
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import threading
from typing import Any, Callable, Dict, Iterator, List, Mapping, NamedTuple, Optional, TypeVar

from .errors import CheckError

T = TypeVar("T")
R = TypeVar("R")
_override: contextvars.ContextVar[Optional[bool]] = contextvars.ContextVar("shapekit_checked", default=None)


class Limit(NamedTuple):
    """The largest call checked mode compares: ``size`` counted in ``unit``; ``reason`` says why
    a larger one would cost too much."""

    size: float
    unit: str
    reason: str


LIMITS: Mapping[str, Limit] = {
    "csg.faces": Limit(
        20_000, "faces of both operands and the result", "the membership test samples each surface against every face"
    ),
    "curves.parameters": Limit(200_000, "parameters", "the reference evaluates each parameter in Python"),
    "fractals.elements": Limit(300_000, "output array elements", "the reference iterates in numpy step by step"),
    "fractals.chaos_points": Limit(20_000, "points of the chaos game", "the reference plays the game point by point"),
    "flock.agents": Limit(2000, "agents", "the reference holds an agents x agents distance matrix"),
    "octree.cells": Limit(
        200_000, "cells or points (both operands, or cells and query points)", "the reference merges cell by cell"
    ),
    "pointcloud.pairs": Limit(
        16_000_000, "cloud points x queries", "the reference measures every query to every point"
    ),
    "pointcloud.points": Limit(
        4000, "cloud points", "the reference fits and walks point by point or solves a dense system"
    ),
    "polygons.corners": Limit(3000, "polygon corners", "the reference tests every pair of edges"),
    "polygons.vertex_edge_pairs": Limit(
        9_000_000, "vertices x edges", "the reference tests every vertex on every edge"
    ),
    "polygons.faces": Limit(300, "faces", "the reference tests every pair of faces"),
    "polygons.quads": Limit(3000, "quads", "the reference solves every quad's Newton steps in numpy"),
    "processing.pairs": Limit(
        1_000_000, "point-triangle pairs", "the reference projects every point on every triangle"
    ),
    "processing.collapse_faces": Limit(4000, "faces", "the reference evaluates every edge at every collapse"),
    "rendering.pixels": Limit(
        128 * 128, "pixels (or shaded points)", "the reference rasterises and shades pixel by pixel in numpy"
    ),
    "rendering.triangles": Limit(5000, "triangles", "the reference rasterises triangle by triangle"),
    "raster.pixels": Limit(256 * 256, "image pixels", "the reference paints and compares pixel by pixel in Python"),
    "raster.line_length": Limit(4096, "pixels along a line's longer axis", "the reference steps pixel by pixel"),
    "raster.coordinates": Limit(
        4096, "pixels from the origin to the farthest end point", "the reference steps along the unclipped lines"
    ),
    "raster.segments": Limit(2000, "line segments", "the reference draws segment by segment in Python"),
    "raster.conic_radius": Limit(
        2048, "pixels of radius (rx + ry for an ellipse or a painted conic)", "the reference steps around the conic"
    ),
    "raster.polygon_corners": Limit(2000, "polygon corners", "the reference tests every pixel centre on every edge"),
    "rays.pairs": Limit(5e7, "rays (or points) x triangles", "the reference tests every ray against every triangle"),
    "rays.quadric_points": Limit(
        2000, "points of a closest-point query with general quadrics", "the reference samples each quadric densely"
    ),
    "surfaces.parameters": Limit(100_000, "parameter pairs", "the reference evaluates each pair in Python"),
    "volume.dense_bytes": Limit(64_000_000, "bytes of the dense grid", "the reference samples a dense copy"),
    "volume.triangles": Limit(20_000, "triangles", "the reference measures every voxel against every triangle"),
    "volume.surface_triangles": Limit(2000, "triangles", "the reference rasterises triangle by triangle"),
    "volume.samples": Limit(2_000_000, "grid samples", "the reference walks every cube in Python"),
}
"""Every size limit of checked mode, by name: a call larger than its limit is not compared (and is
counted as skipped under that name)."""


class Counts(NamedTuple):
    """What checked mode did for one operation: ``checked`` calls compared with the reference and,
    per limit name (a key of :data:`LIMITS`), the calls ``skipped`` for being over it."""

    checked: int
    skipped: Mapping[str, int]

    @property
    def n_skipped(self) -> int:
        """All the skipped calls, over any limit."""
        return sum(self.skipped.values())


_lock = threading.Lock()
_checked: Dict[str, int] = {}
_skipped: Dict[str, Dict[str, int]] = {}


@contextlib.contextmanager
def checked(enabled: bool = True) -> Iterator[None]:
    """Context manager turning checked mode on (or, with ``enabled=False``, off) inside the block.

    It overrides ``SHAPEKIT_CHECK`` and is local to the current thread or asyncio task."""
    token = _override.set(bool(enabled))
    try:
        yield
    finally:
        _override.reset(token)


def is_checked() -> bool:
    """True inside ``checked()`` or when ``SHAPEKIT_CHECK`` is set to anything but ``""``/``"0"``."""
    forced = _override.get()
    if forced is not None:
        return forced
    return os.environ.get("SHAPEKIT_CHECK", "") not in ("", "0")


def within(operation: str, limit: str, size: float) -> bool:
    """True in checked mode when ``size`` is at most ``LIMITS[limit]``; a larger call is counted as
    skipped for ``operation`` (nothing is counted outside checked mode)."""
    if not is_checked():
        return False
    if size <= LIMITS[limit].size:
        return True
    with _lock:
        per_limit = _skipped.setdefault(operation, {})
        per_limit[limit] = per_limit.get(limit, 0) + 1
    return False


def verify(
    operation: str,
    result: T,
    reference: Callable[[], R],
    differences: Callable[[T, R], List[str]],
    limit: Optional[str] = None,
    size: float = 0,
) -> T:
    """Return ``result``; in checked mode first compare it with ``reference()``.

    ``differences(result, expected)`` returns human-readable lines, empty when they agree. With a
    ``limit`` (a key of :data:`LIMITS`) a call whose ``size`` is over it is skipped and counted so.
    Raises CheckError naming ``operation`` and every difference."""
    if not (within(operation, limit, size) if limit is not None else is_checked()):
        return result
    with _lock:
        _checked[operation] = _checked.get(operation, 0) + 1
    found = differences(result, reference())
    if found:
        shown = "\n  ".join(found[:20])
        more = f"\n  ... and {len(found) - 20} more" if len(found) > 20 else ""
        raise CheckError(f"{operation}: the C++ result differs from the numpy reference:\n  {shown}{more}")
    return result


def counts() -> Dict[str, Counts]:
    """Per operation (``"RayScene.intersect"``, ...), the calls checked mode has compared and skipped
    in this process since the start or :func:`reset_counts`, in operation order."""
    with _lock:
        names = sorted(set(_checked) | set(_skipped))
        return {name: Counts(_checked.get(name, 0), dict(sorted(_skipped.get(name, {}).items()))) for name in names}


def reset_counts() -> None:
    """Forget the counts :func:`counts` reports."""
    with _lock:
        _checked.clear()
        _skipped.clear()


def array_differences(
    name: str, actual: Any, expected: Any, rtol: float = 1e-9, atol: float = 1e-12, compared: Any = None
) -> List[str]:
    """Differences between two arrays: shape, then the first mismatching entries. ``compared``,
    a boolean array over the leading axes (rows), restricts the comparison to those rows: the
    others have no well-defined value (an ill-conditioned result) and may differ."""
    import numpy as np

    actual, expected = np.asarray(actual), np.asarray(expected)
    if actual.shape != expected.shape:
        return [f"{name}: shape {actual.shape} != reference {expected.shape}"]
    if actual.dtype.kind in "iub" and expected.dtype.kind in "iub":
        differs = actual != expected
    else:
        differs = ~np.isclose(actual, expected, rtol=rtol, atol=atol, equal_nan=True)
    if compared is not None:
        mask = np.asarray(compared, dtype=bool)
        differs &= mask.reshape(mask.shape + (1,) * (differs.ndim - mask.ndim))
    bad = np.argwhere(differs)
    return [
        f"{name}[{tuple(int(i) for i in idx)}]: {actual[tuple(idx)]} != reference {expected[tuple(idx)]}"
        for idx in bad[:10]
    ] + ([f"{name}: {len(bad)} entries differ"] if len(bad) > 10 else [])
