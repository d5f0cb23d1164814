"""shapekit.batch on a two-worker dask.distributed LocalCluster: the shared meshes plus broken
files, one row per file, each row right; resumable reruns; the built-in and user operations."""

import hashlib
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("dask")
pytest.importorskip("pyarrow")
distributed = pytest.importorskip("distributed")

import shapekit  # noqa: E402
from conftest import SHARED, run_isolated, shared_files  # noqa: E402
from shapekit import batch  # noqa: E402

DATA = Path(__file__).resolve().parent / "data"
TOPOLOGY_FIELDS = [f.name for f in __import__("dataclasses").fields(shapekit.Topology)]


@pytest.fixture(scope="module")
def cluster():
    # processes=False: workers are threads of this process (shapekit releases the GIL), which
    # starts in a second instead of spawning interpreters; the scheduler protocol is the same.
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as c:
        yield c


def broken_files(folder: Path) -> dict:
    """Deliberately bad files -> a fragment their error must contain."""
    folder.mkdir(parents=True, exist_ok=True)
    bad = {
        "index_out_of_range.off": ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "vertex 7"),
        "truncated.ply": (
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
            "0 0 0\n1 0 0\n",
            "MeshFormatError",
        ),
        "empty.stl": ("", "MeshFormatError"),
        "nan.obj": ("v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n", "MeshFormatError"),
        "garbage.obj": ("\x00\xff binary junk \x01\n f 9 9 9\n", "MeshFormatError"),
    }
    out = {}
    for name, (text, fragment) in bad.items():
        (folder / name).write_bytes(text.encode("latin-1"))
        out[str((folder / name).resolve())] = fragment
    return out


def good_files(tmp_path: Path) -> list:
    """The shared meshes where present, else copies of the repository's own test meshes."""
    files = shared_files("meshes") + shared_files("osd-shapes")
    if files:
        return files
    folder = tmp_path / "good"
    folder.mkdir()
    for p in DATA.glob("*"):
        if p.suffix in (".obj", ".off", ".ply", ".stl"):
            shutil.copy(p, folder)
    return sorted(folder.iterdir())


def rows_by_path(dataset):
    return {row["path"]: row for row in batch.read(dataset).to_pylist()}


def assert_row_matches_the_file(row: dict, path: Path) -> None:
    data = path.read_bytes()
    assert row["size"] == len(data) and row["sha256"] == hashlib.sha256(data).hexdigest()
    assert row["error"] is None, row["error"]
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        expected = shapekit.load(path).topology().to_dict()
    for name in TOPOLOGY_FIELDS:
        got, want = row[name], expected[name]
        if isinstance(want, float):
            assert math.isclose(got, want, rel_tol=1e-12, abs_tol=1e-12), (path.name, name)
        else:
            assert got == want, (path.name, name, got, want)
    assert row["load_s"] >= 0 and row["topology_s"] >= 0 and row["total_s"] >= row["load_s"]


def test_every_file_gets_one_right_row_on_a_two_worker_cluster(cluster, tmp_path):
    good = good_files(tmp_path)
    bad = broken_files(tmp_path / "bad")
    missing = str((tmp_path / "vanished.obj").resolve())
    inputs = [str(p) for p in good] + [str(tmp_path / "bad"), missing]
    summary = batch.run(
        inputs, tmp_path / "topology.parquet", scheduler=cluster.scheduler_address, flush_every=7, progress=False
    )
    rows = rows_by_path(summary.dataset)
    assert summary.total == len(good) + len(bad) + 1 == len(rows)
    assert summary.errors == len(bad) + 1 and summary.skipped == 0
    for path in good:
        assert_row_matches_the_file(rows[str(path.resolve())], path)
    for path, fragment in bad.items():
        row = rows[path]
        assert fragment in row["error"] and row["n_vertices"] is None and row["sha256"] is not None
    assert "No such file" in rows[missing]["error"] or "FileNotFoundError" in rows[missing]["error"]
    assert len({row["worker"] for row in rows.values() if row["worker"]}) >= 1
    assert len(list(Path(summary.dataset).glob("part-*.parquet"))) == math.ceil(len(rows) / 7)


