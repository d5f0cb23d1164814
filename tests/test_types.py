"""The type annotations agree with what the functions do: each Literal of shapekit._types lists
exactly the string values its function accepts (every listed value works, a value outside is a
ValueError naming the argument), and the facade's return annotations name the returned types."""

import typing

import numpy as np
import pytest

import shapekit
from shapekit import _types, io, pointcloud, primitives, processing, raster, rendering, subdivision


def _values(alias):
    return typing.get_args(alias)


def test_literals_match_the_tuples_the_functions_check():
    assert _values(_types.SubdivisionScheme) == subdivision.SCHEMES
    assert _values(_types.RenderAlgorithm) == rendering.ALGORITHMS
    assert _values(_types.Shading) == rendering.SHADINGS
    assert _values(_types.DecimationMethod) == processing.decimation._METHODS
    assert _values(_types.MeshFormat) == io.FORMATS
    assert _values(_types.SpecularModel) == rendering.SPECULAR_MODELS
    assert _values(_types.QuadInterpolation) == rendering.QUAD_INTERPOLATIONS
    assert _values(_types.HiddenLines) == rendering.HIDDEN_LINES
    assert _values(_types.VolumeRenderMode) == rendering.VOLUME_RENDER_MODES


@pytest.fixture(scope="module")
def ball():
    return primitives.icosphere(1)


def test_every_listed_option_is_accepted_and_others_are_refused(ball):
    for weighting in _values(_types.NormalWeighting):
        assert ball.vertex_normals(weighting).shape == (ball.n_vertices, 3)
    with pytest.raises(ValueError, match="weighting"):
        ball.vertex_normals("cosine")
    for scheme in _values(_types.SubdivisionScheme):
        assert shapekit.subdivide(ball, scheme, 1).n_faces > ball.n_faces, scheme
    with pytest.raises(ValueError, match="scheme"):
        shapekit.subdivide(ball, "catmull_clark", 1)
    for on_nonmanifold in _values(_types.OnNonManifold):
        assert shapekit.Mesh(ball.vertices, ball.faces, on_nonmanifold=on_nonmanifold).n_faces == ball.n_faces
    with pytest.raises(ValueError, match="on_nonmanifold"):
        shapekit.Mesh(ball.vertices, ball.faces, on_nonmanifold="drop")
    for weights in _values(_types.SmoothingWeights):
        assert processing.smooth_taubin(ball, 2, weights=weights, measure=False)[0].n_faces == ball.n_faces
    with pytest.raises(ValueError, match="weights"):
        processing.smooth_taubin(ball, 2, weights="mean", measure=False)


def test_render_options(ball):
    camera = shapekit.Camera(position=(0, 0, 4), target=(0, 0, 0), width=24, height=24)
    for shading in _values(_types.Shading):
        assert shapekit.render(ball, camera, shading=shading).shape == (24, 24, 3)
    with pytest.raises(ValueError, match="shading"):
        shapekit.render(ball, camera, shading="toon")
    with pytest.raises(ValueError, match="algorithm"):
        shapekit.render(ball, camera, algorithm="z-buffer")
    for model in _values(_types.SpecularModel):
        assert shapekit.render(ball, camera, shading="phong", specular=0.5, specular_model=model).shape == (24, 24, 3)
    with pytest.raises(ValueError, match="specular_model"):
        shapekit.render(ball, camera, specular_model="ward")
    quads = primitives.box()
    for interpolation in _values(_types.QuadInterpolation):
        assert shapekit.render(quads, camera, shading="gouraud", quads=interpolation).shape == (24, 24, 3)
    with pytest.raises(ValueError, match="quads"):
        shapekit.render(quads, camera, quads="split")
    for hidden in _values(_types.HiddenLines):
        assert rendering.wireframe(quads, camera, hidden=hidden).shape == (24, 24, 3)
    with pytest.raises(ValueError, match="hidden"):
        rendering.wireframe(quads, camera, hidden="dotted")


