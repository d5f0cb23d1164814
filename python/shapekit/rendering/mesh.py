""":func:`render_mesh` (``shapekit.render``): camera and lights settled, the mesh rasterized, painted from
its BSP tree or ray traced, shaded, supersampled."""

from __future__ import annotations

import dataclasses
import warnings
from typing import TYPE_CHECKING, Any, Iterable, List, Literal, Optional, Tuple, TypedDict, Union, overload

import numpy as np
import numpy.typing as npt

from .._args import whole_number
from .._types import ArrayLike, QuadInterpolation, RenderAlgorithm, Shading, SpecularModel
from ..csg import Tree
from ..mesh import MeshLike
from ..polygons import bilinear_coordinates, bilinear_interpolate
from ..rays import RayScene
from .bsp import BSPTree
from .camera import Camera, _vec3
from .helpers import _as_mesh, _base_colors, _check_vertices, _face_means, fan_triangulate
from .lights import DirectionalLight, Light, PointLight, three_point_lights
from .material import Material, material_from
from .rasterizer import RasterBuffers, rasterize
from .raytrace import _raytrace, _raytrace_tree
from .shading import (
    SPECULAR_MODELS,
    RenderResult,
    ShadeOptions,
    _corner_normals_and_split,
    _shade,
    _shade_image,
    _to_image,
)

if TYPE_CHECKING:
    from typing_extensions import Unpack

ALGORITHMS: Tuple[RenderAlgorithm, ...] = ("zbuffer", "abuffer", "scanline", "painter", "bsp", "warnock", "raytrace")
SHADINGS: Tuple[Shading, ...] = ("flat", "gouraud", "phong")
QUAD_INTERPOLATIONS: Tuple[QuadInterpolation, ...] = ("triangles", "bilinear")

Renderable = Union[MeshLike, RayScene, Tree]
"""What :func:`render_mesh` draws: anything :func:`shapekit.as_mesh` takes, a RayScene or a CSG tree."""


class RenderOptions(TypedDict, total=False):
    """The keyword arguments of :func:`render_mesh` other than ``return_buffers``, with their
    types (``tests/test_types.py`` checks that they are the function's)."""

    shading: Optional[Shading]
    algorithm: RenderAlgorithm
    lights: Optional[Iterable[Light]]
    material: Optional[Material]
    color: Optional[ArrayLike]
    ambient: Optional[float]
    diffuse: Optional[float]
    specular: Optional[float]
    shininess: Optional[float]
    specular_model: Optional[SpecularModel]
    background: ArrayLike
    cull_backfaces: bool
    dtype: npt.DTypeLike
    opacity: Optional[ArrayLike]
    bsp: Optional[BSPTree]
    shadows: bool
    samples: int
    feature_angle: Optional[float]
    quads: QuadInterpolation


def _opacity(opacity: Any, n_faces: int, n_vertices: int) -> Tuple[bool, np.ndarray]:
    """(per face?, values) of an opacity given as a number, one value per face (n_faces,) or one
    per vertex (n_vertices,; interpolated across faces). A length equal to both is per face."""
    a = np.asarray(opacity, dtype=np.float64)
    if a.ndim == 0:
        a = np.full(n_faces, float(a))
    if a.shape not in ((n_faces,), (n_vertices,)):
        raise ValueError(
            f"opacity must be a number, one value per face ({n_faces}) or per vertex ({n_vertices}), "
            f"got shape {a.shape}"
        )
    bad = np.flatnonzero(~((a >= 0) & (a <= 1)))
    if bad.size:
        raise ValueError(f"opacity {int(bad[0])} is {a[bad[0]]}, not in [0, 1]")
    return len(a) == n_faces, a


# The two overloads type the result by return_buffers; the signature itself is the function's.
@overload
def render_mesh(
    mesh: Renderable,
    camera: Optional[Camera] = None,
    *,
    return_buffers: Literal[False] = False,
    **options: Unpack[RenderOptions],
) -> np.ndarray: ...


