"""The `shapekit` command line: every command against the library call it wraps."""

import dataclasses
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import shapekit
from shapekit import cli, csg, volume
from shapekit.primitives import icosphere

DATA = Path(__file__).resolve().parent / "data"
SPOT = DATA / "spot_control_mesh.obj"
CUBE_VERTICES = np.array(
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float
)
CUBE_FACES = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]


def run(capsys, *argv):
    """(exit code, stdout, stderr) of the command line run in this process."""
    code = cli.main([str(a) for a in argv] + ["--no-progress"])
    out, err = capsys.readouterr()
    return code, out, err


def run_process(*argv, timeout=60.0):
    """(completed process, seconds) of `python -m shapekit ARGV` in a fresh interpreter, for inputs
    that once killed or hung it; the timeout fails the test instead of hanging the suite."""
    start = time.monotonic()
    done = subprocess.run(
        [sys.executable, "-m", "shapekit", *map(str, argv)], capture_output=True, text=True, timeout=timeout
    )
    return done, time.monotonic() - start


@pytest.fixture
def files(tmp_path):
    cube = tmp_path / "cube.off"
    shapekit.save(shapekit.Mesh(CUBE_VERTICES, CUBE_FACES), cube)
    ball = tmp_path / "ball.stl"
    shapekit.save(icosphere(2), ball)
    broken = tmp_path / "broken.off"
    broken.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    return {"cube": cube, "ball": ball, "broken": broken}


@pytest.mark.parametrize("name", sorted(cli.COMMANDS))
def test_every_command_has_help(name, capsys):
    with pytest.raises(SystemExit) as stop:
        cli.main([name, "--help"])
    assert stop.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: shapekit {name}") and "--no-progress" in out


def test_the_command_table_holds_the_landed_capabilities():
    assert {"info", "convert", "check", "repair", "subdivide", "boolean", "voxelize", "render"} <= set(cli.COMMANDS)


def test_bad_command_lines_exit_2(capsys):
    for argv in ([], ["frobnicate"], ["subdivide", str(SPOT)], ["boolean", "xor", "a", "b", "-o", "c"]):
        with pytest.raises(SystemExit) as stop:
            cli.main(argv)
        assert stop.value.code == 2
    assert "usage: shapekit" in capsys.readouterr().err


def test_info_one_file_prints_the_topology_table(capsys):
    code, out, _ = run(capsys, "info", SPOT)
    assert code == 0
    assert out.strip() == shapekit.load(SPOT).topology().table()


def test_info_json_for_many_files_equals_the_reports(capsys, files):
    code, out, _ = run(capsys, "info", "--json", SPOT, files["cube"])
    assert code == 0
    items = json.loads(out)
    assert [item.pop("path") for item in items] == [str(SPOT), str(files["cube"])]
    expected = [shapekit.load(p).topology().to_dict() for p in (SPOT, files["cube"])]
    assert items == json.loads(json.dumps(expected))
    assert items[1]["signed_volume"] == pytest.approx(1.0) and items[1]["genus"] == 0


def test_info_on_a_folder_prints_one_line_per_file_and_reports_the_bad_one(capsys, files):
    code, out, err = run(capsys, "info", files["cube"].parent)
    assert code == 1  # broken.off failed, the others still ran
    assert "broken.off" in err and ":6" in err and "vertex 7" in err
    lines = out.strip().splitlines()
    assert lines[0].split()[:4] == ["file", "V", "E", "F"]
    by_name = {Path(line.split()[0]).name: line.split() for line in lines[1:]}
    assert set(by_name) == {"ball.stl", "cube.off"}
    assert by_name["cube.off"][1:4] == ["8", "12", "6"]
    assert by_name["ball.stl"][1:4] == ["162", "480", "320"]  # STL welded on loading: the closed icosphere


