"""The interactive WebGL viewer: the geometry a page carries against the mesh it came from, the
page's script run in Node against a recording WebGL stand-in, its shaders through the GLSL
reference compiler, and pages that load nothing from elsewhere."""

import base64
import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import shapekit
from shapekit import PointCloud, primitives, viewer
from shapekit._faces import fan_triangles
from shapekit.rendering import corner_normals

RUN_PAGE = Path(__file__).parent / "viewer" / "run_page.js"


def run_page(page: str, tmp_path: Path) -> dict:
    node = shutil.which("node")
    if node is None:
        pytest.skip("Node.js is not installed")
    path = tmp_path / "page.html"
    path.write_text(page)
    done = subprocess.run([node, str(RUN_PAGE), str(path)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def corner_triangles_in_world(mesh):
    """(t, 3, 3) the corners of the mesh's fanned triangles, as points, in face order."""
    tris, _ = fan_triangles(mesh.face_offsets, mesh.face_indices)
    return np.asarray(mesh.vertices)[tris]


@pytest.mark.parametrize(
    "make",
    [
        lambda: primitives.box(),
        lambda: primitives.icosphere(3, 2.0, (10, -5, 3)),
        lambda: primitives.torus(1.0, 0.3, resolution=24),
    ],
)
def test_the_page_carries_the_fanned_triangles_and_the_split_normals(make):
    mesh = make()
    item = viewer.decode(shapekit.view(mesh).html)["items"][0]
    drawn = item["positions"][item["triangles"]]
    size = np.max(mesh.vertices.max(axis=0) - mesh.vertices.min(axis=0))
    np.testing.assert_allclose(drawn, corner_triangles_in_world(mesh), atol=2e-7 * size)  # float32 positions
    tris, _ = fan_triangles(mesh.face_offsets, np.arange(len(mesh.face_indices)))
    np.testing.assert_allclose(item["normals"][item["triangles"]], corner_normals(mesh)[tris], atol=0.5 / 127 + 1e-9)


def test_a_box_is_split_at_its_edges_and_a_sphere_is_not():
    box = viewer.decode(shapekit.view(primitives.box()).html)["items"][0]
    assert len(box["positions"]) == 24 and len(box["triangles"]) == 12  # three normals at each of 8 corners
    smooth = viewer.decode(shapekit.view(primitives.box(), feature_angle=180).html)["items"][0]
    assert len(smooth["positions"]) == 8
    ball = primitives.icosphere(3)
    assert len(viewer.decode(shapekit.view(ball).html)["items"][0]["positions"]) == ball.n_vertices


def test_point_clouds_keep_their_colours_and_normals():
    rng = np.random.default_rng(3)
    points = rng.normal(size=(500, 3))
    normals = points / np.linalg.norm(points, axis=1, keepdims=True)
    colors = rng.integers(0, 256, size=(500, 3), dtype=np.uint8)
    item = viewer.decode(shapekit.view(PointCloud(points, normals, colors)).html)["items"][0]
    assert item["kind"] == "points"
    np.testing.assert_allclose(item["positions"], points, atol=1e-6 * np.ptp(points))
    np.testing.assert_allclose(item["normals"], normals, atol=0.5 / 127 + 1e-9)
    np.testing.assert_array_equal(item["colors"], colors)


def test_the_script_draws_every_item_and_frames_the_scene(tmp_path):
    box, ball = primitives.box(), primitives.icosphere(3, 0.5, (1.0, 0, 0))
    cloud = np.random.default_rng(0).uniform(-0.5, 0.5, size=(300, 3)) + [0, 1.5, 0]
    cloud[:2] = [[-0.5, 1.0, -0.5], [0.5, 2.0, 0.5]]  # the scene spans y in [-0.5, 2]
    page = shapekit.view(box, ball, cloud).html
    run = run_page(page, tmp_path)
    assert [(d["mode"], d["count"]) for d in run["draws"][:3]] == [
        ("triangles", 36),
        ("triangles", 3 * ball.n_faces),
        ("points", 300),
    ]
    assert [e["draws"] for e in run["events"]] == [3, 6, 9, 12, 15]  # one frame per turn, pan, zoom, reset
    assert run["extents"] == "extents 2 x 2.5 x 1"
    # Every vertex of the first frame lies inside the clip volume: the default camera frames it.
    first = run["draws"][0]
    view, projection = (np.array(first[k]).reshape(4, 4).T for k in ("view", "projection"))  # column-major
    payload = json.loads(re.search(r'id="shapekit-data">(.*?)</script>', page).group(1))
    for entry in payload["items"]:
        local = np.frombuffer(base64.b64decode(entry["positions"]), "<f4").reshape(-1, 3).astype(float)
        clip = (projection @ view @ np.c_[local, np.ones(len(local))].T).T
        ndc = clip[:, :3] / clip[:, 3:]
        assert np.all(clip[:, 3] > 0) and np.all(np.abs(ndc) < 1)
    frames = {e["name"]: run["draws"][e["draws"] - 1]["view"] for e in run["events"]}
    assert (
        frames["turn"] != frames["first frame"] and frames["pan"] != frames["turn"] and frames["zoom"] != frames["pan"]
    )
    assert frames["reset"] == frames["first frame"]


def test_the_shaders_compile_under_the_glsl_reference_compiler(tmp_path):
    validator = shutil.which("glslangValidator")
    if validator is None:
        pytest.skip("glslangValidator (Debian glslang-tools) is not installed")
    run = run_page(
        shapekit.view(primitives.box(), np.zeros((4, 3)) + [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]).html, tmp_path
    )
    assert sorted(s["type"] for s in run["shaders"]) == ["frag", "frag", "vert", "vert"]
    for i, shader in enumerate(run["shaders"]):
        path = tmp_path / f"shader{i}.{shader['type']}"
        path.write_text(shader["source"])
        done = subprocess.run([validator, str(path)], capture_output=True, text=True)
        assert done.returncode == 0, done.stdout + done.stderr


def test_the_page_is_self_contained_and_saves_whole(tmp_path):
    v = shapekit.view(primitives.icosphere(2), title="a </script> in the title")
    assert not re.search(r"""(src|href)\s*=|@import|url\(|https?:|fetch\(|XMLHttpRequest|import\(""", v.html)
    assert v.html.count("</script>") == 2  # the data and the script; the title's is escaped
    v.save(tmp_path / "ball.html")
    assert (tmp_path / "ball.html").read_text() == v.html
    frame = v._repr_html_()
    assert frame.startswith("<div><iframe srcdoc=") and "<script" not in frame  # escaped into the attribute


def test_volumes_are_drawn_as_their_surface():
    level_set = shapekit.volume.sphere(1.0, voxel_size=0.1)
    surface = level_set.to_mesh()
    item = viewer.decode(shapekit.view(level_set).html)["items"][0]
    np.testing.assert_allclose(item["positions"][item["triangles"]], corner_triangles_in_world(surface), atol=1e-6)


def test_what_cannot_be_drawn_is_named():
    with pytest.raises(ValueError, match="nothing to draw"):
        shapekit.view()
    with pytest.raises(ValueError, match="item 0 is a mesh without faces"):
        shapekit.view(shapekit.Mesh(np.zeros((3, 3)), np.zeros((0, 3), dtype=int)))
    with pytest.raises(TypeError, match=r"item 1 \(str\) is not a mesh, point cloud or volume"):
        shapekit.view(primitives.box(), "box.ply")
    with pytest.raises(ValueError, match="2 colours for 1 items"):
        shapekit.view(primitives.box(), colors=[(1, 0, 0), (0, 1, 0)])
    with pytest.raises(ValueError, match="colour of item 0 must be 3 numbers in"):
        shapekit.view(primitives.box(), colors=[(255, 0, 0)])
    with pytest.raises(ValueError, match="width must be an int"):
        shapekit.view(primitives.box(), width=10)


def test_show_interactive_displays_the_viewer_panel(monkeypatch):
    IPython = pytest.importorskip("IPython")
    import IPython.display as display_module

    shown = []
    monkeypatch.setattr(IPython, "get_ipython", lambda: object())
    monkeypatch.setattr(display_module, "display", lambda obj: shown.append(obj))
    ball = primitives.icosphere(2)
    out = shapekit.show(ball, interactive=True)
    assert shown == [out] and out.data == shapekit.view(ball)._repr_html_()
    monkeypatch.setattr(IPython, "get_ipython", lambda: None)
    with pytest.raises(RuntimeError, match=r"Viewer\.save"):
        shapekit.show(ball, interactive=True)
