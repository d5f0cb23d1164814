"""A worker process of shapekit.batch's local runs (``python -m shapekit._batch_worker``): reads
frames from stdin (first the sys.path and the cloudpickled operation and options, then one path
per frame, None to stop) and writes one row per path to stdout. A fresh interpreter, not a fork
of one running TBB threads and not a re-run of the caller's ``__main__``."""

import os
import pickle
import signal
import struct
import sys
from typing import IO, Any

from .batch import process_file


def read_frame(stream: IO[bytes]) -> Any:
    """The next pickled value on ``stream`` (any object the other side sent), None at its end."""
    head = stream.read(8)
    if len(head) < 8:
        return None
    (size,) = struct.unpack("<Q", head)
    return pickle.loads(stream.read(size))


def write_frame(stream: IO[bytes], value: object) -> None:
    data = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
    stream.write(struct.pack("<Q", len(data)) + data)
    stream.flush()


def main() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    source, sink = sys.stdin.buffer, sys.stdout.buffer
    sys.stdout = sys.stderr  # what the operation prints must not corrupt the frames
    path_list, payload = read_frame(source)
    sys.path[:0] = [p for p in path_list if p not in sys.path]
    import cloudpickle

    operation, options = cloudpickle.loads(payload)
    while True:
        path = read_frame(source)
        if path is None:
            return
        try:
            row = process_file(path, operation, options)
        except BaseException as error:  # KeyboardInterrupt or SystemExit raised by the operation
            row = {"raise": f"{type(error).__name__}: {error}", "kind": type(error).__name__}
        write_frame(sink, row)


if __name__ == "__main__":
    main()
    os._exit(0)
