"""Batch processing: one operation mapped over many mesh files on Dask, results in Parquet.

:func:`run` loads every file, computes its topology report, applies an operation (a built-in one
from :data:`OPERATIONS` — ``"topology"``, ``"convert"``, ``"voxelize"``, ``"thumbnail"`` — or any
function ``f(mesh, path) -> dict`` of scalar columns) and writes one row per file to a Parquet
dataset (a folder of part files): path, size, sha256, every :class:`shapekit.Topology` field,
the operation's columns, timings in seconds and the error, if any. A file that fails (unreadable,
corrupt, the operation raising) becomes a row with ``error`` set and never stops the run. Rows
are written every ``flush_every`` files, so an interrupted run keeps its work, and a rerun skips
the files already in the dataset (same path, size and modification time): runs are resumable.

Scheduling: without ``scheduler`` every file runs in one of ``workers`` worker processes, so a
file that crashes the interpreter (a signal in a C++ library) costs only its own row, whose error
names the signal; ``"threads"``, ``"processes"`` and ``"synchronous"`` are Dask's local
schedulers; ``scheduler`` may also be a ``dask.distributed`` address (``"tcp://host:8786"``), a
``Client`` or a ``LocalCluster``.
Needs the ``batch`` extra: dask, distributed (for clusters), pyarrow, tqdm (progress bar).
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import os
import signal
import socket
import time
import traceback
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, Callable, Dict, Iterable, List, Literal, Optional, Sequence, Tuple, Union, cast

import numpy as np

from . import _core, volume
from ._files import os_path, require_regular_file
from ._progress import progress as progress_bar
from ._types import ProgressCallback, Shading
from .errors import Cancelled
from .io import ATTRIBUTE_KEYS, save
from .mesh import Mesh
from .rendering import Camera, render_mesh, save_png
from .topology import Topology

__all__ = ["run", "read", "process_file", "mesh_files", "OPERATIONS", "BatchSummary", "topology_schema"]

MESH_SUFFIXES = (".obj", ".off", ".stl", ".ply")
# The row's `warnings` column records splits; this filter only matches warnings raised from
# this module's own Mesh construction, so user code keeps its warnings.
warnings.filterwarnings("ignore", message="the mesh was split to fit", module=__name__)
Operation = Union[str, Callable[..., Optional[Dict[str, Any]]]]


def mesh_files(
    items: Union[str, os.PathLike[str], Iterable[Union[str, os.PathLike[str]]]], recursive: bool = False
) -> List[Path]:
    """Files given directly, plus the mesh files (OBJ, OFF, STL, PLY) in the folders given, sorted.
    A folder's entries with a mesh suffix that are not regular files (a FIFO, a device, a broken
    link) are listed too, so that reading them reports why instead of skipping them unseen."""
    if isinstance(items, (str, os.PathLike)):
        items = [items]
    out: List[Path] = []
    for item in items:
        path = Path(item)
        if path.is_dir():
            found = path.rglob("*") if recursive else path.glob("*")
            out.extend(sorted(p for p in found if not p.is_dir() and p.suffix.lower() in MESH_SUFFIXES))
        else:
            out.append(path)
    return out


# ------------------------------------------------------------------------------ the built-in operations


def _op_topology(mesh: Mesh, path: Path) -> Dict[str, Any]:
    return {}


def _op_convert(mesh: Mesh, path: Path, *, output_dir: str, format: str = "ply", binary: bool = True) -> Dict[str, Any]:
    out = Path(output_dir) / (path.stem + "." + format.lower().lstrip("."))
    save(mesh, out, binary=binary)
    return {"output": str(out)}


def voxel_size_for(mesh: Mesh, resolution: int, voxel_size: Optional[float] = None) -> float:
    """``voxel_size`` if given, else the bounding box's longest side over ``resolution`` voxels."""
    if voxel_size:
        return float(voxel_size)
    extent = float(np.ptp(mesh.vertices, axis=0).max()) if mesh.n_vertices else 0.0
    return extent / resolution if extent > 0 else 1.0