@overload
def render_mesh(
    mesh: Renderable,
    camera: Optional[Camera] = None,
    *,
    return_buffers: Literal[True],
    **options: Unpack[RenderOptions],
) -> RenderResult: ...


def render_mesh(
    mesh: Renderable,
    camera: Optional[Camera] = None,
    *,
    shading: Optional[Shading] = None,
    algorithm: RenderAlgorithm = "zbuffer",
    lights: Optional[Iterable[Light]] = None,
    material: Optional[Material] = None,
    color: Optional[ArrayLike] = None,
    ambient: Optional[float] = None,
    diffuse: Optional[float] = None,
    specular: Optional[float] = None,
    shininess: Optional[float] = None,
    specular_model: Optional[SpecularModel] = None,
    background: ArrayLike = (1.0, 1.0, 1.0),
    cull_backfaces: bool = True,
    dtype: npt.DTypeLike = np.uint8,
    return_buffers: bool = False,
    opacity: Optional[ArrayLike] = None,
    bsp: Optional[BSPTree] = None,
    shadows: bool = True,
    samples: int = 1,
    feature_angle: Optional[float] = 30.0,
    quads: QuadInterpolation = "triangles",
) -> Union[np.ndarray, RenderResult]:
    """Render a :class:`shapekit.Mesh` (a ``(vertices, faces)`` pair, or for ray tracing a
    :class:`shapekit.RayScene`) through ``camera``.

    ``camera=None`` frames a mesh (:meth:`Camera.framing`: its bounding sphere seen from the
    upper front right, 256 x 256 pixels) and, unless ``lights`` are given, lights it with
    :func:`three_point_lights`; a RayScene or CSG tree needs an explicit camera.
    ``shading``: ``"flat"`` (one colour per face from its Newell normal, lit at the face
    centroid), ``"gouraud"`` (lighting at the vertices, colours interpolated) or ``"phong"``
    (normals and positions interpolated, lit per pixel); the default ``None`` is ``"phong"``,
    or the smoothest the algorithm takes (``"gouraud"`` for the A-buffer, ``"flat"`` for a CSG
    tree). The rasterizers split Gouraud and Phong normals at edges sharper than
    ``feature_angle`` degrees (:func:`corner_normals`), so boxes and machined parts keep hard
    edges while curved surfaces shade smoothly; ``feature_angle=None``, the BSP painter (whose
    tree holds the mesh's own vertices) and the ray tracer use area-weighted vertex normals.
    ``quads``: ``"triangles"`` (default) interpolates Gouraud colours and Phong normals over a
    quad face's fan triangles; ``"bilinear"`` interpolates them bilinearly over the quad, as the
    course text shades quadrilaterals (:func:`shapekit.polygons.bilinear_coordinates` of the
    point seen: of each pixel for the rasterizers, of each hit for the ray tracer, of each
    fragment's colour and opacity in the A-buffer; the picture then does not depend on which
    corner a quad starts at).
    ``samples`` (1 .. 8) anti-aliases by supersampling: the image is rendered at ``samples``
    times the camera's width and height and each pixel is the mean of its samples x samples
    block (the depth, face-id and normal buffers of a RenderResult are those of the sample
    nearest the pixel's centre).
    A :class:`shapekit.csg.Tree` renders without meshing it (``algorithm="raytrace"``, flat
    shading): the rays' intervals are combined by the tree's Booleans (``Tree.ray_cast``), the
    face-id buffer then holds the index of the leaf hit.
    ``algorithm``: ``"zbuffer"`` (default), ``"scanline"``, ``"warnock"``, ``"painter"``
    (depth sort with the five tests and splitting), ``"bsp"`` (pass ``bsp=BSPTree(mesh)`` to
    build the tree once for many views), ``"abuffer"`` (returns (H, W, 4) RGBA: ``opacity``, a
    number, one value per face or one per vertex in [0, 1], blends transparent faces, 4x4 coverage masks
    anti-alias edges; background transparent; flat or Gouraud shading) or ``"raytrace"``
    (Embree primary rays through the pixel centres and, with ``shadows``, shadow rays to
    every light; spheres and quadrics of a RayScene render directly). All of them show the
    z-buffer's surfaces (see :func:`visibility_differences`).
    ``lights``: :class:`DirectionalLight` / :class:`PointLight` objects (default: with an
    explicit camera one directional light shining along the view direction, a headlight).
    ``material``: a :class:`Material` (default ``Material()``: light grey, ambient 0.15, diffuse
    0.85, no highlight); the keywords ``color``, ``ambient``, ``diffuse``, ``specular``,
    ``shininess``, ``specular_model`` and ``opacity`` build one in its place (those not given
    keep Material's defaults), and passing them with ``material`` raises TypeError. Its
    ``color`` is the base colour, replaced per vertex by ``mesh.attributes['vertex_colors']``
    when present (values above 1 are read as 0..255); ``ambient``, ``diffuse``, ``specular``,
    ``shininess`` are the Phong coefficients; ``specular_model`` picks the highlight:
    ``"blinn"`` (default, (N·H)^shininess with the half vector H = normalize(L + V)) or
    ``"phong"`` (the course text's Phong model, (R·V)^shininess with R = 2 (N·L) N - L, the
    light mirrored about the normal; for the same shininess its highlight is narrower, about
    Blinn's at 4x the exponent). Polygons are fan-triangulated, keeping their face id.

    Returns the (H, W, 3) uint8 image (float32 with ``dtype=float``; (H, W, 4) for the
    A-buffer), or a :class:`RenderResult` with the depth, face-id and normal buffers when
    ``return_buffers``. A RuntimeWarning says when nothing of the object lands in the image
    (it lies outside the camera's view) and when an explicitly empty ``lights`` leaves the
    surfaces lit by the ambient term alone (or black, with ``ambient=0``).
    """
    surface = material_from(
        "render",
        material,
        color=color,
        ambient=ambient,
        diffuse=diffuse,
        specular=specular,
        shininess=shininess,
        specular_model=specular_model,
        opacity=opacity,
    )
    samples = whole_number(samples, "samples", 1, 8)
    if quads not in QUAD_INTERPOLATIONS:
        raise ValueError(f"quads must be 'triangles' or 'bilinear', got {quads!r}")
    if shading is None:
        shading = "flat" if isinstance(mesh, Tree) else "gouraud" if algorithm == "abuffer" else "phong"
    if camera is None:
        if isinstance(mesh, (RayScene, Tree)):
            raise TypeError(f"render of a {type(mesh).__name__} needs a camera: camera=None frames meshes only")
        mesh = _as_mesh(mesh)
        if mesh.n_vertices == 0:
            raise ValueError("camera=None frames the mesh, but the mesh has no vertices")
        camera = Camera.framing(mesh.vertices)
        if lights is None:
            lights = three_point_lights(camera)
    if lights is not None:
        lights = list(lights)
        if not lights:
            warnings.warn(
                "render: lights=[] leaves only the ambient term"
                + (
                    " and ambient=0, so every surface renders black"
                    if surface.ambient == 0
                    else ", so surfaces render as a flat silhouette"
                )
                + "; omit lights for the default",
                RuntimeWarning,
                stacklevel=2,
            )
    if not isinstance(camera, Camera):
        raise TypeError(f"camera must be a shapekit.Camera, got {type(camera).__name__}")
    fine = (
        camera
        if samples == 1
        else dataclasses.replace(camera, width=camera.width * samples, height=camera.height * samples)
    )
    result = _render(
        mesh,
        fine,
        shading,
        algorithm,
        lights,
        surface,
        background,
        cull_backfaces,
        dtype if samples == 1 else np.float32,
        bsp,
        shadows,
        feature_angle,
        quads,
    )
    if samples > 1:
        result = _downsample(result, samples, dtype)
    if not (result.face_id >= 0).any():
        lo, hi = _extent(mesh)
        warnings.warn(
            f"render: nothing is in view of the camera (at {np.round(camera.position, 6).tolist()}, looking "
            f"at {np.round(camera.target, 6).tolist()}; the object spans {lo} .. {hi}); "
            "camera=None frames the object",
            RuntimeWarning,
            stacklevel=2,
        )
    return result if return_buffers else result.image