def test_info_weld_welds_stl_soups(capsys, files):
    code, out, _ = run(capsys, "info", "--json", "--weld", files["ball"])
    assert code == 0 and json.loads(out)[0]["n_vertices"] == 162 and json.loads(out)[0]["genus"] == 0
    code, out, _ = run(capsys, "info", "--json", files["ball"])  # the default for STL
    assert code == 0 and json.loads(out)[0]["n_vertices"] == 162 and json.loads(out)[0]["is_closed"]


def test_missing_file_is_a_clear_error(capsys, tmp_path):
    code, _, err = run(capsys, "info", tmp_path / "nope.obj")
    assert code == 1 and "nope.obj: no such file" in err


@pytest.mark.parametrize(
    "suffix,extra",
    [(".obj", []), (".off", []), (".ply", []), (".ply", ["--ascii"]), (".stl", []), (".stl", ["--ascii"])],
)
def test_convert_between_every_format(capsys, tmp_path, suffix, extra):
    source = icosphere(1)
    path = tmp_path / "in.obj"
    source.save(path)
    out = tmp_path / f"out{suffix}"
    code, _, err = run(capsys, "convert", path, "-o", out, *extra)
    assert code == 0, err
    back = shapekit.load(out, weld=suffix == ".stl")
    assert (back.n_vertices, back.n_faces) == (source.n_vertices, source.n_faces)
    # Welded STL numbers vertices by first use: compare the triangles' corner positions.
    np.testing.assert_allclose(
        back.vertices[back.faces], source.vertices[source.faces], atol=1e-6 if suffix == ".stl" else 0
    )
    if suffix != ".stl":
        np.testing.assert_array_equal(back.faces, source.faces)


def test_convert_folder_to_another_format_with_meshio(capsys, tmp_path, files):
    pytest.importorskip("meshio")
    files["broken"].unlink()
    code, _, err = run(capsys, "convert", files["cube"].parent, "-d", tmp_path / "vtk", "--to", "vtk")
    assert code == 0, err
    assert sorted(p.name for p in (tmp_path / "vtk").iterdir()) == ["ball.vtk", "cube.vtk"]
    out = tmp_path / "cube.obj"
    assert run(capsys, "convert", tmp_path / "vtk" / "cube.vtk", "-o", out)[0] == 0
    np.testing.assert_array_equal(shapekit.load(out).faces, CUBE_FACES)


def test_convert_refuses_one_output_for_many_inputs(capsys, files):
    code, _, err = run(capsys, "convert", files["cube"], files["ball"], "-o", "x.obj")
    assert code == 1 and "--output names one file but 2 inputs" in err


def test_check_passes_on_agreeing_files(capsys, files):
    code, out, _ = run(capsys, "check", SPOT, files["cube"])
    assert code == 0
    assert [line.split()[0] for line in out.strip().splitlines()] == ["ok", "ok"]


def test_check_all_areas_including_subdivision_and_level_sets(capsys, files):
    code, out, err = run(capsys, "check", "--all", "--weld", files["cube"], files["ball"])
    assert code == 0, out + err
    assert out.count("ok") == 2 and "subdivision, volume" in out


def test_check_exits_3_when_the_reference_disagrees(capsys, monkeypatch, files):
    from shapekit.reference import topology as reference

    original = reference.topology
    monkeypatch.setattr(
        reference,
        "topology",
        lambda *a, **k: dataclasses.replace(original(*a, **k), n_edges=original(*a, **k).n_edges + 1),
    )
    code, out, _ = run(capsys, "check", "--only", "topology", files["cube"])
    assert code == 3
    assert out.startswith("DIFFERS") and "n_edges" in out


def test_check_names_an_area_that_refuses_the_mesh_and_checks_the_others(capsys, tmp_path):
    # RayScene traces in float and refuses coordinates beyond 1e18; the other areas still run.
    far = shapekit.Mesh(CUBE_VERTICES * [1.0, 1.0, 1e300], CUBE_FACES)
    far.save(tmp_path / "far.ply")
    code, out, err = run(capsys, "check", tmp_path / "far.ply")
    assert code == 0, out + err
    assert out.startswith("ok") and "(topology, normals, adjacency, repair, structures;" in out
    assert "rays not run:" in out and "beyond +-1e18" in out


