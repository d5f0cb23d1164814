"""A worker process of shapekit.batch's local runs (``python -m shapekit._batch_worker``): reads
frames from stdin (first the sys.path, the cloudpickled operation and options and whether to
report progress, then one path per frame, None to stop) and writes one row per path to stdout,
after ``("progress", fraction)`` frames during the operations that report it. A fresh interpreter, not a fork
of one running TBB threads and not a re-run of the caller's ``__main__``."""

import os
import pickle
import signal
import struct
import sys
from typing import IO, Any

from .batch import process_file


def _read_exactly(stream: IO[bytes], size: int) -> bytes:
    """``size`` bytes, fewer only at the end of the stream (an unbuffered pipe returns what it has)."""
    parts, got = [], 0
    while got < size:
        part = stream.read(size - got)
        if not part:
            break
        parts.append(part)
        got += len(part)
    return b"".join(parts)


def read_frame(stream: IO[bytes]) -> Any:
    """The next pickled value on ``stream`` (any object the other side sent), None at its end."""
    head = _read_exactly(stream, 8)
    if len(head) < 8:
        return None
    (size,) = struct.unpack("<Q", head)
    data = _read_exactly(stream, size)
    return pickle.loads(data) if len(data) == size else None


def write_frame(stream: IO[bytes], value: object) -> None:
    data = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
    stream.write(struct.pack("<Q", len(data)) + data)
    stream.flush()


def main() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    source, sink = sys.stdin.buffer, sys.stdout.buffer
    sys.stdout = sys.stderr  # what the operation prints must not corrupt the frames
    path_list, payload, with_progress = read_frame(source)
    sys.path[:0] = [p for p in path_list if p not in sys.path]
    import cloudpickle

    operation, options = cloudpickle.loads(payload)
    while True:
        path = read_frame(source)
        if path is None:
            return
        # ("progress", fraction) frames while the operation runs, then the row (a dict).
        report = (lambda fraction: write_frame(sink, ("progress", fraction))) if with_progress else None
        try:
            row = process_file(path, operation, options, progress=report)
        except BaseException as error:  # KeyboardInterrupt or SystemExit raised by the operation
            row = {"raise": f"{type(error).__name__}: {error}", "kind": type(error).__name__}
        write_frame(sink, row)


if __name__ == "__main__":
    main()
    os._exit(0)
