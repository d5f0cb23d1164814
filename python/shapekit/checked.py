"""Checked mode: run the plain-numpy reference beside every C++ result and compare.

Switch it on for a block with ``with shapekit.checked():`` or for a whole process with the
environment variable ``SHAPEKIT_CHECK=1``. A disagreement raises :class:`shapekit.CheckError`
listing the differences. Each capability calls :func:`verify` with its reference; checked mode
costs the reference's run time, so it is off by default.
"""
from __future__ import annotations

import contextlib
import contextvars
import os
from typing import Callable, Iterator, List, Optional, TypeVar

from .errors import CheckError

T = TypeVar("T")
R = TypeVar("R")
_override: contextvars.ContextVar[Optional[bool]] = contextvars.ContextVar("shapekit_checked", default=None)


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


def verify(operation: str, result: T, reference: Callable[[], R],
           differences: Callable[[T, R], List[str]]) -> T:
    """Return ``result``; in checked mode first compare it with ``reference()``.

    ``differences(result, expected)`` returns human-readable lines, empty when they agree.
    Raises CheckError naming ``operation`` and every difference."""
    if is_checked():
        found = differences(result, reference())
        if found:
            shown = "\n  ".join(found[:20])
            more = f"\n  ... and {len(found) - 20} more" if len(found) > 20 else ""
            raise CheckError(f"{operation}: the C++ result differs from the numpy reference:\n  {shown}{more}")
    return result


def array_differences(name: str, actual, expected, rtol: float = 1e-9, atol: float = 1e-12,
                      compared=None) -> List[str]:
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
    return [f"{name}[{tuple(int(i) for i in idx)}]: {actual[tuple(idx)]} != reference {expected[tuple(idx)]}"
            for idx in bad[:10]] + ([f"{name}: {len(bad)} entries differ"] if len(bad) > 10 else [])
