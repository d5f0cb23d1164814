"""Ray-traced rendering: primary rays through the pixel centres, Embree scenes with shadow rays and CSG
trees by ray casting."""

from __future__ import annotations

from typing import Any, Tuple

import numpy as np

from .. import _core
from ..rays import RayHits, _MeshEntry
from .camera import Camera, _vec3
from .helpers import _as_mesh, _base_colors, _face_means
from .lights import PointLight
from .rasterizer import RasterBuffers
from .shading import RenderResult, ShadeOptions, _shade, _shade_image


def primary_rays(camera: Camera) -> Tuple[np.ndarray, np.ndarray]:
    """(H*W, 3) origins on the near plane and directions to the far plane through every
    pixel centre (row-major), so that t in [0, 1] spans near..far."""
    rows, cols = np.mgrid[0 : camera.height, 0 : camera.width]
    x = (cols.ravel() + 0.5) / camera.width * 2.0 - 1.0
    y = 1.0 - (rows.ravel() + 0.5) / camera.height * 2.0
    inv = np.ascontiguousarray(np.linalg.inv(camera.clip_matrix))
    ones = np.ones_like(x)
    near = _core.render.world_to_clip(np.stack([x, y, -ones], 1), inv)  # NDC -> homogeneous world
    far = _core.render.world_to_clip(np.stack([x, y, ones], 1), inv)
    near = near[:, :3] / near[:, 3:]
    far = far[:, :3] / far[:, 3:]
    return np.ascontiguousarray(near), np.ascontiguousarray(far - near)


def _raytrace(
    scene: Any,
    mesh: Any,
    camera: Camera,
    shading: str,
    shade: ShadeOptions,
    color: Any,
    background: Any,
    dtype: Any,
    shadows: bool,
    quads: str = "triangles",
) -> RenderResult:
    """Ray-traced rendering through an Embree RayScene: one primary ray per pixel centre,
    shadow rays from every hit to every light, the rasterizer's shading (flat: the face's
    colour at its centroid; Gouraud: interpolated vertex colours, unshadowed; Phong:
    interpolated vertex normals lit per hit; over quad faces bilinearly with
    ``quads="bilinear"``). Quadrics use their gradient normal."""
    origins, directions = primary_rays(camera)
    hits = scene.intersect(origins, directions, np.zeros(len(origins)), np.ones(len(origins)))
    hit = hits.hit
    points = hits.point[hit]
    base = np.broadcast_to(_vec3(color, "color"), points.shape).copy()
    normal = hits.normal[hit].astype(np.float64)
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
    # Flat shading lights a face at its centroid, as the rasterizer does.
    shade_points = points.copy()
    gouraud_rgb = None
    for shape_id, entry in enumerate(scene._shapes):
        rows = np.flatnonzero(hits.mesh_id[hit] == shape_id)
        if not len(rows) or not isinstance(entry, _MeshEntry):
            continue
        m = entry.mesh if entry.mesh is not None else _as_mesh((entry.vertices, (entry.offsets, entry.indices)))
        wv = entry.world_vertices() if hasattr(entry, "world_vertices") else np.asarray(m.vertices)
        faces = hits.face_id[hit][rows]
        colors, base_v = _base_colors(m, np.asarray(m.vertices), color)
        if shading == "flat":
            wm = _as_mesh((wv, (entry.offsets, entry.indices)))
            normal[rows] = wm.face_normals()[faces]
            shade_points[rows] = _face_means(wv, entry.offsets, entry.indices)[faces]
            if colors is not None:
                base[rows] = _face_means(colors, entry.offsets, entry.indices)[faces]
        else:
            wm = _as_mesh((wv, (entry.offsets, entry.indices)))
            sub = _select_hits(hits, hit, rows)
            n = scene.interpolate(sub, {shape_id: wm.vertex_normals("area")}, quads)
            normal[rows] = n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
            base[rows] = scene.interpolate(sub, {shape_id: np.asarray(base_v, float)}, quads)
            if shading == "gouraud":
                if gouraud_rgb is None:
                    gouraud_rgb = np.full(points.shape, np.nan)
                lit = _shade(np.asarray(base_v, float), wm.vertex_normals("area"), wv, **shade)
                gouraud_rgb[rows] = scene.interpolate(sub, {shape_id: lit}, quads)
    visibility = None
    if shadows and len(points):
        # Offset along the normal on the side the ray came from: no self-shadowing acne.
        scale = float(np.abs(points).max(initial=1.0))
        facing = np.where(np.einsum("ij,ij->i", normal, directions[hit]) > 0, -1.0, 1.0)[:, None]
        start = points + (1e-6 * scale) * facing * normal
        visibility = []
        for light in shade["lights"]:
            if isinstance(light, PointLight):
                d = light.position - start
                blocked = scene.occluded(start, d, np.zeros(len(d)), np.full(len(d), 1.0 - 1e-9))
            else:
                d = np.ascontiguousarray(np.broadcast_to(-light.direction, start.shape))
                blocked = scene.occluded(start, d, np.zeros(len(d)), np.full(len(d), np.inf))
            visibility.append(~blocked)
    rgb = _shade(base, normal, shade_points if shading == "flat" else points, visibility=visibility, **shade)
    if gouraud_rgb is not None:
        have = ~np.isnan(gouraud_rgb[:, 0])
        rgb[have] = gouraud_rgb[have]
    return _ray_image(
        camera,
        hit,
        np.where(hit, hits.face_id, -1),
        points,
        normal,
        rgb,
        background,
        dtype,
        shade,
        shadows,
    )


