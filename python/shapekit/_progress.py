"""Progress of long operations (the ``progress=`` callbacks) and the progress bar of multi-file
work: tqdm when it is installed, otherwise nothing is shown."""

from __future__ import annotations

import contextlib
from typing import Any, Iterable, Iterator, Optional

from . import _core
from ._types import ProgressCallback
from .errors import Cancelled

# Seconds between two calls of a progress callback during a C++ call (at most; the core polls
# every 50 ms where it can stop).
INTERVAL = 0.1


class NoStages:
    """What :func:`operation` gives without a callback: stages that do nothing."""

    def stage(self, begin: float, end: float) -> None:
        pass


NO_STAGES = NoStages()


@contextlib.contextmanager
def operation(progress: Optional[ProgressCallback]) -> Iterator[Any]:
    """The ``progress=`` argument of a long operation around its body: ``progress(0.0)`` first,
    then, during the C++ calls inside, ``progress(fraction)`` from this thread with the GIL held
    at most every :data:`INTERVAL` seconds (fractions never decrease), and ``progress(1.0)`` when
    the body has finished (its return value ignored). A False return before that stops the
    operation with :class:`shapekit.errors.Cancelled`; an exception the callback raises stops
    it and propagates. Yields an object whose ``stage(begin, end)`` maps the fractions of the
    next C++ calls into [begin, end] (for bodies making several)."""
    if progress is None:
        yield NO_STAGES
        return
    if not callable(progress):
        raise TypeError(f"progress must be a callable taking the fraction done (0 to 1), got {progress!r}")
    if progress(0.0) is False:
        raise Cancelled("cancelled by the progress callback", 0.0)
    with _core.ProgressScope(progress, INTERVAL) as scope:
        yield scope
    progress(1.0)


class _Silent:
    """The part of tqdm's interface shapekit uses, doing nothing."""

    def __init__(self, iterable: Optional[Iterable[Any]] = None, **_: Any) -> None:
        self._iterable = iterable if iterable is not None else ()
        self.n: float = 0

    def refresh(self) -> None:
        pass

    def __iter__(self) -> Iterator[Any]:
        return iter(self._iterable)

    def update(self, n: int = 1) -> None:
        pass

    def set_postfix_str(self, text: str) -> None:
        pass

    def close(self) -> None:
        pass

    def __enter__(self) -> "_Silent":
        return self

    def __exit__(self, *exc: Any) -> None:
        pass


def progress(
    iterable: Optional[Iterable[Any]] = None,
    *,
    total: Optional[int] = None,
    desc: str = "",
    enabled: bool = True,
    unit: str = "file",
    force: bool = False,
    delay: float = 0.0,
) -> Any:
    """A tqdm bar on stderr (hidden when stderr is not a terminal unless ``force``, or when
    ``enabled`` is False), shown once ``delay`` seconds have passed."""
    if enabled:
        try:
            from tqdm.auto import tqdm
        except ImportError:
            pass
        else:
            # disable=None: tqdm turns itself off when stderr is not a terminal (pipes, CI logs).
            return tqdm(
                iterable,
                total=total,
                desc=desc,
                unit=unit,
                disable=False if force else None,
                leave=False,
                delay=0.0 if force else delay,
                miniters=0,  # redrawn at most every 0.1 s (mininterval), whatever the steps
            )
    return _Silent(iterable)


class BarFeed:
    """A ``progress=`` callback moving ``bar`` (total: files) to ``done`` files plus the fraction
    of the current file's long operation."""

    def __init__(self, bar: Any) -> None:
        self.bar = bar
        self.done = 0

    def __call__(self, fraction: float) -> None:
        self.bar.n = round(self.done + min(max(fraction, 0.0), 1.0), 2)
        self.bar.update(0)  # drawn when tqdm's delay and interval allow

    def file_done(self) -> None:
        self.done += 1
        self.bar.n = self.done
        self.bar.update(0)