def test_check_reports_unreadable_files_with_exit_1(capsys, files):
    code, out, err = run(capsys, "check", "--only", "normals", files["broken"], files["cube"])
    assert code == 1 and "broken.off" in err and out.startswith("ok")


def test_repair_orients_an_inward_mesh_outward(capsys, tmp_path):
    inward = shapekit.Mesh(CUBE_VERTICES, [f[::-1] for f in CUBE_FACES])
    path, out = tmp_path / "inward.obj", tmp_path / "fixed.obj"
    inward.save(path)
    code, text, err = run(capsys, "repair", path, "-o", out, "--steps", "weld,orient,triangulate")
    assert code == 0, err
    fixed = shapekit.load(out)
    assert fixed.topology().signed_volume == pytest.approx(1.0) and fixed.is_triangle_mesh
    assert "orient:" in text and "triangulate:" in text


def test_repair_rejects_unknown_steps_and_bad_tolerance(capsys, files):
    assert run(capsys, "repair", files["cube"], "-o", "x.obj", "--steps", "polish")[2].count("unknown repair step")
    assert "--tolerance" in run(capsys, "repair", files["cube"], "-o", "x.obj", "--tolerance", "-1")[2]


def test_subdivide_matches_the_library(capsys, tmp_path, files):
    out = tmp_path / "smooth.obj"
    code, text, _ = run(capsys, "subdivide", files["cube"], "-o", out, "--levels", "2")
    assert code == 0 and "6 -> 96 faces" in text
    expected = shapekit.subdivide(shapekit.load(files["cube"]), "catmull-clark", 2)
    np.testing.assert_array_equal(shapekit.load(out).vertices, expected.vertices)


@pytest.mark.parametrize(
    "command, options, library",
    [
        ("decimate", ["--target", "200"], lambda m: shapekit.processing.decimate(m, 200, measure=False)[0]),
        ("remesh", ["--edge-length", "0.2"], lambda m: shapekit.processing.remesh_isotropic(m, 0.2, measure=False)[0]),
    ],
)
def test_decimate_and_remesh_match_the_library(capsys, tmp_path, command, options, library):
    ball, out = tmp_path / "ball.ply", tmp_path / "out.ply"
    icosphere(3).save(ball)
    code, text, err = run(capsys, command, ball, "-o", out, *options)
    assert code == 0, err
    expected = library(icosphere(3))
    result = shapekit.load(out)
    assert f"1280 -> {expected.n_faces} faces, Hausdorff" in text
    np.testing.assert_allclose(result.vertices, expected.vertices, atol=1e-6)  # PLY stores float32
    assert result.topology().is_closed and result.topology().genus == 0
    code, _, err = run(capsys, command, ball, "-o", out, options[0], "-1")
    assert code == 1 and "must be positive" in err


@pytest.mark.parametrize("suffix", [".obj", ".off"])
def test_remesh_of_a_closed_zero_volume_mesh_is_one_line_naming_the_file(tmp_path, suffix):
    # Two triangles back to back (closed, manifold, no volume) once made `remesh` exit 139 silently.
    pillow, out = tmp_path / f"pillow{suffix}", tmp_path / "out.obj"
    shapekit.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 1]]).save(pillow)
    done, _ = run_process("remesh", pillow, "-e", "0.1", "-o", out, "--no-progress")
    assert done.returncode == 1, (done.returncode, done.stderr)  # the documented "a file failed", not a signal
    (line,) = done.stderr.splitlines()
    assert line.startswith(f"shapekit remesh: {pillow}: isotropic remeshing: ") and "encloses no volume" in line
    assert "Traceback" not in done.stdout + done.stderr and not out.exists()


