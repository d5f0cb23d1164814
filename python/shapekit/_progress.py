"""A progress bar for multi-file work: tqdm when it is installed, otherwise nothing is shown."""

from __future__ import annotations

from typing import Any, Iterable, Optional


class _Silent:
    """The part of tqdm's interface shapekit uses, doing nothing."""

    def __init__(self, iterable: Optional[Iterable[Any]] = None, **_: Any) -> None:
        self._iterable = iterable if iterable is not None else ()

    def __iter__(self):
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
):
    """A tqdm bar on stderr (hidden when stderr is not a terminal, or ``enabled`` is False)."""
    if enabled:
        try:
            from tqdm.auto import tqdm
        except ImportError:
            pass
        else:
            # disable=None: tqdm turns itself off when stderr is not a terminal (pipes, CI logs).
            return tqdm(iterable, total=total, desc=desc, unit=unit, disable=None, leave=False)
    return _Silent(iterable)