def _op_voxelize(
    mesh: Mesh,
    path: Path,
    *,
    resolution: int = 64,
    voxel_size: Optional[float] = None,
    half_width: float = 3.0,
    output_dir: Optional[str] = None,
    progress: Optional[ProgressCallback] = None,
) -> Dict[str, Any]:
    size = voxel_size_for(mesh, resolution, voxel_size)
    grid = volume.mesh_to_level_set(mesh, size, half_width, progress=progress)
    out = None
    if output_dir:
        out = str(Path(output_dir) / (path.stem + ".vdb"))
        grid.save(out)
    return {
        "voxel_size": size,
        "active_voxels": int(grid.active_voxel_count),
        "enclosed_volume": float(grid.enclosed_volume()),
        "vdb": out,
    }


def _op_thumbnail(
    mesh: Mesh, path: Path, *, output_dir: str, size: int = 128, shading: Shading = "flat"
) -> Dict[str, Any]:
    camera = Camera.framing(mesh.vertices, width=size, height=size)
    image = render_mesh(mesh, camera, shading=shading, cull_backfaces=False)
    out = Path(output_dir) / (path.stem + ".png")
    save_png(out, image)
    return {"thumbnail": str(out), "coverage": float((np.asarray(image) != 255).any(axis=2).mean())}


#: name -> f(mesh, path, **options) -> dict of extra columns.
OPERATIONS: Dict[str, Callable[..., Dict[str, Any]]] = {
    "topology": _op_topology,
    "convert": _op_convert,
    "voxelize": _op_voxelize,
    "thumbnail": _op_thumbnail,
}

# Output folders the built-in operations write into (created before the run).
_OUTPUT_OPTIONS = ("output_dir",)
# The built-in operations taking a progress= callback (the fraction of their long C++ call).
_REPORTING = (_op_voxelize,)


# ------------------------------------------------------------------------------ rows


def _sha256(path: Path) -> Tuple[str, int]:
    require_regular_file(path)  # a FIFO would block the open below forever
    digest, size = hashlib.sha256(), 0
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
            size += len(block)
    return digest.hexdigest(), size


def _load(path: Path) -> Tuple[Mesh, List[str]]:
    """Loads like shapekit.load, returning the reader's notes (skipped file content) for the row
    instead of emitting them as warnings."""
    data = _core.io.read_mesh(os_path(path)[0], "", Path(path).suffix.lower() == ".stl")  # STL welded, as load does
    attributes = {k: v for k in ATTRIBUTE_KEYS if (v := getattr(data, k)) is not None}
    mesh = Mesh._from_arrays(data.vertices, data.face_offsets, data.face_indices, attributes)
    return mesh, list(data.warnings)


def _operation_name(operation: Operation) -> str:
    return operation if isinstance(operation, str) else getattr(operation, "__name__", "function")


def _options_key(options: Optional[Dict[str, Any]]) -> str:
    """The options as canonical JSON: with the operation, what decides whether a row is reusable."""
    return json.dumps(dict(options or {}), sort_keys=True, default=str)


def process_file(
    path: Union[str, os.PathLike[str]],
    operation: Operation = "topology",
    options: Optional[Dict[str, Any]] = None,
    progress: Optional[ProgressCallback] = None,
) -> Dict[str, Any]:
    """The row of one file (runs on a worker): never raises; a failure fills ``error`` (the
    exception's type and message) and leaves the columns that could not be computed null.
    ``progress``: called with the fraction done (0 to 1) of a built-in operation that reports it
    (``voxelize``)."""
    start = time.perf_counter()
    path = Path(path)
    row: Dict[str, Any] = {
        "path": str(path.resolve()),
        "size": None,
        "mtime_ns": None,
        "sha256": None,
        "operation": _operation_name(operation),
        "options": _options_key(options),
        "error": None,
        "warnings": [],
        "worker": f"{socket.gethostname()}:{os.getpid()}",
        "load_s": None,
        "topology_s": None,
        "operation_s": None,
        "total_s": None,
    }
    try:
        stat = path.stat()
        row["mtime_ns"] = stat.st_mtime_ns
        row["sha256"], row["size"] = _sha256(path)
        t = time.perf_counter()
        mesh, row["warnings"] = _load(path)
        row["load_s"] = time.perf_counter() - t
        t = time.perf_counter()
        row.update(mesh.topology().to_dict())
        row["topology_s"] = time.perf_counter() - t
        function = OPERATIONS[operation] if isinstance(operation, str) else operation
        t = time.perf_counter()
        reporting = {"progress": progress} if progress is not None and function in _REPORTING else {}
        extra = function(mesh, path, **(options or {}), **reporting) or {}
        row["operation_s"] = time.perf_counter() - t
        # The topology columns describe the mesh as stored; an operation that needed the
        # half-edge structure worked on the split form, which the row says.
        if mesh.has_halfedge_structure and mesh.split:
            row["warnings"].append(f"split to fit the half-edge structure: {mesh.split.summary()}")
        clash = set(extra) & set(row)
        if clash:
            raise ValueError(f"the operation returned columns that are already in every row: {sorted(clash)}")
        row.update(extra)
    except Exception as error:  # a bad file is an error row, never the end of the run
        row["error"] = f"{type(error).__name__}: {error}" if str(error) else traceback.format_exc(limit=1)
    row["total_s"] = time.perf_counter() - start
    return row


