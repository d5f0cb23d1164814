"""Path arguments and safe file replacement, shared by every reader and writer.

Paths may be str, bytes or os.PathLike; file names need not be UTF-8 (a str from
``os.fsdecode`` with surrogate escapes and the raw bytes name the same file). A path holding a
NUL byte is refused, since the operating system would silently cut the name there.

Writers never touch the target until the new contents are complete: :func:`replacing` gives a
temporary file beside it, which is flushed to disk and renamed over the target only when writing
succeeded; on any failure the old file is left as it was and the temporary file is removed.
The C++ writers do the same in ``shapekit::replace_file`` (cpp/src/io/files.cpp).
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import stat
from typing import Iterator, Tuple, Union

from . import _core
from .errors import MeshFileError, MeshFormatError, file_error_class

PathLike = Union[str, bytes, "os.PathLike[str]", "os.PathLike[bytes]"]


def os_path(path: PathLike) -> Tuple[bytes, str]:
    """``(raw, shown)``: the path as bytes for the system and the C++ core, and as str (what
    ``os.fsdecode`` gives) for messages. TypeError for a non-path, ValueError for a NUL byte."""
    p = os.fspath(path)
    if not isinstance(p, (str, bytes)):
        raise TypeError(f"expected a path (str, bytes or os.PathLike), got {type(path).__name__}")
    raw = os.fsencode(p)
    if b"\0" in raw:
        raise ValueError(f"the path {os.fsdecode(raw)!r} contains a NUL byte")
    return raw, os.fsdecode(raw)


def require_regular_file(path: PathLike) -> None:
    """Raise unless ``path`` is an existing regular file, as the C++ readers do (FileNotFoundError,
    IsADirectoryError, or MeshFormatError for a FIFO, device or socket), without opening it: for
    readers that open the file themselves and would block on a FIFO."""
    _core.io.require_regular_file(os_path(path)[0])


@contextlib.contextmanager
def replacing(path: PathLike) -> Iterator[str]:
    """Yield a temporary path in the target's folder for a writer to fill; on normal exit it is
    flushed to disk and renamed over ``path`` (a symbolic link is followed, an existing file's
    permission bits kept), on an exception removed. Failures raise as the C++ writers do: a
    :class:`~shapekit.errors.MeshFileError` (an OSError of the errno's kind) naming ``path``,
    or a MeshFormatError for a target that is a FIFO, device or socket."""
    raw, shown = os_path(path)
    target = raw
    if os.path.islink(raw) and os.path.exists(raw):
        target = os.path.realpath(raw)
    try:
        st = os.stat(target)
    except FileNotFoundError:
        st = None
    if st is not None and not stat.S_ISREG(st.st_mode):
        if stat.S_ISDIR(st.st_mode):
            raise _file_error(shown, "cannot write: it is a directory", errno.EISDIR)
        kind = next((k for test, k in _KINDS if test(st.st_mode)), "a special file")
        raise MeshFormatError(f"{shown}: cannot write: it is {kind}, not a regular file", shown)
    folder, base = os.path.split(target)
    fd = -1
    while True:
        temp = os.path.join(folder, b"." + base[:200] + b"." + secrets.token_hex(6).encode() + b".tmp")
        try:
            fd = os.open(temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o666)
            break
        except FileExistsError:
            continue
        except OSError as error:
            raise _file_error(shown, "cannot open for writing", error.errno or errno.EIO) from None
    try:
        if st is not None:
            os.fchmod(fd, stat.S_IMODE(st.st_mode))
        os.close(fd)
        yield os.fsdecode(temp)
        fd = os.open(temp, os.O_RDONLY | os.O_CLOEXEC)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(temp, target)
    except OSError as error:
        _remove(temp)
        if error.errno is None:  # raised by a third-party writer without a system error
            raise OSError(f"{shown}: write failed: {error}") from error
        raise _file_error(shown, "write failed", error.errno) from None
    except BaseException:
        _remove(temp)
        raise


# What a non-regular file is, for messages (as the C++ core names them).
_KINDS = (
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def _file_error(shown: str, what: str, code: int) -> MeshFileError:
    """The error the C++ core raises for a failed system call: ``'<path>: <what>: <reason>'``,
    a MeshFileError of the errno's kind (FileNotFoundError, ...)."""
    reason = f"{what}: {os.strerror(code)}"
    return file_error_class(code)(f"{shown}: {reason}", shown, reason=reason, errno=code)


def write_bytes(path: PathLike, data: bytes) -> None:
    """Replace (or create) the file ``path`` with ``data`` through :func:`replacing`."""
    with replacing(path) as temp, open(temp, "wb") as f:
        f.write(data)


def _remove(path: bytes) -> None:
    with contextlib.suppress(FileNotFoundError):
        os.unlink(path)