def test_boolean_union_matches_csg(capsys, tmp_path):
    a, b = icosphere(2), icosphere(2, center=(0.7, 0, 0))
    pa, pb, out = tmp_path / "a.ply", tmp_path / "b.ply", tmp_path / "u.ply"
    a.save(pa)
    b.save(pb)
    code, text, err = run(capsys, "boolean", "union", pa, pb, "-o", out)
    assert code == 0, err
    expected = csg.union(a, b).topology().signed_volume
    assert shapekit.load(out).topology().signed_volume == pytest.approx(expected, rel=1e-12)
    assert "genus 0" in text


def test_boolean_with_an_open_operand_is_a_clear_error(capsys, tmp_path):
    closed, open_ = tmp_path / "a.obj", tmp_path / "b.obj"
    icosphere(1).save(closed)
    ball = icosphere(1)
    shapekit.Mesh(ball.vertices, ball.faces[1:]).save(open_)
    code, _, err = run(capsys, "boolean", "difference", closed, open_, "-o", tmp_path / "d.obj")
    assert code == 1 and "operand b" in err and "closed" in err


def test_voxelize_writes_a_level_set_of_the_right_volume(capsys, tmp_path, files):
    out = tmp_path / "cube.vdb"
    code, text, err = run(capsys, "voxelize", files["cube"], "-o", out, "--voxel-size", "0.05", "--mesh")
    assert code == 0, err
    grid = volume.load(out)
    assert grid.enclosed_volume() == pytest.approx(1.0, rel=0.02)
    assert grid.active_voxel_count == volume.mesh_to_level_set(shapekit.load(files["cube"]), 0.05).active_voxel_count
    assert out.with_suffix(".obj").exists() and "active voxels" in text


def test_voxelize_an_open_mesh_fails_cleanly(capsys, tmp_path):
    grid_path = tmp_path / "sheet.obj"
    shapekit.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]).save(grid_path)
    code, _, err = run(capsys, "voxelize", grid_path)
    assert code == 1 and "closed mesh" in err


def test_render_writes_the_png_the_library_renders(capsys, tmp_path, files):
    imageio = pytest.importorskip("imageio.v3")
    out = tmp_path / "cube.png"
    code, _, err = run(capsys, "render", files["cube"], "-o", out, "--size", "80x60", "--shading", "flat")
    assert code == 0, err
    camera = shapekit.Camera.framing(CUBE_VERTICES, direction=(1, 0.8, 1.6), width=80, height=60)
    expected = shapekit.render(
        shapekit.load(files["cube"]),
        camera,
        shading="flat",
        color=(0.8, 0.8, 0.8),
        lights=shapekit.rendering.three_point_lights(camera),
        samples=2,
    )
    np.testing.assert_array_equal(imageio.imread(out)[..., :3], expected)


def test_render_folder_to_output_dir_and_bad_size(capsys, tmp_path, files):
    files["broken"].unlink()
    code, _, _ = run(capsys, "render", files["cube"].parent, "-d", tmp_path / "png", "--size", "32x32")
    assert code == 0 and sorted(p.name for p in (tmp_path / "png").iterdir()) == ["ball.png", "cube.png"]
    code, _, err = run(capsys, "render", files["cube"], "-o", tmp_path / "x.png", "--size", "big")
    assert code == 1 and "WIDTHxHEIGHT" in err


def test_python_dash_m_and_the_console_script(files):
    done = subprocess.run(
        [sys.executable, "-m", "shapekit", "info", "--json", str(files["cube"])],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)[0]["n_faces"] == 6
    script = shutil.which("shapekit", path=os.path.dirname(sys.executable))
    if script is None:
        pytest.skip("the console script is not installed beside this interpreter")
    done = subprocess.run([script, "info", str(files["broken"])], capture_output=True, text=True, check=False)
    assert done.returncode == 1 and "broken.off" in done.stderr and "Traceback" not in done.stderr