# ------------------------------------------------------------------------------ Parquet


def topology_schema() -> List[Any]:
    """The pyarrow fields of the Topology columns, derived from the dataclass's annotations."""
    import pyarrow as pa

    by_annotation = {
        "int": pa.int64(),
        "bool": pa.bool_(),
        "float": pa.float64(),
        "Optional[int]": pa.int64(),
        "Optional[float]": pa.float64(),
        "List[np.ndarray]": pa.list_(pa.list_(pa.int64())),
    }
    arrays = {
        "nonmanifold_edges": pa.list_(pa.list_(pa.int64())),
        "nonmanifold_vertices": pa.list_(pa.int64()),
        "bbox": pa.list_(pa.list_(pa.float64())),
    }
    fields = []
    for f in dataclasses.fields(Topology):
        kind = arrays.get(f.name) or by_annotation.get(str(f.type))
        if kind is None:
            raise TypeError(f"no Parquet type for Topology.{f.name}: {f.type}")
        fields.append(pa.field(f.name, kind))
    return fields


def _base_schema() -> List[Any]:
    import pyarrow as pa

    return [
        pa.field("path", pa.string()),
        pa.field("size", pa.int64()),
        pa.field("mtime_ns", pa.int64()),
        pa.field("sha256", pa.string()),
        pa.field("operation", pa.string()),
        pa.field("options", pa.string()),
        pa.field("error", pa.string()),
        pa.field("warnings", pa.list_(pa.string())),
        pa.field("worker", pa.string()),
        pa.field("load_s", pa.float64()),
        pa.field("topology_s", pa.float64()),
        pa.field("operation_s", pa.float64()),
        pa.field("total_s", pa.float64()),
    ] + topology_schema()


class _Writer:
    """Buffers rows and writes them as numbered part files of a Parquet dataset folder."""

    def __init__(self, folder: Path, flush_every: int) -> None:
        self.folder, self.flush_every = folder, max(1, int(flush_every))
        self.rows: List[Dict[str, Any]] = []
        self.folder.mkdir(parents=True, exist_ok=True)
        self.stamp, self.parts = time.time_ns(), 0

    def add(self, row: Dict[str, Any]) -> None:
        self.rows.append(row)
        if len(self.rows) >= self.flush_every:
            self.flush()

    def flush(self) -> None:
        if not self.rows:
            return
        import pyarrow as pa
        import pyarrow.parquet as pq

        base = _base_schema()
        known = {f.name for f in base}
        extra_names = list(dict.fromkeys(k for r in self.rows for k in r if k not in known))
        table = pa.Table.from_pylist(self.rows, schema=pa.schema(base)) if not extra_names else None
        if extra_names:
            extras = pa.Table.from_pylist([{k: r.get(k) for k in extra_names} for r in self.rows])
            core = pa.Table.from_pylist([{k: r.get(k) for k in known} for r in self.rows], schema=pa.schema(base))
            table = core
            for name in extra_names:
                table = table.append_column(name, extras.column(name))
        # Written under a temporary name and renamed: a reader never sees half a part file.
        name = f"part-{self.stamp}-{self.parts:05d}.parquet"
        pq.write_table(table, self.folder / (name + ".tmp"))
        os.replace(self.folder / (name + ".tmp"), self.folder / name)
        self.parts += 1
        self.rows = []


