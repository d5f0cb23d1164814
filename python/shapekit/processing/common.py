"""What the processing operations share: report values measured on first read, triangle input,
the CGAL module."""

from __future__ import annotations

import contextvars
from types import ModuleType
from typing import Any, Callable, Tuple

from .._optional import cgal
from ..mesh import Mesh
from ..repair import triangulate


class _Deferred:
    """A report value, ``function(*args)``, computed on the first get() in the context (checked
    mode) of its creation and then kept; pickled as the computed value."""

    __slots__ = ("_args", "_context", "_function", "_value")

    def __init__(self, function: Any, *args: Any):
        self._function, self._args, self._context, self._value = function, args, contextvars.copy_context(), None

    def get(self) -> Any:
        if self._args is not None:
            self._value = self._context.run(self._function, *self._args)
            self._function = self._args = self._context = None  # type: ignore[assignment]
        return self._value

    def __reduce__(self) -> Tuple[Callable[[Any], Any], Tuple[Any]]:
        return (_identity, (self.get(),))


def _identity(value: Any) -> Any:
    return value


def _value(item: Any) -> Any:
    """A report field's value: a _Deferred computed now, anything else (a pickled value) as is."""
    return item.get() if isinstance(item, _Deferred) else item


def _as_triangles(mesh: Mesh) -> Tuple[Mesh, bool]:
    if mesh.is_triangle_mesh:
        return mesh, False
    return triangulate(mesh)[0], True


def _cgal(operation: str) -> ModuleType:
    """The remeshing bindings of shapekit._cgal, or CGALUnavailableError naming ``operation``."""
    remeshing: ModuleType = cgal(f"shapekit.processing.{operation}").remeshing
    return remeshing