def test_batch_writes_one_parquet_row_per_file_and_resumes(capsys, tmp_path, files):
    pytest.importorskip("dask")
    pq = pytest.importorskip("pyarrow.parquet")
    out = tmp_path / "rows.parquet"
    code, text, _ = run(capsys, "batch", files["cube"].parent, "-o", out, "-j", "2")
    assert code == 1 and "3 processed (1 errors), 0 skipped" in text
    rows = {Path(r["path"]).name: r for r in pq.read_table(out).to_pylist()}
    assert rows["cube.off"]["n_edges"] == 12 and "vertex 7" in rows["broken.off"]["error"]
    code, text, _ = run(capsys, "batch", files["cube"].parent, "-o", out)
    assert code == 0 and "0 processed (0 errors), 3 skipped" in text
    assert "needs --output-dir" in run(capsys, "batch", files["cube"], "-o", out, "--operation", "thumbnail")[2]


# ------------------------------------------------------------------ convert refuses to lose files


def _snapshot(folder: Path) -> dict:
    return {p.relative_to(folder): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_convert_refuses_to_overwrite_an_input(capsys, tmp_path, files):
    before = _snapshot(tmp_path)
    # cube.off -> cube.stl would be new, but ball.stl -> ball.stl is the input itself
    code, _, err = run(capsys, "convert", tmp_path, "-d", tmp_path, "--to", "stl")
    assert code == cli.EXIT_REFUSED == 4
    assert (
        err.strip() == f"shapekit convert: refusing to write {files['ball']} to {files['ball']}: that is an "
        "input file; nothing was written"
    )
    assert _snapshot(tmp_path) == before
    code, _, err = run(capsys, "convert", files["cube"], "-o", files["cube"])
    assert code == 4 and len(err.strip().splitlines()) == 1 and "that is an input file" in err
    link = tmp_path / "alias.off"  # another name of the same file is the same input
    link.symlink_to(files["cube"])
    code, _, err = run(capsys, "convert", files["cube"], "-o", link)
    assert code == 4 and "that is an input file" in err
    link.unlink()
    assert _snapshot(tmp_path) == before


def test_convert_refuses_two_inputs_for_one_output(capsys, tmp_path):
    folder = tmp_path / "in"
    folder.mkdir()
    icosphere(1).save(folder / "part.obj")
    icosphere(2).save(folder / "part.ply")
    code, _, err = run(capsys, "convert", folder, "-d", tmp_path / "out", "--to", "off")
    assert code == 4
    assert err.strip() == (
        f"shapekit convert: refusing to write both {folder / 'part.obj'} and {folder / 'part.ply'} "
        f"to {tmp_path / 'out' / 'part.off'}; nothing was written (write them into different "
        "folders)"
    )
    assert not (tmp_path / "out").exists()
    # a file named twice is converted once, not refused
    code, _, err = run(
        capsys, "convert", folder / "part.obj", folder / "part.obj", "-d", tmp_path / "out", "--to", "off"
    )
    assert code == 0, err
    assert shapekit.load(tmp_path / "out" / "part.off").n_faces == icosphere(1).n_faces
    assert "4 refused" in cli.build_parser().format_help()


def test_render_writes_the_format_its_file_name_gives(capsys, tmp_path, files):
    Image = pytest.importorskip("PIL.Image")
    for name, format in (("x.jpg", "JPEG"), ("x.JPEG", "JPEG"), ("x.webp", "WEBP"), ("x.PNG", "PNG")):
        code, _, err = run(capsys, "render", files["cube"], "-o", tmp_path / name, "--size", "16x16")
        assert code == 0, err
        with Image.open(tmp_path / name) as written:
            assert written.format == format and written.size == (16, 16)
    for name in ("x.tiff", "x"):
        code, _, err = run(capsys, "render", files["cube"], "-o", tmp_path / name, "--size", "16x16")
        assert code == cli.EXIT_USAGE == 2
        assert "render writes .jpeg, .jpg, .png, .webp images" in err
    code, _, _ = run(capsys, "render", files["cube"], "-d", tmp_path / "thumbs", "--size", "24", "--format", "jpg")
    assert code == 0
    with Image.open(tmp_path / "thumbs" / "cube.jpg") as written:
        assert written.size == (24, 24)  # --size N is N x N


def test_outputs_with_one_stem_are_refused_before_anything_is_written(capsys, tmp_path):
    folder = tmp_path / "in"
    folder.mkdir()
    shapekit.save(icosphere(1), folder / "part.obj")
    shapekit.save(icosphere(1), folder / "part.ply")
    for command in (["render", "--size", "8"], ["voxelize", "--resolution", "8"]):
        code, _, err = run(capsys, command[0], folder, "-d", tmp_path / "out", *command[1:])
        assert code == cli.EXIT_REFUSED, (command, err)
        assert "refusing to write both" in err and "nothing was written" in err
        assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_warnings_are_one_line_naming_the_file(capsys, tmp_path):
    curve = tmp_path / "curve.obj"
    curve.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\ncurv 0 1 1 2\nf 1 2 3\n")
    code, _, err = run(capsys, "info", curve)
    assert code == 0
    assert err.strip() == f"shapekit info: {curve}: warning: ignored 1 'curv' line"
    assert "warning" not in run(capsys, "info", "--quiet", curve)[2]


def test_info_on_a_fifo_fails_at_once(tmp_path):
    fifo = tmp_path / "pipe.obj"
    os.mkfifo(fifo)
    done, _ = run_process("info", fifo, timeout=120)
    assert done.returncode == 1
    assert done.stderr.strip() == f"shapekit info: {fifo}: cannot read: it is a FIFO, not a regular file"


@pytest.mark.parametrize("operand", ["a", "b"])
def test_boolean_with_a_fifo_operand_fails_at_once_naming_it(tmp_path, operand):
    # Reading a FIFO once blocked `boolean` forever, whichever operand it was.
    fifo, ball = tmp_path / "pipe.obj", tmp_path / "ball.obj"
    os.mkfifo(fifo)
    icosphere(1).save(ball)
    a, b = (fifo, ball) if operand == "a" else (ball, fifo)
    done, seconds = run_process("boolean", "union", a, b, "-o", tmp_path / "u.obj", "--no-progress")
    assert done.returncode == 1, done.stderr
    assert done.stderr.strip() == f"shapekit boolean: {fifo}: cannot read: it is a FIFO, not a regular file"
    assert seconds < 10 and not (tmp_path / "u.obj").exists()


def test_boolean_of_stl_operands_as_in_the_readme(capsys, tmp_path):
    block = shapekit.primitives.box((2, 2, 1))
    drill = shapekit.primitives.cylinder(0.4, 3, 24)
    block.save(tmp_path / "block.stl")
    drill.save(tmp_path / "drill.stl")
    code, text, err = run(
        capsys, "boolean", "difference", tmp_path / "block.stl", tmp_path / "drill.stl", "-o", tmp_path / "part.stl"
    )
    assert code == 0, err
    part = shapekit.load(tmp_path / "part.stl")
    t = part.topology()
    assert t.is_closed and t.genus == 1 and "genus 1" in text
    welded = [shapekit.load(tmp_path / n) for n in ("block.stl", "drill.stl")]
    assert t.signed_volume == pytest.approx(csg.difference(*welded).topology().signed_volume, rel=1e-6)


def test_batch_on_a_fifo_records_an_error_row_at_once(tmp_path):
    pytest.importorskip("dask")
    pytest.importorskip("pyarrow")
    from shapekit import batch

    fifo = tmp_path / "pipe.obj"
    os.mkfifo(fifo)
    done, _ = run_process("batch", fifo, "-o", tmp_path / "rows.parquet", "--no-progress", timeout=300)
    assert done.returncode == 1, done.stderr
    (row,) = batch.read(tmp_path / "rows.parquet").to_pylist()
    assert row["error"] == f"MeshFormatError: {fifo}: cannot read: it is a FIFO, not a regular file"