def _all_rows(dataset: Union[str, os.PathLike[str]]) -> Any:
    """Every row of every part file, in the order written."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    parts = sorted(Path(dataset).glob("part-*.parquet"))
    if not parts:
        return pa.Table.from_pylist([], schema=pa.schema(_base_schema()))
    return pa.concat_tables([pq.read_table(p) for p in parts], promote_options="permissive")


def read(dataset: Union[str, os.PathLike[str]]) -> Any:
    """The dataset as one pyarrow Table, one row per path (the most recent one where a file was
    processed again). Part files with different operation columns are merged (missing = null)."""
    import pyarrow as pa

    table = _all_rows(dataset)
    paths = table.column("path").to_pylist()
    last = {p: i for i, p in enumerate(paths)}
    keep = sorted(last.values())
    if len(keep) != len(paths):
        table = table.take(pa.array(keep))
    return table.sort_by("path") if table.num_rows else table


# ------------------------------------------------------------------------------ running


@dataclass(frozen=True)
class BatchSummary:
    """What one :func:`run` did: ``processed`` files now (``errors`` of them failed), ``skipped``
    as already done, in ``seconds`` of wall time, with the ``dataset`` folder."""

    dataset: Path
    total: int
    processed: int
    skipped: int
    errors: int
    seconds: float

    @property
    def files_per_second(self) -> float:
        return self.processed / self.seconds if self.seconds > 0 else float("inf")

    def table(self) -> Any:
        """The dataset (:func:`read`)."""
        return read(self.dataset)


def _done(
    dataset: Path, retry_errors: bool, operation: Operation, options: Dict[str, Any]
) -> Dict[str, Tuple[Any, Any]]:
    """path -> (size, mtime) of the latest row per path made by this operation with these options."""
    if not dataset.is_dir():
        return {}
    table = _all_rows(dataset)
    if not table.num_rows:
        return {}
    names = ("path", "size", "mtime_ns", "error", "operation", "options")
    columns = [table.column(c).to_pylist() if c in table.column_names else [None] * table.num_rows for c in names]
    name, key = _operation_name(operation), _options_key(options)
    done = {}
    for p, s, m, e, o, k in zip(*columns):
        if o == name and k == key:
            done[p] = None if retry_errors and e is not None else (s, m)
    return {p: v for p, v in done.items() if v is not None}


def _cluster_client(scheduler: Any) -> Tuple[Any, bool]:
    """(client, whether we opened it) for an address, a Client or a cluster object."""
    from distributed import Client

    if isinstance(scheduler, Client):
        return scheduler, False
    address = getattr(scheduler, "scheduler_address", scheduler)
    return Client(address, set_as_default=False), True


def run(
    inputs: Union[str, os.PathLike[str], Iterable[Union[str, os.PathLike[str]]]],
    output: Union[str, os.PathLike[str]],
    operation: Operation = "topology",
    *,
    options: Optional[Dict[str, Any]] = None,
    scheduler: Any = None,
    workers: Optional[int] = None,
    recursive: bool = False,
    resume: bool = True,
    retry_errors: bool = False,
    flush_every: int = 64,
    progress: Union[bool, Literal["always"], ProgressCallback] = True,
    on_row: Optional[Callable[[Dict[str, Any]], None]] = None,
) -> BatchSummary:
    """Apply ``operation`` to every mesh file of ``inputs`` (files and folders) and write the
    rows to the Parquet dataset folder ``output``; returns a :class:`BatchSummary`.

    ``operation``: a name from :data:`OPERATIONS` (``convert`` and ``thumbnail`` need
    ``options={"output_dir": ...}``; ``voxelize`` takes ``resolution`` or ``voxel_size``) or a
    function ``f(mesh, path, **options)`` returning a dict of scalar columns (for a cluster it
    must be importable or picklable by cloudpickle). ``scheduler``: None for ``workers`` worker
    processes (default the CPU count; a file whose process dies gets an error row naming the
    signal, and a new process takes over), ``"threads"``, ``"processes"`` or ``"synchronous"``
    for Dask's local schedulers, or a ``dask.distributed`` address,
    ``Client`` or cluster. ``resume``: skip files already in the dataset with the same path, size
    and modification time, made by the same operation with the same options (error rows too,
    unless ``retry_errors``). Rows are flushed every
    ``flush_every`` files. ``progress``: True for a tqdm bar on stderr when it is a terminal,
    ``"always"`` for one even when it is not, False for none, or a callback called from this
    thread with the fraction of the files done (0 to 1, never decreasing; the fractions of the
    files under way in worker processes count, for operations that report them) that cancels
    the run with :class:`shapekit.errors.Cancelled` by returning False (the rows so far are
    written, so a rerun resumes). ``on_row``: called from this thread with each row (a dict of
    its columns) as it is added."""
    if isinstance(operation, str) and operation not in OPERATIONS:
        raise ValueError(f"unknown operation {operation!r}; choose from {', '.join(OPERATIONS)} or pass a function")
    if not isinstance(operation, str) and not callable(operation):
        raise TypeError(f"operation must be a name or a function, got {type(operation).__name__}")
    options = dict(options or {})
    for key in _OUTPUT_OPTIONS:
        if options.get(key):
            Path(options[key]).mkdir(parents=True, exist_ok=True)
    dataset = Path(output)
    start = time.perf_counter()
    files = list(dict.fromkeys(str(p.resolve()) for p in mesh_files(inputs, recursive)))
    done = _done(dataset, retry_errors, operation, options) if resume else {}
    todo = []
    for f in files:
        previous = done.get(f)
        try:
            stat = os.stat(f)
            current = (stat.st_size, stat.st_mtime_ns)
        except OSError:
            current = None  # a missing file: processed (into an error row) unless already recorded
        if previous is None or (current is not None and tuple(previous) != current):
            todo.append(f)
    shown = _RunProgress(progress, len(todo), f"shapekit batch {_operation_name(operation)}")
    writer = _Writer(dataset, flush_every)
    errors = 0
    try:
        for row in _rows(todo, operation, options, scheduler, workers, flush_every, shown.per_file):
            if isinstance(row, _Partial):
                shown.partial(row.path, row.fraction)
                continue
            errors += row["error"] is not None
            writer.add(row)
            if on_row is not None:
                on_row(row)
            shown.file_done(row["path"])
    finally:
        writer.flush()
        shown.close()
    shown.finish()
    return BatchSummary(dataset, len(files), len(todo), len(files) - len(todo), errors, time.perf_counter() - start)


@dataclass(frozen=True)
class _Partial:
    """The fraction of one file's operation done, reported by its worker process."""

    path: str
    fraction: float