def test_point_cloud_and_raster_options(ball):
    cloud = shapekit.PointCloud(pointcloud.sample_mesh(ball, 400, seed=1).points)
    for method in _values(_types.NormalEstimation):
        assert cloud.estimate_normals(k=12, method=method).normals.shape == (400, 3)
    with pytest.raises(ValueError, match="method"):
        cloud.estimate_normals(k=12, method="svd")
    for algorithm in _values(_types.LineAlgorithm):
        assert raster.line_pixels((0, 0), (5, 2), algorithm=algorithm).shape == (6, 2)
    with pytest.raises(ValueError, match="algorithm"):
        raster.line_pixels((0, 0), (5, 2), algorithm="wu")
    for method in _values(_types.FillMethod):
        image = np.zeros((8, 8), np.uint8)
        assert raster.flood_fill(image, (3, 3), 1, method=method) == 64
    with pytest.raises(ValueError, match="method"):
        raster.flood_fill(np.zeros((8, 8), np.uint8), (3, 3), 1, method="recursive")
    assert set(_values(_types.Reconstruction)) == {"poisson", "advancing_front", "level_set"}
    with pytest.raises(ValueError, match="method"):
        pointcloud.reconstruct(cloud.estimate_normals(k=12).orient_normals(k=12), method="ball_pivoting")


def test_return_annotations_name_the_returned_types(ball, tmp_path):
    hints = typing.get_type_hints(shapekit.load)
    assert hints["return"] is shapekit.Mesh
    ball.save(tmp_path / "ball.ply")
    assert type(shapekit.load(tmp_path / "ball.ply")) is hints["return"]
    assert typing.get_type_hints(shapekit.Mesh.topology)["return"] is shapekit.Topology
    assert typing.get_type_hints(shapekit.subdivide)["return"] is shapekit.Mesh
    assert typing.get_type_hints(shapekit.Mesh.subdivide)["return"] is shapekit.Mesh


@pytest.mark.parametrize(
    ("function", "options", "flag"),
    [
        (rendering.render_mesh, rendering.RenderOptions, "return_buffers"),
        (rendering.render_volume, rendering.VolumeRenderOptions, "return_buffers"),
        (rendering.wireframe, rendering.WireframeOptions, "return_visibility"),
    ],
)
def test_options_typed_dicts_are_the_functions_keywords(function, options, flag):
    """A renderer's overloads type its result by one flag and take every other keyword from a
    TypedDict: it must list the function's keyword arguments (but the flag) with their types."""
    import inspect

    hints = typing.get_type_hints(function)
    keywords = [n for n, p in inspect.signature(function).parameters.items() if p.kind is p.KEYWORD_ONLY and n != flag]
    assert list(typing.get_type_hints(options)) == keywords
    assert typing.get_type_hints(options) == {name: hints[name] for name in keywords}


def test_render_results_are_the_types_their_overloads_name(ball):
    camera = shapekit.Camera(position=(0, 0, 4), target=(0, 0, 0), width=8, height=8)
    assert type(shapekit.render(ball, camera)) is np.ndarray
    assert type(shapekit.render(ball, camera, return_buffers=True)) is rendering.RenderResult
    assert type(rendering.wireframe(ball, camera)) is np.ndarray
    image, visible = rendering.wireframe(ball, camera, return_visibility=True)
    assert image.shape == (8, 8, 3) and visible.ndim == 1


def test_checked_in_stubs_match_the_compiled_modules(tmp_path):
    """The .pyi files of _core and _cgal are what packaging/generate_stubs.py writes for the
    installed build: a binding changed without `make stubs` fails here, naming the stale file."""
    pytest.importorskip("pybind11_stubgen")
    import importlib.util
    from pathlib import Path

    source = Path(__file__).resolve().parents[1] / "python"
    spec = importlib.util.spec_from_file_location("generate_stubs", source.parent / "packaging/generate_stubs.py")
    generator = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(generator)
    fresh = generator.generate(tmp_path)
    assert fresh, "no stubs generated"
    stale = [str(p) for p in fresh if (source / p).read_text() != (tmp_path / p).read_text()]
    assert not stale, f"stubs differ from the compiled modules (run `make build stubs`): {stale}"
    checked_in = sorted(
        p.relative_to(source) for p in (source / "shapekit").glob("*.pyi") if p.stem in ("_core", "_cgal")
    ) + sorted(
        p.relative_to(source) for name in ("_core", "_cgal") for p in (source / "shapekit" / name).rglob("*.pyi")
    )
    assert sorted(checked_in) == sorted(fresh)
