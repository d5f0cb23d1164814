""":func:`render_volume`: a volume drawn without meshing it, a level set's surface or densities by
emission and absorption."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Iterable, Literal, Optional, TypedDict, Union, overload

import numpy as np

from .._types import ArrayLike, VolumeRenderMode
from ..volume import Volume
from .camera import Camera, _vec3
from .lights import Light, three_point_lights
from .material import Material, material_from
from .raytrace import primary_rays
from .shading import RenderResult, _shade, _to_image

if TYPE_CHECKING:
    from typing_extensions import Unpack

VOLUME_RENDER_MODES = ("surface", "emission")


class VolumeRenderOptions(TypedDict, total=False):
    """The keyword arguments of :func:`render_volume` other than ``return_buffers``, with their types."""

    mode: Optional[VolumeRenderMode]
    material: Optional[Material]
    color: Optional[ArrayLike]
    background: ArrayLike
    lights: Optional[Iterable[Light]]
    ambient: Optional[float]
    diffuse: Optional[float]
    absorption: float
    step: Optional[float]


# The overloads type the result by return_buffers; the signature itself is the function's.
@overload
def render_volume(
    volume: Volume,
    camera: Optional[Camera] = None,
    *,
    return_buffers: Literal[False] = False,
    **options: Unpack[VolumeRenderOptions],
) -> np.ndarray: ...


@overload
def render_volume(
    volume: Volume,
    camera: Optional[Camera] = None,
    *,
    return_buffers: Literal[True],
    **options: Unpack[VolumeRenderOptions],
) -> RenderResult: ...


def render_volume(
    volume: Volume,
    camera: Optional[Camera] = None,
    *,
    mode: Optional[VolumeRenderMode] = None,
    material: Optional[Material] = None,
    color: Optional[ArrayLike] = None,
    background: ArrayLike = (1.0, 1.0, 1.0),
    lights: Optional[Iterable[Light]] = None,
    ambient: Optional[float] = None,
    diffuse: Optional[float] = None,
    absorption: float = 1.0,
    step: Optional[float] = None,
    return_buffers: bool = False,
) -> Union[np.ndarray, RenderResult]:
    """Ray marching a :class:`shapekit.volume.Volume` directly, without meshing it: the (H, W, 3)
    uint8 image through ``camera`` (default: framed on the volume's active voxels, three-point
    lights).

    ``mode="surface"`` (the default for level sets): one primary ray per pixel centre to the
    first zero crossing of the signed distance (OpenVDB's level-set ray intersector), shaded
    with the field's gradient normal by the Phong model's ambient and diffuse terms.
    ``mode="emission"`` (the default for other float grids, read as densities >= 0): each ray
    accumulates emission and absorption front to back in steps of ``step`` world units
    (default half a voxel) through the active box: a step of density rho passes the fraction
    exp(-absorption * rho * step) of the light behind it and adds ``color`` times the rest.
    With ``return_buffers`` a RenderResult: depth is the NDC depth of the surface hit (inf
    where a ray misses; the entry into the box for emission), face_id 0 where a ray hit the
    surface or met density, the normal buffer the surface normal (zero for emission).
    ``material``: a :class:`Material`, of which the surface mode uses the colour, ambient and
    diffuse terms and the emission mode the colour (default ``Material()``); the keywords
    ``color``, ``ambient`` and ``diffuse`` build one in its place, and passing them with
    ``material`` raises TypeError."""
    surface = material_from("render_volume", material, color=color, ambient=ambient, diffuse=diffuse)
    color, ambient, diffuse = surface.color, surface.ambient, surface.diffuse
    if not isinstance(volume, Volume):
        raise TypeError(f"render_volume takes a shapekit.volume.Volume, got {type(volume).__name__}")
    box = volume.world_bbox
    if box is None:
        raise ValueError("render_volume: the volume has no active voxels")
    mode = mode or ("surface" if volume.grid_class == "level_set" else "emission")
    if mode not in VOLUME_RENDER_MODES:
        raise ValueError(f"mode must be 'surface' or 'emission', got {mode!r}")
    if mode == "surface" and volume.grid_class != "level_set":
        raise ValueError("mode='surface' needs a level set (grid_class 'level_set'); use mode='emission' for densities")
    if camera is None:
        corners = np.array([[box[i, 0], box[j, 1], box[k, 2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)])
        camera = Camera.framing(corners)
    lights = three_point_lights(camera) if lights is None else list(lights)
    origins, directions = primary_rays(camera)
    h, w = camera.height, camera.width
    bg = _vec3(background, "background")
    depth = np.full(h * w, np.inf, dtype=np.float32)
    face = np.full(h * w, -1, dtype=np.int32)
    normal = np.zeros((h * w, 3), dtype=np.float32)
    if mode == "surface":
        hits = volume.intersect_rays(origins, directions)
        hit = np.isfinite(hits.t)
        image = np.broadcast_to(bg, (h * w, 3)).copy()
        if hit.any():
            n = hits.normal[hit]
            facing = np.where(np.einsum("ij,ij->i", n, directions[hit]) > 0, -1.0, 1.0)[:, None]
            base = np.broadcast_to(_vec3(color, "color"), n.shape)
            eye = None if camera.orthographic else camera.position
            image[hit] = _shade(
                base, n * facing, hits.point[hit], eye, camera.forward, lights, ambient, diffuse, 0.0, 1.0
            )
            depth[hit] = camera.project(hits.point[hit])[:, 2]
            face[hit], normal[hit] = 0, n
    else:
        if volume.dtype != "float":
            raise ValueError(f"mode='emission' reads float densities, the volume holds {volume.dtype}")
        ds = volume.voxel_size / 2 if step is None else float(step)
        if not (ds > 0 and math.isfinite(ds)) or not (absorption >= 0 and math.isfinite(absorption)):
            raise ValueError(f"step must be positive and absorption >= 0, got step={ds}, absorption={absorption}")
        unit = directions / np.linalg.norm(directions, axis=1, keepdims=True)
        with np.errstate(divide="ignore", invalid="ignore"):
            t0 = (box[0] - origins) / unit
            t1 = (box[1] - origins) / unit
        enter = np.nanmax(np.minimum(t0, t1), axis=1).clip(min=0)
        leave = np.nanmin(np.maximum(t0, t1), axis=1)
        through = np.flatnonzero(leave > enter)
        radiance = np.zeros((len(through), 3))
        transmitted = np.ones(len(through))
        steps = int(np.ceil((leave[through] - enter[through]).max(initial=0.0) / ds))
        if steps > 100_000:
            raise ValueError(f"render_volume: {steps} steps per ray at step={ds}; raise step")
        met = np.zeros(len(through), bool)
        for k in range(steps):  # one vectorised step of every ray at a time
            t = enter[through] + (k + 0.5) * ds
            active = t < leave[through]
            if not active.any():
                break
            rho = np.zeros(len(through))
            rho[active] = np.maximum(
                volume.sample(origins[through[active]] + t[active, None] * unit[through[active]]), 0
            )
            length = np.minimum(ds, leave[through] - (t - 0.5 * ds)).clip(min=0)
            passed = np.exp(-absorption * rho * length)
            radiance += (transmitted * (1 - passed))[:, None] * _vec3(color, "color")
            transmitted *= passed
            met |= rho > 0
        image = np.broadcast_to(bg, (h * w, 3)).copy()
        image[through] = radiance + transmitted[:, None] * bg
        face[through[met]] = 0
        depth[through] = camera.project(origins[through] + enter[through, None] * unit[through])[:, 2]
    result = RenderResult(
        _to_image(image.reshape(h, w, 3), np.uint8),
        depth.reshape(h, w),
        face.reshape(h, w),
        normal.reshape(h, w, 3),
        {},
    )
    return result if return_buffers else result.image