def _extent(mesh: Any) -> Tuple[Any, Any]:
    """The world-space box of what is rendered, for messages ('?' where it has none to give)."""
    v = getattr(mesh, "vertices", None)
    if v is None and isinstance(mesh, (tuple, list)) and len(mesh) == 2:
        v = mesh[0]
    v = np.asarray(v, dtype=float) if v is not None else np.zeros((0, 3))
    if v.ndim != 2 or len(v) == 0:
        return "?", "?"
    return np.round(v.min(0), 6).tolist(), np.round(v.max(0), 6).tolist()


def _downsample(result: RenderResult, samples: int, dtype: Any) -> RenderResult:
    """A render at samples x the resolution, box-filtered to the camera's (see render_mesh)."""
    h, w = result.face_id.shape[0] // samples, result.face_id.shape[1] // samples
    image = result.image.reshape(h, samples, w, samples, -1).mean(axis=(1, 3), dtype=np.float64)
    centre = samples // 2
    pick = (slice(centre, None, samples), slice(centre, None, samples))
    return RenderResult(
        _to_image(image, dtype),
        result.depth[pick].copy(),
        result.face_id[pick].copy(),
        result.normal[pick].copy(),
        result.stats,
    )


def _render(
    mesh: Any,
    camera: Camera,
    shading: str,
    algorithm: str,
    lights: Optional[List[Any]],
    material: Material,
    background: Any,
    cull_backfaces: bool,
    dtype: Any,
    bsp: Optional[BSPTree],
    shadows: bool,
    feature_angle: Optional[float],
    quads: str,
) -> RenderResult:
    """render_mesh for a camera and shading already settled, always with its buffers."""
    if shading not in SHADINGS:
        raise ValueError(f"shading must be 'flat', 'gouraud' or 'phong', got {shading!r}")
    if algorithm not in ALGORITHMS:
        raise ValueError(f"algorithm must be one of {', '.join(ALGORITHMS)}, got {algorithm!r}")
    if not isinstance(camera, Camera):
        raise TypeError(f"camera must be a shapekit.Camera, got {type(camera).__name__}")
    lights = [DirectionalLight(direction=camera.forward)] if lights is None else lights
    for light in lights:
        if not isinstance(light, (DirectionalLight, PointLight)):
            raise TypeError(f"lights must be DirectionalLight or PointLight objects, got {type(light).__name__}")
    eye = None if camera.orthographic else camera.position
    color, specular_model, opacity = material.color, material.specular_model, material.opacity
    if specular_model not in SPECULAR_MODELS:
        raise ValueError(
            f"specular_model must be 'blinn' (half vector) or 'phong' (reflection vector), got {specular_model!r}"
        )
    shade = ShadeOptions(
        lights=lights,
        ambient=material.ambient,
        diffuse=material.diffuse,
        specular=material.specular,
        shininess=material.shininess,
        eye=eye,
        forward=camera.forward,
        specular_model=specular_model,
    )
    if isinstance(mesh, RayScene):
        if algorithm != "raytrace":
            raise ValueError("a RayScene renders only with algorithm='raytrace'")
        return _raytrace(mesh, None, camera, shading, shade, color, background, dtype, shadows, quads)
    if isinstance(mesh, Tree):
        if algorithm != "raytrace" or shading != "flat":
            raise ValueError(
                "a CSG tree renders directly only with algorithm='raytrace' and shading='flat'; "
                "rasterize tree.evaluate() for the other algorithms"
            )
        return _raytrace_tree(mesh, camera, shade, color, background, dtype, shadows)
    mesh = _as_mesh(mesh)
    if algorithm == "raytrace":
        return _raytrace(RayScene(mesh), mesh, camera, shading, shade, color, background, dtype, shadows, quads)
    if algorithm == "abuffer" and shading == "phong":
        raise ValueError("the A-buffer shades fragments from vertex or face colours: use shading='flat' or 'gouraud'")
    v, off, idx = np.asarray(mesh.vertices, dtype=np.float64), mesh.face_offsets, mesh.face_indices
    _check_vertices(v)
    tris, tri_face = fan_triangulate(off, idx)
    mesh_tris, n_mesh_vertices = tris, len(v)
    n_faces = len(off) - 1
    face_normals = mesh.face_normals()
    colors, base_v = _base_colors(mesh, v, color)
    # Flat shading and its normal buffer come from the face-id buffer: no vertex attributes.
    attrs: Optional[np.ndarray] = None
    # Gouraud colours or Phong attributes at each face corner (CSR order), for bilinear quads.
    corner_attrs: Optional[np.ndarray] = None
    if shading != "flat":
        vertex_normals = mesh.vertex_normals("area")
        normals_at_corners: Optional[np.ndarray] = None  # None: the vertex normals at the corners
        mesh_points, mesh_base = v, base_v
        if feature_angle is not None and algorithm != "bsp":
            # Where normals split at creases, each triangle corner becomes its own vertex.
            normals, split = _corner_normals_and_split(mesh, feature_angle)
            if split:
                corner = _fan_corners(off, tris, tri_face).reshape(-1)
                v, base_v, vertex_normals = mesh_points[idx[corner]], mesh_base[idx[corner]], normals[corner]
                tris = np.arange(3 * len(tris), dtype=np.int32).reshape(-1, 3)
                normals_at_corners = normals
        if shading == "gouraud":
            attrs = _shade(base_v, vertex_normals, v, **shade)
        else:
            attrs = np.concatenate([vertex_normals, v, base_v], axis=1)
        if quads == "bilinear":
            if normals_at_corners is None:  # (no split: vertex_normals is still per vertex)
                normals_at_corners = vertex_normals[idx]
            points_at_corners, base_at_corners = mesh_points[idx], mesh_base[idx]
            corner_attrs = (
                _shade(base_at_corners, normals_at_corners, points_at_corners, **shade)
                if shading == "gouraud"
                else np.concatenate([normals_at_corners, points_at_corners, base_at_corners], axis=1)
            )

    if algorithm == "abuffer":
        # Fragments carry r, g, b, opacity: flat colours per face need their own corners.
        per_face, alpha = _opacity(opacity, n_faces, n_mesh_vertices)
        corner_v = v[tris].reshape(-1, 3)
        corner_tris = np.arange(3 * len(tris), dtype=np.int32).reshape(-1, 3)
        if attrs is None:
            centroid = _face_means(v, off, idx)
            base_f = _vec3(color, "color") if colors is None else _face_means(colors, off, idx)
            rgb = np.repeat(_shade(base_f, face_normals, centroid, **shade)[tri_face], 3, axis=0)
        else:
            rgb = attrs[tris].reshape(-1, 3)
        tri_alpha = np.repeat(alpha[tri_face], 3) if per_face else alpha[mesh_tris].reshape(-1)
        rgba = np.concatenate([rgb, tri_alpha[:, None]], axis=1)
        quad_rows = None
        if corner_attrs is not None:
            # Quad faces blend their four corners' colours bilinearly (the world point in attributes 4..6).
            rgba = np.concatenate([rgba, corner_v], axis=1)
            corner_alpha = alpha[np.repeat(np.arange(n_faces), np.diff(off))] if per_face else alpha[idx]
            corner_rgba = np.concatenate([corner_attrs, corner_alpha[:, None]], axis=1)
            quad_faces = np.flatnonzero(np.diff(off) == 4)
            face_quad = np.full(n_faces, -1, np.int32)
            face_quad[quad_faces] = np.arange(len(quad_faces))
            corners = off[quad_faces][:, None] + np.arange(4)
            quad_rows = (face_quad, mesh.vertices[idx[corners]], corner_rgba[corners])
        buffers = rasterize(
            camera,
            corner_v,
            corner_tris,
            tri_face,
            rgba,
            cull_backfaces=cull_backfaces,
            algorithm="abuffer",
            quads=quad_rows,
        )
        assert buffers.rgba is not None  # the A-buffer always returns its colours
        image = _to_image(buffers.rgba, dtype)
        drawn = buffers.face >= 0
        normal = np.zeros(buffers.face.shape + (3,), dtype=np.float32)
        normal[drawn] = face_normals[buffers.face[drawn]]
        return RenderResult(image, buffers.depth, buffers.face, normal, buffers.stats)

    if algorithm == "bsp":
        tree = BSPTree(mesh) if bsp is None else bsp
        if not isinstance(tree, BSPTree) or tree.vertices.shape != v.shape or len(tree.triangles) != len(tris):
            raise ValueError("bsp must be a BSPTree built from this mesh")
        buffers = tree.rasterize(camera, attrs, cull_backfaces=cull_backfaces)
    else:
        buffers = rasterize(camera, v, tris, tri_face, attrs, cull_backfaces=cull_backfaces, algorithm=algorithm)
    if corner_attrs is not None:
        _bilinear_quad_pixels(buffers, camera, mesh.vertices, off, idx, corner_attrs)

    face = buffers.face
    if shading == "flat":
        vertex_base = _vec3(color, "color") if colors is None else colors
        image = _shade_image("flat", buffers, (face_normals, v, off, idx, vertex_base), background, dtype, shade)
    else:
        image = _shade_image(shading, buffers, None, background, dtype, shade)
    drawn = face >= 0
    normal = np.zeros(face.shape + (3,), dtype=np.float32)
    if shading == "phong":
        n = buffers.attributes[drawn][:, 0:3].astype(np.float64)
        normal[drawn] = n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    else:
        normal[drawn] = face_normals[face[drawn]]
    return RenderResult(image, buffers.depth, face, normal, buffers.stats)


