"""Checks of arguments before they reach the C++ core: integers, whose C++ parameters are
32-bit (an out-of-range Python int would otherwise fail pybind11's conversion with a dump of
every overload's signature instead of naming the argument), and memory limits."""

import os
from typing import Any

import numpy as np

INT32_MAX = int(np.iinfo(np.int32).max)


def is_integer(value: Any) -> bool:
    """An int or numpy integer, not a bool."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def whole_number(value: Any, name: str, low: int = 0, high: int = INT32_MAX) -> int:
    """``value`` as an int in [low, high]: TypeError unless it is an int or numpy integer (not
    a bool), ValueError naming ``name``, the value and the bound it breaks."""
    if not is_integer(value):
        raise TypeError(f"{name} must be an int, not {type(value).__name__} ({value!r})")
    if value < low:
        raise ValueError(f"{name} must be >= {low}, got {value}")
    if value > high:
        raise ValueError(f"{name} must be <= {high}, got {value}")
    return int(value)


def size_number(value: Any, name: str) -> float:
    """``value`` (a radius, a half size) as a float: TypeError naming ``name`` unless it is a
    real number. Sizes come before the centre in every constructor, and a centre passed first
    (the order of some other libraries) would otherwise fail with a bare conversion error."""
    if not (is_integer(value) or isinstance(value, (float, np.floating))):
        raise TypeError(
            f"{name} must be a number, got {value!r} (sizes come first; the centre is the keyword argument center=)"
        )
    return float(value)


def require_finite(array: np.ndarray, what: str, point_axes: int = 1) -> None:
    """ValueError naming the first point of ``array`` with a non-finite coordinate: points are
    indexed by the first ``point_axes`` axes (1: an (n, dim) array of points, 2: an (n_u, n_v,
    dim) grid of control points, ...), and the message gives ``what``, that index and the value."""
    if np.isfinite(array).all():
        return
    bad = tuple(int(i) for i in np.argwhere(~np.isfinite(array))[0])
    point = bad[0] if point_axes == 1 else bad[:point_axes]
    raise ValueError(f"{what}: point {point} has a non-finite coordinate {array[bad]}")


def memory_limit(max_memory: Any = None) -> float:
    """``max_memory`` as bytes (a number > 0, ValueError otherwise); None: half the machine's
    physical memory (8 GiB where the system does not say), or less under an address-space
    limit (``ulimit -v``): half of what that limit leaves, since a large allocation past it
    fails inside the libraries, some of which abort rather than raise."""
    if max_memory is None:
        try:
            limit = 0.5 * os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
        except (AttributeError, ValueError, OSError):
            limit = 8.0 * 2**30
        return min(limit, 0.5 * _address_space_left())
    try:
        limit = float(max_memory)
    except (TypeError, ValueError):
        raise ValueError(f"max_memory must be a number of bytes, got {max_memory!r}") from None
    if not limit > 0:
        raise ValueError(f"max_memory must be > 0 bytes, got {max_memory!r}")
    return limit


def _address_space_left() -> float:
    """Bytes of address space this process may still map under RLIMIT_AS; inf without a limit
    or where the system does not tell."""
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        if soft == resource.RLIM_INFINITY:
            return float("inf")
        with open("/proc/self/statm") as statm:
            used = int(statm.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (ImportError, OSError, ValueError, AttributeError):
        return float("inf")
    return float(max(soft - used, 0))