class _RunProgress:
    """A run's progress: files done plus the fractions of the files under way, shown on a tqdm
    bar (one file a unit) or given to a ``progress=`` callback (as a fraction of the files)."""

    def __init__(self, progress: Any, total: int, desc: str) -> None:
        if not (isinstance(progress, bool) or progress == "always" or callable(progress)):
            raise TypeError(f'progress must be True, False, "always" or a callable taking a fraction, got {progress!r}')
        self.total, self.done, self.last = total, 0, 0.0
        self.under_way: Dict[str, float] = {}
        self.callback = progress if callable(progress) else None
        self.bar = None
        if self.callback is None:
            self.bar = progress_bar(
                total=total, desc=desc, enabled=bool(progress) and total > 0, force=progress == "always"
            )
        # Whether worker processes report the fraction of each file (only where it is shown).
        self.per_file = self.callback is not None or not getattr(self.bar, "disable", True)
        self._report(0.0)

    def _report(self, fraction: float) -> None:
        if self.callback is None:
            return
        self.last = max(self.last, min(fraction, 1.0))
        if self.callback(self.last) is False:
            raise Cancelled("batch run cancelled by the progress callback", self.last)

    def _show(self) -> None:
        files = self.done + sum(self.under_way.values())
        if self.bar is not None:
            self.bar.n = round(files, 2)
            self.bar.update(0)  # drawn when tqdm's interval allows
        if self.total:
            self._report(files / self.total)

    def partial(self, path: str, fraction: float) -> None:
        self.under_way[path] = min(max(fraction, 0.0), 1.0)
        self._show()

    def file_done(self, path: str) -> None:
        self.under_way.pop(path, None)
        self.done += 1
        self._show()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()

    def finish(self) -> None:
        if self.callback is not None:
            self.callback(1.0)  # after the work: its return value is ignored