def test_known_properties_of_the_shared_meshes(cluster, tmp_path):
    if not (SHARED / "meshes").is_dir():
        pytest.skip("../shared/data is not available")
    names = ["fertility.off", "rocker-arm.obj", "camelhead.off", "truck.obj", "stanford-bunny.obj"]
    summary = batch.run([SHARED / "meshes" / n for n in names], tmp_path / "ds", scheduler=cluster, progress=False)
    rows = {Path(r["path"]).name: r for r in summary.table().to_pylist()}
    assert rows["fertility.off"]["genus"] == 4 and rows["rocker-arm.obj"]["genus"] == 1
    assert rows["camelhead.off"]["n_boundary_loops"] == 1
    assert rows["truck.obj"]["n_components"] == 50 and len(rows["truck.obj"]["nonmanifold_edges"]) == 54
    # The topology operation reads the arrays as stored: nothing is split, so nothing is noted.
    assert not any("split" in w for w in rows["truck.obj"]["warnings"])
    assert rows["stanford-bunny.obj"]["n_unreferenced_vertices"] == 1113
    assert rows["fertility.off"]["signed_volume"] > 0


def test_reruns_skip_done_files_and_redo_changed_ones(cluster, tmp_path):
    folder = tmp_path / "in"
    folder.mkdir()
    for p in DATA.glob("io_*"):
        shutil.copy(p, folder)
    broken_files(folder)
    n = len(list(folder.iterdir()))
    out = tmp_path / "ds"
    first = batch.run(folder, out, scheduler=cluster, progress=False)
    assert (first.processed, first.skipped) == (n, 0)
    again = batch.run(folder, out, scheduler=cluster, progress=False)
    assert (again.processed, again.skipped) == (0, n)
    (folder / "empty.stl").write_bytes(Path(DATA / "io_tetra_ascii.stl").read_bytes())  # fixed and changed
    third = batch.run(folder, out, scheduler=cluster, progress=False)
    assert (third.processed, third.skipped, third.errors) == (1, n - 1, 0)
    still_broken = sum(row["error"] is not None for row in rows_by_path(out).values())
    assert still_broken >= 4  # the 4 broken files left
    retried = batch.run(folder, out, scheduler=cluster, retry_errors=True, progress=False)
    assert retried.processed == retried.errors == still_broken
    rows = rows_by_path(out)
    assert len(rows) == n and rows[str((folder / "empty.stl").resolve())]["n_faces"] == 4


def test_an_interrupted_run_resumes_where_it_stopped(tmp_path):
    folder = tmp_path / "in"
    folder.mkdir()
    for k in range(6):
        shapekit.primitives.icosphere(k % 3).save(folder / f"ball{k}.ply")
    seen = []

    def faces(mesh, path):  # stops the first run at its fifth file
        seen.append(path.name)
        if len(seen) == 5:
            raise KeyboardInterrupt  # not an error row: the run itself is stopped
        return {"n": mesh.n_faces}

    out = tmp_path / "ds"
    with pytest.raises(KeyboardInterrupt):
        batch.run(folder, out, faces, scheduler="synchronous", flush_every=2, progress=False)
    assert len(rows_by_path(out)) == 4  # two flushed parts survive
    rest = batch.run(folder, out, faces, scheduler="synchronous", progress=False)
    assert (rest.processed, rest.skipped) == (2, 4)
    rows = rows_by_path(out)
    assert sorted(r["n"] for r in rows.values()) == sorted(20 * 4 ** (k % 3) for k in range(6))


