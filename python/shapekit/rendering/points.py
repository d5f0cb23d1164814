""":func:`render_points`: a point cloud as shaded square splats."""

from __future__ import annotations

from typing import Any, Iterable, Optional

import numpy as np

from .._args import whole_number
from .camera import Camera, _vec3
from .helpers import _check_vertices
from .lights import three_point_lights
from .material import Material, material_from
from .shading import _to_image


def render_points(
    points: Any,
    camera: Optional[Camera] = None,
    *,
    normals: Any = None,
    colors: Any = None,
    point_size: int = 2,
    material: Optional[Material] = None,
    color: Any = None,
    background: Any = (1.0, 1.0, 1.0),
    lights: Optional[Iterable[Any]] = None,
    ambient: Optional[float] = None,
    diffuse: Optional[float] = None,
) -> np.ndarray:
    """A point cloud as square splats: the (H, W, 3) uint8 image of (n, 3) ``points`` seen
    through ``camera`` (default: framed as :func:`render_mesh` frames a mesh).

    Each point covers ``point_size`` x ``point_size`` pixels around its projection and the
    nearest point wins each pixel (a depth test). With ``normals`` (n, 3) the splats are lit
    two-sided (Lambert, ``lights`` default :func:`three_point_lights` of the camera), otherwise
    shaded by depth (nearer is brighter); ``colors`` (n, 3) in [0, 1] or 0..255 replace
    ``color``. Points behind the eye or outside the depth range are not drawn. ``material``: a
    :class:`Material`, of which the splats use the colour, ambient and diffuse terms (default
    ``Material()``); the keywords ``color``, ``ambient`` and ``diffuse`` build one in its place,
    and passing them with ``material`` raises TypeError."""
    surface = material_from("render_points", material, color=color, ambient=ambient, diffuse=diffuse)
    color, ambient, diffuse = surface.color, surface.ambient, surface.diffuse
    pts = np.ascontiguousarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) == 0:
        raise ValueError(f"points must have shape (n, 3) with n >= 1, got {pts.shape}")
    _check_vertices(pts)
    size = whole_number(point_size, "point_size", 1, 64)
    camera = Camera.framing(pts) if camera is None else camera
    lights = three_point_lights(camera) if lights is None else list(lights)
    if colors is not None:
        base = np.asarray(colors, dtype=np.float64)[:, :3]
        base = base / 255.0 if base.max(initial=0.0) > 1.0 else base
    else:
        base = np.broadcast_to(_vec3(color, "color"), pts.shape)
    projected = camera.project(pts)
    depth = projected[:, 2]
    keep = np.isfinite(projected).all(axis=1) & (depth >= 0) & (depth <= 1)
    if normals is not None:
        n = np.asarray(normals, dtype=np.float64)
        n = n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        lit = np.full(len(pts), float(ambient))
        for light in lights:
            towards = light.to_light(pts)
            lit += diffuse * light.intensity * np.abs(np.einsum("ij,ij->i", n, towards))
        rgb = base * np.minimum(lit, 1.0)[:, None]
    else:
        near, far = depth[keep].min(initial=0.0), depth[keep].max(initial=1.0)
        rgb = base * (1.0 - 0.6 * ((depth - near) / max(far - near, 1e-300)))[:, None]
    image = np.empty((camera.height, camera.width, 3))
    image[:] = _vec3(background, "background")
    offsets = np.arange(size) - (size - 1) // 2
    dy, dx = (a.ravel() for a in np.meshgrid(offsets, offsets, indexing="ij"))
    which = np.repeat(np.flatnonzero(keep), size * size)
    col = np.floor(projected[which, 0]).astype(np.int64) + np.tile(dx, keep.sum())
    row = np.floor(projected[which, 1]).astype(np.int64) + np.tile(dy, keep.sum())
    inside = (col >= 0) & (col < camera.width) & (row >= 0) & (row < camera.height)
    which, pixel = which[inside], (row * camera.width + col)[inside]
    order = np.lexsort((depth[which], pixel))  # by pixel, nearest first
    first = np.ones(len(order), bool)
    first[1:] = pixel[order][1:] != pixel[order][:-1]
    winners = order[first]
    image.reshape(-1, 3)[pixel[winners]] = rgb[which[winners]]
    return _to_image(image, np.uint8)