def _rows(
    todo: Sequence[str],
    operation: Operation,
    options: Dict[str, Any],
    scheduler: Any,
    workers: Optional[int],
    flush_every: int,
    per_file: bool = False,
) -> Iterable[Union[Dict[str, Any], _Partial]]:
    if not todo:
        return
    if scheduler is None or scheduler == "isolated":
        yield from _isolated_rows(todo, operation, options, workers, per_file)
        return
    if scheduler in ("threads", "processes", "synchronous", "sync"):
        yield from _local_rows(todo, operation, options, scheduler, workers, flush_every)
        return
    from distributed import as_completed

    client, opened = _cluster_client(scheduler)
    try:
        futures = client.map(process_file_isolated, list(todo), operation=operation, options=options, pure=False)
        where = {f.key: path for f, path in zip(futures, todo)}
        for future in as_completed(futures, loop=client.loop):
            try:
                yield future.result()
            except Exception as error:  # a worker died on this file (e.g. killed): still one row
                yield _failed_row(where[future.key], operation, error, options)
            future.release()
    finally:
        # A worker gone or the cluster closing: its processes end with it.
        with contextlib.suppress(Exception):
            client.run(_stop_sandboxes)
        if opened:
            client.close()


# The worker processes of process_file_isolated, by (thread, cloudpickled operation and options).
_SANDBOXES: Dict[Any, "_WorkerProcess"] = {}


def process_file_isolated(
    path: Union[str, os.PathLike[str]], operation: Operation = "topology", options: Optional[Dict[str, Any]] = None
) -> Dict[str, Any]:
    """:func:`process_file` in a worker process of this one (kept for this thread's next files
    of the same operation and options), as a Dask cluster's tasks run it: a crash of that
    process costs only this file, an error row naming the signal, where it would kill the Dask
    worker and every task on it."""
    import threading

    import cloudpickle

    from ._batch_worker import read_frame  # _batch_worker imports this module

    payload = cloudpickle.dumps((operation, options or {}))
    key = (threading.get_ident(), hashlib.sha256(payload).hexdigest())
    worker = _SANDBOXES.pop(key, None) or _WorkerProcess(payload, False)
    worker.send(os.fspath(path))
    row: Optional[Dict[str, Any]] = read_frame(worker.stdout)  # None: the process died on this file
    worker.path = None
    if row is None:
        row = _failed_row(os.fspath(path), operation, _died(worker.process.wait()), options)
        worker.stop()
        return row
    if "raise" in row:
        worker.stop()
        if row["kind"] == "KeyboardInterrupt":
            raise KeyboardInterrupt(row["raise"])
        raise RuntimeError(f"the operation stopped the run on {path}: {row['raise']}")
    _SANDBOXES[key] = worker
    return row


def _stop_sandboxes() -> None:
    """Ends this process's worker processes of process_file_isolated (run on every Dask worker
    when a run is over)."""
    while _SANDBOXES:
        _SANDBOXES.popitem()[1].stop()


def _failed_row(
    path: str, operation: Operation, error: Union[BaseException, str], options: Optional[Dict[str, Any]] = None
) -> Dict[str, Any]:
    message = error if isinstance(error, str) else f"{type(error).__name__}: {error}"
    row: Dict[str, Any] = {
        "path": path,
        "operation": _operation_name(operation),
        "options": _options_key(options),
        "error": message,
        "warnings": [],
    }
    try:  # the resume key: a rerun skips the file until it changes
        stat = os.stat(path)
        row["size"], row["mtime_ns"] = stat.st_size, stat.st_mtime_ns
    except OSError:
        pass
    return row