def test_operations_voxelize_convert_thumbnail_and_user_functions(cluster, tmp_path):
    folder = tmp_path / "in"
    folder.mkdir()
    shapekit.primitives.icosphere(2).save(folder / "ball.obj")
    shapekit.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]).save(folder / "sheet.off")
    vox = rows_by_path(
        batch.run(
            folder, tmp_path / "vox", "voxelize", options={"resolution": 20}, scheduler=cluster, progress=False
        ).dataset
    )
    ball, sheet = vox[str((folder / "ball.obj").resolve())], vox[str((folder / "sheet.off").resolve())]
    assert ball["enclosed_volume"] == pytest.approx(ball["signed_volume"], rel=0.05) and ball["active_voxels"] > 0
    assert "closed mesh" in sheet["error"] and sheet["n_faces"] == 1  # topology done before the failure
    conv = batch.run(
        folder,
        tmp_path / "conv",
        "convert",
        options={"output_dir": str(tmp_path / "ply")},
        scheduler=cluster,
        progress=False,
    )
    for row in conv.table().to_pylist():
        assert shapekit.load(row["output"]).n_faces == row["n_faces"]
    thumbs = (
        batch.run(
            folder,
            tmp_path / "png",
            "thumbnail",
            options={"output_dir": str(tmp_path / "thumbs"), "size": 48},
            scheduler=cluster,
            progress=False,
        )
        .table()
        .to_pylist()
    )
    assert all(Path(r["thumbnail"]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and r["coverage"] > 0 for r in thumbs)

    def valence_stats(mesh, path):
        valence = mesh.valence()
        return {"max_valence": int(valence.max()), "name": path.stem}

    user = rows_by_path(batch.run(folder, tmp_path / "user", valence_stats, scheduler=cluster, progress=False).dataset)
    assert user[str((folder / "ball.obj").resolve())]["max_valence"] == 6
    assert user[str((folder / "sheet.off").resolve())]["name"] == "sheet"


def test_the_local_default_scheduler_gives_the_cluster_rows(cluster, tmp_path):
    files = sorted(DATA.glob("io_*"))
    local = batch.run(files, tmp_path / "local", progress=False).table()
    remote = batch.run(files, tmp_path / "remote", scheduler=cluster, progress=False).table()
    for name in ["path", "sha256", "size", "error"] + TOPOLOGY_FIELDS:
        np.testing.assert_equal(local.column(name).to_pylist(), remote.column(name).to_pylist(), err_msg=name)


def test_bad_arguments_and_column_clashes(tmp_path):
    with pytest.raises(ValueError, match="unknown operation 'smooth'"):
        batch.run(DATA, tmp_path / "x", "smooth")
    with pytest.raises(TypeError, match="name or a function"):
        batch.run(DATA, tmp_path / "x", 42)
    row = batch.process_file(DATA / "io_tetra_ascii.stl", lambda mesh, path: {"n_faces": 0})
    assert "already in every row" in row["error"]
    empty = batch.read(tmp_path / "nothing")
    assert empty.num_rows == 0 and "sha256" in empty.column_names


def test_parquet_schema_has_every_topology_field(tmp_path):
    import pyarrow.parquet as pq

    summary = batch.run([DATA / "spot_control_mesh.obj"], tmp_path / "ds", scheduler="synchronous", progress=False)
    schema = pq.read_schema(next(Path(summary.dataset).glob("part-*.parquet")))
    assert set(TOPOLOGY_FIELDS) <= set(schema.names)
    assert (
        str(schema.field("genus").type) == "int64"
        and str(schema.field("bbox").type) == "list<element: list<element: double>>"
    )
    row = summary.table().to_pylist()[0]
    np.testing.assert_array_equal(row["bbox"], shapekit.load(DATA / "spot_control_mesh.obj").topology().bbox)


def crash_on_doomed(mesh, path):
    """A user operation that kills its interpreter on files named doomed*, as a C++ crash does."""
    import os
    import signal

    if path.name.startswith("doomed"):
        os.kill(os.getpid(), signal.SIGSEGV)
    return {"n": mesh.n_faces}


def _balls_and_a_doomed_file(tmp_path, balls):
    folder = tmp_path / "in"
    folder.mkdir()
    for k in range(balls):
        shapekit.primitives.icosphere(k % 2).save(folder / f"ball{k}.ply")
    shapekit.primitives.box().save(folder / "doomed.obj")
    return folder


def _check_crash_rows(out, faces):
    rows = {Path(p).name: r for p, r in rows_by_path(out).items()}
    assert "died of signal 11 (SIGSEGV)" in rows["doomed.obj"]["error"]
    assert sorted(r["n"] for name, r in rows.items() if name != "doomed.obj") == faces


def test_a_crashing_file_costs_only_its_own_row_and_resumes_past_it(tmp_path):
    folder = _balls_and_a_doomed_file(tmp_path, 5)
    out = tmp_path / "ds"
    first = batch.run(folder, out, crash_on_doomed, workers=2, flush_every=2, progress=False)
    assert (first.processed, first.errors) == (6, 1)
    _check_crash_rows(out, [20, 20, 20, 80, 80])
    again = batch.run(folder, out, crash_on_doomed, workers=2, progress=False)
    assert (again.processed, again.skipped) == (0, 6)  # the crash is recorded, not retried forever


def test_a_crashing_file_on_a_process_cluster_costs_only_its_own_row(tmp_path):
    folder = _balls_and_a_doomed_file(tmp_path, 4)
    out = tmp_path / "ds"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        summary = batch.run(folder, out, crash_on_doomed, scheduler=c, progress=False)
        assert len(c.scheduler_info["workers"]) == 2  # the Dask workers survived the crash
    assert (summary.processed, summary.errors) == (5, 1)
    _check_crash_rows(out, [20, 20, 80, 80])


def test_the_resume_key_includes_the_operation_and_its_options(tmp_path):
    folder = tmp_path / "in"
    folder.mkdir()
    for k in range(3):
        shapekit.primitives.icosphere(k).save(folder / f"ball{k}.ply")
    out = tmp_path / "ds"
    assert batch.run(folder, out, scheduler="synchronous", progress=False).processed == 3
    vox = batch.run(folder, out, "voxelize", options={"resolution": 8}, scheduler="synchronous", progress=False)
    assert (vox.processed, vox.skipped) == (3, 0)  # another operation: nothing is reused
    same = batch.run(folder, out, "voxelize", options={"resolution": 8}, scheduler="synchronous", progress=False)
    assert (same.processed, same.skipped) == (0, 3)
    finer = batch.run(folder, out, "voxelize", options={"resolution": 12}, scheduler="synchronous", progress=False)
    assert (finer.processed, finer.skipped) == (3, 0)  # other options: nothing is reused
    rows = rows_by_path(out)
    assert {r["options"] for r in rows.values()} == {'{"resolution": 12}'}
    assert batch.run(folder, out, scheduler="synchronous", progress=False).skipped == 3  # topology rows kept


def test_a_half_written_part_is_never_read(tmp_path):
    folder = tmp_path / "in"
    folder.mkdir()
    shapekit.primitives.icosphere(1).save(folder / "ball.ply")
    out = tmp_path / "ds"
    batch.run(folder, out, scheduler="synchronous", progress=False)
    part = next(out.glob("part-*.parquet"))
    # What a run killed inside pyarrow's write leaves: a truncated file under the temporary name.
    (out / (part.name.replace("part-", "part-9") + ".tmp")).write_bytes(part.read_bytes()[:100])
    assert batch.read(out).num_rows == 1
    assert batch.run(folder, out, scheduler="synchronous", progress=False).skipped == 1


class Fractions:
    """A progress= callback recording what it is called with (and returning ``answer(fraction)``)."""

    def __init__(self, answer=lambda fraction: None):
        self.seen, self.answer = [], answer

    def __call__(self, fraction):
        self.seen.append(fraction)
        return self.answer(fraction)


def _spheres(tmp_path, n, level):
    folder = tmp_path / "in"
    folder.mkdir()
    for k in range(n):
        shapekit.primitives.icosphere(level).save(folder / f"ball{k}.ply")
    return folder


def test_progress_callback_sees_the_files_and_the_fraction_of_the_file_under_way(tmp_path):
    folder = _spheres(tmp_path, 2, 4)
    fractions, rows = Fractions(), []
    # ~0.5 s of level-set construction per file at 256 voxels: reported from inside the worker.
    options = {"resolution": 256}
    summary = batch.run(
        folder, tmp_path / "ds", "voxelize", options=options, workers=1, progress=fractions, on_row=rows.append
    )
    f = fractions.seen
    assert summary.processed == 2 and f[0] == 0.0 and f[-1] == 1.0
    assert all(b >= a for a, b in zip(f, f[1:])), f
    assert 0.5 in f  # the first file done
    assert any(0.0 < x < 0.5 for x in f) and any(0.5 < x < 1.0 for x in f), f  # within each file
    assert sorted(r["path"] for r in rows) == sorted(str(p.resolve()) for p in folder.iterdir())
    assert [r["error"] for r in rows] == [None, None]
    # The rows on_row saw are the dataset's, and the same as without a callback.
    again = batch.run(folder, tmp_path / "plain", "voxelize", options=options, workers=1, progress=False)
    plain = rows_by_path(again.dataset)
    assert {r["path"]: r["active_voxels"] for r in rows} == {p: r["active_voxels"] for p, r in plain.items()}


@pytest.mark.parametrize("scheduler", [None, "synchronous"])
def test_false_from_the_callback_cancels_the_run_keeping_the_rows_done(tmp_path, scheduler):
    from shapekit.errors import Cancelled

    folder = _spheres(tmp_path, 4, 1)
    out = tmp_path / "ds"
    stop_after_the_first_file = Fractions(lambda fraction: fraction < 0.25)
    with pytest.raises(Cancelled) as raised:
        batch.run(folder, out, scheduler=scheduler, workers=1, flush_every=100, progress=stop_after_the_first_file)
    assert raised.value.fraction == 0.25 and 1.0 not in stop_after_the_first_file.seen
    assert len(rows_by_path(out)) == 1  # written although a flush was 99 rows away
    rest = batch.run(folder, out, scheduler=scheduler, workers=1, progress=False)
    assert (rest.processed, rest.skipped) == (3, 1)


def test_bad_progress_is_a_type_error(tmp_path):
    with pytest.raises(TypeError, match='progress must be True, False, "always" or a callable'):
        batch.run(DATA, tmp_path / "x", progress="sometimes")


def test_the_cli_prints_each_failed_file_whole_beside_the_bar(tmp_path):
    import os
    import re
    import subprocess
    import sys

    folder = _spheres(tmp_path, 3, 2)
    bad = broken_files(folder)
    env = dict(os.environ)
    env.pop("SHAPEKIT_CHECK", None)
    run = subprocess.run(
        [sys.executable, "-m", "shapekit", "batch", str(folder), "-o", str(tmp_path / "ds"), "-j", "2", "--progress"],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert run.returncode == 1, run.stderr  # some files failed
    assert re.fullmatch(r"\S+: 8 processed \(5 errors\), 0 skipped as done, \S+ s\n", run.stdout), run.stdout
    # tqdm redraws the bar with carriage returns; the lines it writes above it are whole lines.
    lines = [line.split("\r")[-1] for line in run.stderr.split("\n")]
    failed = {
        line.split(": ")[1]: line for line in lines if line.startswith("shapekit batch: ") and ": warning: " not in line
    }
    assert set(failed) == set(bad), run.stderr
    for path, fragment in bad.items():
        assert fragment in failed[path], failed[path]
    assert "%|" in run.stderr
    quiet = subprocess.run(
        [sys.executable, "-m", "shapekit", "batch", str(folder), "-o", str(tmp_path / "ds2"), "--no-progress", "-q"],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert "%|" not in quiet.stderr and quiet.stderr.count("shapekit batch: ") == len(bad)


@pytest.mark.parametrize("scheduler", [None, "threads"])
@pytest.mark.parametrize("given", ["files", "folder"])
def test_a_fifo_among_the_inputs_gets_an_error_row_at_once_and_the_others_are_processed(tmp_path, scheduler, given):
    # Reading a FIFO once blocked `batch.run` forever; in a fresh interpreter so that cannot hang the suite.
    # A folder scan once left the FIFO out without a row.
    folder = tmp_path / "in"
    folder.mkdir()
    shapekit.primitives.icosphere(1).save(folder / "ball.obj")
    shapekit.primitives.box().save(folder / "box.off")
    fifo = folder / "pipe.obj"
    out = run_isolated(
        f"""
        import os, time
        from shapekit import batch
        os.mkfifo({str(fifo)!r})
        start = time.monotonic()
        inputs = [{str(folder / "ball.obj")!r}, {str(fifo)!r}, {str(folder / "box.off")!r}]
        summary = batch.run(inputs if {given!r} == "files" else {str(folder)!r},
                            {str(tmp_path / "ds")!r}, scheduler={scheduler!r}, workers=2, progress=False)
        print(time.monotonic() - start, summary.processed, summary.errors)
        """,
        timeout=60,
    )
    seconds, processed, errors = out.split()
    assert float(seconds) < 10 and (int(processed), int(errors)) == (3, 1), out
    rows = {Path(p).name: r for p, r in rows_by_path(tmp_path / "ds").items()}
    assert rows["pipe.obj"]["error"] == f"MeshFormatError: {fifo}: cannot read: it is a FIFO, not a regular file"
    for name, faces in (("ball.obj", 80), ("box.off", 12)):
        assert_row_matches_the_file(rows[name], folder / name)
        assert rows[name]["n_faces"] == faces
