"""Shading in C++ (``shading.hpp``): Phong reflection of points and of whole images, the
:class:`RenderResult` and :func:`corner_normals` (normals split at sharp edges)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, Optional, Sequence, Tuple, TypedDict

import numpy as np

from .. import _checks, _core
from .camera import _vec3
from .helpers import _as_mesh
from .images import png_bytes
from .lights import Light, PointLight
from .rasterizer import RasterBuffers, unit_depth


@dataclass
class RenderResult:
    """``image`` (H, W, 3) uint8 (or float32 in [0, 1] with ``dtype=float``); ``depth`` (H, W)
    float32 NDC depth (inf empty), ``face_id`` (H, W) int32 (-1 empty), ``normal`` (H, W, 3)
    float32 world-space unit normal (0 where empty), ``stats`` from the rasterizer."""

    image: np.ndarray
    depth: np.ndarray
    face_id: np.ndarray
    normal: np.ndarray
    stats: Dict[str, int]

    @property
    def unit_depth(self) -> np.ndarray:
        """The depth buffer in the course text's convention (0 back .. 1 front, larger wins, 0
        empty): see :func:`unit_depth`."""
        return unit_depth(self.depth)

    def _repr_png_(self) -> bytes:
        """The image as PNG bytes (how a notebook shows a RenderResult)."""
        return png_bytes(self.image)


class ShadeOptions(TypedDict):
    """The lighting that :func:`_shade` and :func:`_shade_image` take: the lights, the Phong
    coefficients, the eye position (None for an orthographic view), the (3,) view direction and
    the highlight model."""

    lights: Sequence[Light]
    ambient: float
    diffuse: float
    specular: float
    shininess: float
    eye: Optional[np.ndarray]
    forward: np.ndarray
    specular_model: str


def _light_arrays(lights: Sequence[Any]) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    kind = np.array([1 if isinstance(l, PointLight) else 0 for l in lights], dtype=np.int32)
    vec = np.array([l.position if isinstance(l, PointLight) else -l.direction for l in lights], float).reshape(-1, 3)
    rgb = np.array([np.asarray(l.color) * l.intensity for l in lights], float).reshape(-1, 3)
    return kind, vec, rgb


def _shading_args(
    eye: Optional[np.ndarray],
    forward: np.ndarray,
    lights: Sequence[Any],
    ambient: float,
    diffuse: float,
    specular: float,
    shininess: float,
    specular_model: str = "blinn",
) -> Dict[str, Any]:
    kind, vec, rgb = _light_arrays(lights)
    for name, value in (("ambient", ambient), ("diffuse", diffuse), ("specular", specular), ("shininess", shininess)):
        if not (math.isfinite(float(value)) and float(value) >= 0):
            raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return dict(
        ambient=float(ambient),
        diffuse=float(diffuse),
        specular=float(specular),
        shininess=float(shininess),
        eye=None if eye is None else np.asarray(eye, float),
        forward=np.asarray(forward, float),
        light_kind=kind,
        light_vector=vec,
        light_rgb=rgb,
        specular_model=str(specular_model),
    )


def _shade(
    base: np.ndarray,
    normal: np.ndarray,
    points: np.ndarray,
    eye: Optional[np.ndarray],
    forward: np.ndarray,
    lights: Sequence[Any],
    ambient: float,
    diffuse: float,
    specular: float,
    shininess: float,
    visibility: Optional[Sequence[np.ndarray]] = None,
    specular_model: str = "blinn",
) -> np.ndarray:
    """Phong reflection in C++ (shading.hpp), the highlight from Blinn's half vector or Phong's
    reflection vector (``specular_model``): (n, 3) float64 colours of (n, 3) points with unit
    normals and (n, 3) or (3,) base colours; each light's term is scaled by ``visibility[i]``
    (shadow rays: 0 or 1 per point) if given. Checked mode compares with
    ``shapekit.reference.rendering.shade``."""
    points = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
    normal = np.ascontiguousarray(normal, dtype=np.float64).reshape(-1, 3)
    base_arr = np.asarray(base, dtype=np.float64)
    base_arr = np.ascontiguousarray(base_arr.reshape(-1) if base_arr.size == 3 else base_arr.reshape(-1, 3))
    vis = (
        None
        if visibility is None
        else np.ascontiguousarray(np.asarray(visibility, dtype=np.uint8).reshape(len(lights), len(points)))
    )
    args = _shading_args(eye, forward, lights, ambient, diffuse, specular, shininess, specular_model)
    out = _core.render.shade_points(normal, points, base_arr, vis, **args)
    lighting = (eye, forward, lights, ambient, diffuse, specular, shininess, visibility, specular_model)
    return _checks.rendering.shade(out, base_arr, normal, points, lighting)


def _shade_image(
    shading: str,
    buffers: RasterBuffers,
    flat: Optional[Tuple[np.ndarray, ...]],
    background: Any,
    dtype: Any,
    shade: ShadeOptions,
) -> np.ndarray:
    """(H, W, 3) image from the face-id and attribute buffers, shaded in C++ (see shading.hpp).
    ``flat``: (face normals (F, 3), vertices (n, 3), offsets, indices, vertex colours (n, 3) or
    (3,)); the C++ side lights each face at its centroid, evaluating only faces that show."""
    if flat is None:
        flat = (np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(1, np.int32), np.zeros(0, np.int32), np.zeros(3))
    fn, verts, off, idx, vb = flat
    fn = np.ascontiguousarray(fn, dtype=np.float64)
    verts = np.ascontiguousarray(verts, dtype=np.float64)
    off = np.ascontiguousarray(off, dtype=np.int32)
    idx = np.ascontiguousarray(idx, dtype=np.int32)
    vb = np.ascontiguousarray(vb, dtype=np.float64)
    as_float = np.dtype(dtype) != np.uint8
    bg = _vec3(background, "background")
    args = _shading_args(**shade)
    image = _core.render.shade_image(
        shading, buffers.face, buffers.attributes, fn, verts, off, idx, vb, bg, as_float, **args
    )
    return _checks.rendering.shade_image(image, shading, buffers, (fn, verts, off, idx, vb), bg, as_float, shade)


def _to_image(rgb: np.ndarray, dtype: Any) -> np.ndarray:
    rgb = np.clip(rgb, 0.0, 1.0)
    image: np.ndarray = (
        np.floor(rgb * 255.0 + 0.5).astype(np.uint8) if np.dtype(dtype) == np.uint8 else rgb.astype(np.float32)
    )
    return image


SPECULAR_MODELS = ("blinn", "phong")


def corner_normals(mesh: Any, feature_angle: float = 30.0) -> np.ndarray:
    """Normals split at sharp edges: one unit normal per face corner, (len(mesh.face_indices), 3).

    A corner of face f at vertex v gets the area-weighted mean of the normals of the faces
    around v whose normal lies within ``feature_angle`` degrees of f's (Newell) normal, so
    faces meeting at a crease sharper than that keep their own normals and a smooth surface
    gets its vertex normals. ``feature_angle=180`` gives the vertex normals at every corner,
    ``0`` the face normals. Corners are in the order of ``mesh.face_indices`` (CSR). In C++,
    O(sum of squared valences)."""
    return _corner_normals_and_split(mesh, feature_angle)[0]


def _corner_normals_and_split(mesh: Any, feature_angle: float) -> Tuple[np.ndarray, bool]:
    """:func:`corner_normals` and whether any corner's normal differs from its vertex's
    area-weighted normal (by more than 1e-9): where none does, the vertex normals serve."""
    mesh = _as_mesh(mesh)
    angle = float(feature_angle)
    if not 0.0 <= angle <= 180.0:
        raise ValueError(f"feature_angle must be in [0, 180] degrees, got {feature_angle}")
    normals, split = _core.mesh.corner_normals(mesh._points, mesh._offsets, mesh._indices, angle)
    return _checks.mesh.corner_normals(normals, mesh, angle), bool(split)