class _WorkerProcess:
    """One ``python -m shapekit._batch_worker`` and the path it is working on."""

    def __init__(self, payload: bytes, with_progress: bool) -> None:
        import subprocess
        import sys

        from ._batch_worker import write_frame  # _batch_worker imports this module

        # stdout unbuffered: a frame read leaves nothing behind in a buffer, so wait() on the
        # pipe sees every frame still to read (progress frames come several per file).
        self.process = subprocess.Popen(
            [sys.executable, "-m", "shapekit._batch_worker"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, bufsize=0
        )
        self.stdin, self.stdout = cast(IO[bytes], self.process.stdin), cast(IO[bytes], self.process.stdout)  # pipes
        write_frame(self.stdin, (list(sys.path), payload, with_progress))
        self.path: Optional[str] = None

    def send(self, path: Optional[str]) -> None:
        from ._batch_worker import write_frame  # _batch_worker imports this module

        write_frame(self.stdin, path)
        self.path = path

    def stop(self) -> None:
        try:
            self.send(None)
            self.stdin.close()
        except OSError:
            pass
        try:
            self.process.wait(timeout=5)
        except Exception:
            self.process.kill()
            self.process.wait()
        self.stdout.close()


def _died(exitcode: Optional[int]) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            name = signal.Signals(-exitcode).name
        except ValueError:
            name = "an unknown signal"
        return f"WorkerCrashed: the worker process died of signal {-exitcode} ({name}) on this file"
    return f"WorkerCrashed: the worker process exited with code {exitcode} on this file"


def _isolated_rows(
    todo: Sequence[str], operation: Operation, options: Dict[str, Any], workers: Optional[int], per_file: bool = False
) -> Iterable[Union[Dict[str, Any], _Partial]]:
    """Each file in one of ``workers`` worker processes, rows as they finish (with ``per_file``,
    also the fractions of the files under way). A worker that dies costs only the file it was on
    (an error row naming the signal); a new one replaces it."""
    from multiprocessing.connection import wait

    import cloudpickle

    from ._batch_worker import read_frame  # _batch_worker imports this module

    payload = cloudpickle.dumps((operation, options))
    pending = list(reversed(todo))
    pool = [_WorkerProcess(payload, per_file) for _ in range(max(1, min(workers or os.cpu_count() or 1, len(todo))))]
    try:
        while True:
            for worker in pool:
                if worker.path is None and pending:
                    worker.send(pending.pop())
            busy = [w for w in pool if w.path is not None]
            if not busy:
                return
            ready = wait(cast(Any, [w.stdout for w in busy]))  # pipes, which wait() takes by fileno
            for i, worker in enumerate(pool):
                if worker.path is None or worker.stdout not in ready:
                    continue
                row = read_frame(worker.stdout)  # None: the process died on this file
                if isinstance(row, tuple):  # ("progress", fraction) of the file under way
                    yield _Partial(worker.path, float(row[1]))
                    continue
                if row is None:
                    exitcode = worker.process.wait()
                    row = _failed_row(worker.path, operation, _died(exitcode), options)
                    worker.path = None
                    worker.stop()
                    pool[i] = _WorkerProcess(payload, per_file)
                elif "raise" in row:
                    if row["kind"] == "KeyboardInterrupt":
                        raise KeyboardInterrupt(row["raise"])
                    raise RuntimeError(f"the operation stopped the run on {worker.path}: {row['raise']}")
                else:
                    worker.path = None
                yield row
    finally:
        for worker in pool:
            if worker.path is not None:
                worker.process.kill()
            worker.stop()


def _local_rows(
    todo: Sequence[str],
    operation: Operation,
    options: Dict[str, Any],
    scheduler: str,
    workers: Optional[int],
    flush_every: int,
) -> Iterable[Dict[str, Any]]:
    """Dask's local scheduler, in chunks of at most a flush's worth of files (and a few per
    worker) so rows stream out and an interrupted run loses at most one chunk."""
    import dask

    n_workers = workers or os.cpu_count() or 1
    chunk = max(n_workers, min(max(1, int(flush_every)), 4 * n_workers))
    task = dask.delayed(process_file, pure=False)
    for i in range(0, len(todo), chunk):
        tasks = [task(p, operation, options) for p in todo[i : i + chunk]]
        kwargs = {} if scheduler in ("synchronous", "sync") else {"num_workers": n_workers}
        yield from dask.compute(*tasks, scheduler=scheduler, **kwargs)