def _bilinear_quad_pixels(
    buffers: RasterBuffers,
    camera: Camera,
    vertices: np.ndarray,
    offsets: np.ndarray,
    indices: np.ndarray,
    corner_attrs: np.ndarray,
) -> None:
    """Replaces the attributes of pixels showing a quad face by the bilinear interpolation of
    its corner attributes (the triangles' barycentric ones differ across the diagonal)."""
    sizes = np.diff(offsets)
    shown = buffers.face >= 0
    rows, cols = np.nonzero(shown)
    faces = buffers.face[rows, cols]
    quad = sizes[faces] == 4
    rows, cols, faces = rows[quad], cols[quad], faces[quad]
    if not len(faces):
        return
    ndc = np.stack(
        [
            (cols + 0.5) / camera.width * 2 - 1,
            1 - (rows + 0.5) / camera.height * 2,
            buffers.depth[rows, cols].astype(np.float64),
            np.ones(len(rows)),
        ],
        axis=1,
    )
    world = ndc @ np.linalg.inv(camera.clip_matrix).T
    points = world[:, :3] / world[:, 3:]
    corners = offsets[faces][:, None] + np.arange(4)
    uv = bilinear_coordinates(vertices[indices[corners]], points)
    buffers.attributes[rows, cols] = bilinear_interpolate(corner_attrs[corners], uv)


def _fan_corners(offsets: np.ndarray, tris: np.ndarray, tri_face: np.ndarray) -> np.ndarray:
    """(m, 3) CSR corner indices of the fan triangles: triangle k of face f joins its corners 0,
    k + 1 and k + 2."""
    offsets = np.asarray(offsets, dtype=np.int64)
    first_tri = np.concatenate([[0], np.cumsum(np.diff(offsets) - 2)])[:-1]
    k = np.arange(len(tris)) - first_tri[tri_face]
    start = offsets[tri_face]
    return np.stack([start, start + k + 1, start + k + 2], axis=1)


# The package exports render_mesh as shapekit.render, the name the textbook API uses.
render = render_mesh
