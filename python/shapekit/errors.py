"""Exceptions raised by shapekit. The C++ core's errors are translated into these at the binding boundary."""

from __future__ import annotations

import errno as _errno
import os
from typing import Optional, Sequence, Tuple, Type


class MeshFormatError(ValueError):
    """A mesh file could not be read or written.

    Attributes: ``path`` (str), ``line`` (1-based line number, or None where the position is not a
    text line), ``byte_offset`` (0-based, or None) and ``reason`` (what was wrong, without the position).
    """

    def __init__(
        self,
        message: str,
        path: str = "",
        line: Optional[int] = None,
        byte_offset: Optional[int] = None,
        reason: str = "",
    ) -> None:
        super().__init__(message)
        self.path = path
        self.line = None if line is None or line < 0 else int(line)
        self.byte_offset = None if byte_offset is None or byte_offset < 0 else int(byte_offset)
        self.reason = reason or message


class MeshFileError(MeshFormatError, OSError):
    """A mesh (or volume, point cloud, image) file could not be opened, read or written because
    the operating system refused: both a :class:`MeshFormatError` and an :class:`OSError`, with
    ``errno``, ``strerror`` and ``filename`` (the path) set. The subclasses below are also the
    matching built-in kind, so ``except FileNotFoundError`` works as it does for ``open()``."""

    def __init__(
        self,
        message: str,
        path: str = "",
        line: Optional[int] = None,
        byte_offset: Optional[int] = None,
        reason: str = "",
        errno: int = 0,
    ) -> None:
        super().__init__(message, path, line, byte_offset, reason)
        self.errno = errno or None
        self.strerror = os.strerror(errno) if errno else None
        self.filename = path

    def __str__(self) -> str:  # the message as given, not OSError's "[Errno n] ..." form
        return str(self.args[0]) if self.args else ""

    def __reduce__(self) -> Tuple[type, Tuple[object, ...]]:
        return type(self), (str(self), self.path, self.line, self.byte_offset, self.reason, self.errno or 0)


class MeshFileNotFoundError(MeshFileError, FileNotFoundError):
    """The file does not exist (errno ENOENT)."""


class MeshIsADirectoryError(MeshFileError, IsADirectoryError):
    """The path names a directory (errno EISDIR)."""


class MeshPermissionError(MeshFileError, PermissionError):
    """Permission denied (errno EACCES or EPERM)."""


_FILE_ERRORS = {
    _errno.ENOENT: MeshFileNotFoundError,
    _errno.EISDIR: MeshIsADirectoryError,
    _errno.EACCES: MeshPermissionError,
    _errno.EPERM: MeshPermissionError,
}


def file_error_class(errno: int) -> Type[MeshFileError]:
    """The MeshFileError subclass for an errno value (the C++ core's file errors become these)."""
    return _FILE_ERRORS.get(errno, MeshFileError)


class NonManifoldError(ValueError):
    """The half-edge structure cannot hold the mesh as given and splitting was not allowed.

    ``faces`` lists every face involved (ascending)."""

    def __init__(self, message: str, faces: Sequence[int] = ()) -> None:
        super().__init__(message)
        self.faces = list(faces)


class Cancelled(Exception):
    """A long operation stopped because its ``progress`` callback returned False; the operation
    returned nothing and its inputs are unchanged. ``fraction`` is the part of the work that was
    done (0 to 1)."""

    def __init__(self, message: str = "cancelled by the progress callback", fraction: float = 0.0) -> None:
        super().__init__(message)
        self.fraction = float(fraction)

    def __reduce__(self) -> Tuple[type, Tuple[object, ...]]:
        return type(self), (str(self), self.fraction)


class CheckError(AssertionError):
    """In checked mode, the C++ result differed from the numpy reference; the message shows how."""


class CGALUnavailableError(ImportError):
    """The operation needs CGAL, and this shapekit was built without it.

    A build with ``-DSHAPEKIT_WITH_CGAL=OFF`` (the Apache-2.0-only build) leaves out the
    GPL-3.0-or-later extension module ``shapekit._cgal``: exact Booleans and CSG
    (``shapekit.csg``), CGAL's Poisson and advancing-front reconstruction, isotropic remeshing
    and hole filling. ``operation`` names what was called."""

    def __init__(self, operation: str) -> None:
        super().__init__(
            f"{operation} needs CGAL, but this shapekit was built without it (SHAPEKIT_WITH_CGAL=OFF, "
            "the Apache-2.0-only build); build with -DSHAPEKIT_WITH_CGAL=ON to use it",
            name="shapekit._cgal",
        )
        self.operation = operation