def _ray_image(
    camera: Camera,
    hit: np.ndarray,
    face: np.ndarray,
    points: np.ndarray,
    normal: np.ndarray,
    rgb: np.ndarray,
    background: Any,
    dtype: Any,
    shade: ShadeOptions,
    shadows: bool,
) -> RenderResult:
    """The image (and buffers) of one ray per pixel: ``hit`` (H*W,) mask, per-hit points,
    normals and colours; background, clamping and rounding in C++ (the shader's Gouraud pass
    takes colours as they are)."""
    H, W = camera.height, camera.width
    face = face.astype(np.int32).reshape(H, W)
    colours = np.zeros((H * W, 3), dtype=np.float32)
    colours[hit] = rgb
    # Shading reads the face and attribute buffers only, so there is no depth buffer to pass.
    buffers = RasterBuffers(None, face, colours.reshape(H, W, 3), None, {})  # type: ignore[arg-type]
    image = _shade_image("gouraud", buffers, None, background, dtype, shade)
    depth = np.full(H * W, np.inf, dtype=np.float32)
    depth[hit] = camera.project(points)[:, 2]
    normal_buffer = np.zeros((H * W, 3), dtype=np.float32)
    normal_buffer[hit] = normal
    stats = {
        "rays": int(H * W),
        "hits": int(hit.sum()),
        "shadow_rays": int(len(points) * len(shade["lights"])) if shadows else 0,
    }
    return RenderResult(image, depth.reshape(H, W), face, normal_buffer.reshape(H, W, 3), stats)


def _raytrace_tree(
    tree: Any,
    camera: Camera,
    shade: ShadeOptions,
    color: Any,
    background: Any,
    dtype: Any,
    shadows: bool,
) -> RenderResult:
    """Ray casting of a CSG tree (the seeds' way of displaying CSG without polygons): primary
    rays combined by the tree's Booleans, flat shading with the hit leaf face's normal turned
    towards the ray (a subtracted leaf's surface bounds the result from its inside), shadow rays
    cast through the tree too."""
    origins, directions = primary_rays(camera)
    t, leaf, (face, placed) = tree._ray_cast(origins, directions)
    hit = np.isfinite(t) & (t <= 1.0)
    points = origins[hit] + t[hit, None] * directions[hit]
    normals = np.zeros((int(hit.sum()), 3))
    for k, mesh in enumerate(placed):
        rows = np.flatnonzero(leaf[hit] == k)
        if len(rows):
            normals[rows] = mesh.face_normals()[face[hit][rows]]
    facing = np.einsum("ij,ij->i", normals, directions[hit]) > 0
    normals[facing] *= -1.0
    visibility = None
    if shadows and len(points):
        scale = float(np.abs(points).max(initial=1.0))
        start = points + (1e-6 * scale) * normals  # off the surface, on the viewer's side
        visibility = []
        for light in shade["lights"]:
            d = (
                light.position - start
                if isinstance(light, PointLight)
                else np.broadcast_to(-light.direction, start.shape)
            )
            t_light, _ = tree.ray_cast(start, d)
            visibility.append(~(t_light < (1.0 - 1e-9 if isinstance(light, PointLight) else np.inf)))
    base = np.broadcast_to(_vec3(color, "color"), points.shape)
    rgb = _shade(base, normals, points, visibility=visibility, **shade)
    return _ray_image(camera, hit, np.where(hit, leaf, -1), points, normals, rgb, background, dtype, shade, shadows)


def _select_hits(hits: Any, hit: np.ndarray, rows: np.ndarray) -> Any:
    """The RayHits of the hit rays' subset ``rows``."""
    sel = np.flatnonzero(hit)[rows]
    return RayHits(
        t=hits.t[sel],
        mesh_id=hits.mesh_id[sel],
        face_id=hits.face_id[sel],
        triangle=hits.triangle[sel],
        u=hits.u[sel],
        v=hits.v[sel],
        normal=hits.normal[sel],
        origins=hits.origins[sel],
        directions=hits.directions[sel],
    )
