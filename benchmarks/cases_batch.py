"""Batch throughput (shapekit.batch, topology rows to Parquet) over 1, 2 and 4 Dask workers,
beside a plain Python loop over the same files (ratio above 1: the batch run is faster).

Quick mode: eight small generated meshes on Dask's local threaded scheduler (no cluster start-up).
Full mode: the shared meshes (or 32 generated ones) on a dask.distributed LocalCluster of thread
workers, one thread each."""

from __future__ import annotations

import tempfile
import warnings
from pathlib import Path

import shapekit
from run import SHARED, optional
from shapekit.primitives import icosphere


def _files(folder: Path, quick: bool):
    if not quick and SHARED.is_dir():
        return sorted(p for p in SHARED.iterdir() if p.suffix in (".obj", ".off", ".ply", ".stl"))
    for k in range(8 if quick else 32):
        icosphere(2 + k % (2 if quick else 4), center=(k, 0, 0)).save(folder / f"ball{k}.ply")
    return sorted(folder.iterdir())


def run(suite, quick: bool) -> None:
    if not (optional("dask") and optional("pyarrow")):
        print("batch: dask or pyarrow not installed, skipped")
        return
    from shapekit import batch

    with tempfile.TemporaryDirectory() as tmp:
        files = _files(Path(tmp), quick)
        size_mb = sum(p.stat().st_size for p in files) / 1e6

        def plain_loop():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                return [shapekit.load(p).topology() for p in files]

        for workers in (1, 2, 4):
            cluster = None
            if not quick and optional("distributed"):
                from distributed import LocalCluster

                cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=False, dashboard_address=None)
            runs = iter(range(1000))

            def batch_run():
                # A fresh dataset each time: a rerun into the same one would skip every file.
                out = Path(tmp) / f"ds-{workers}-{next(runs)}"
                summary = batch.run(files, out, scheduler=cluster, workers=workers, resume=False, progress=False)
                assert summary.errors == 0
                return summary

            where = "LocalCluster" if cluster else "threads"
            suite.case(
                f"batch topology, {len(files)} files ({size_mb:.1f} MB), {workers} {where} worker(s)",
                batch_run,
                {"plain loop": plain_loop},
            )
            row = suite.rows[-1]
            print(f"{'':40} {len(files) / row['shapekit_s']:.1f} files/s, {size_mb / row['shapekit_s']:.1f} MB/s")
            if cluster is not None:
                cluster.close()
