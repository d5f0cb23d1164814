""":func:`wireframe`: a mesh's edges as lines, hidden lines removed, dashed or shown."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal, Optional, Tuple, TypedDict, Union, overload

import numpy as np

from .. import graph
from .._types import ArrayLike, HiddenLines
from .camera import Camera, _vec3
from .helpers import _as_mesh, _check_vertices, fan_triangulate
from .rasterizer import rasterize
from .shading import _to_image

if TYPE_CHECKING:
    from typing_extensions import Unpack

HIDDEN_LINES = ("remove", "dashed", "show")


class WireframeOptions(TypedDict, total=False):
    """The keyword arguments of :func:`wireframe` other than ``return_visibility``, with their types."""

    hidden: HiddenLines
    color: ArrayLike
    hidden_color: ArrayLike
    background: ArrayLike
    tolerance: float


# The overloads type the result by return_visibility; the signature itself is the function's.
@overload
def wireframe(
    mesh: Any,
    camera: Optional[Camera] = None,
    *,
    return_visibility: Literal[False] = False,
    **options: Unpack[WireframeOptions],
) -> np.ndarray: ...


@overload
def wireframe(
    mesh: Any, camera: Optional[Camera] = None, *, return_visibility: Literal[True], **options: Unpack[WireframeOptions]
) -> Tuple[np.ndarray, np.ndarray]: ...


def wireframe(
    mesh: Any,
    camera: Optional[Camera] = None,
    *,
    hidden: HiddenLines = "remove",
    color: ArrayLike = (0.0, 0.0, 0.0),
    hidden_color: ArrayLike = (0.6, 0.6, 0.6),
    background: ArrayLike = (1.0, 1.0, 1.0),
    tolerance: float = 1e-3,
    return_visibility: bool = False,
) -> Union[np.ndarray, Tuple[np.ndarray, np.ndarray]]:
    """A line drawing of ``mesh``'s edges: the (H, W, 3) uint8 image through ``camera``
    (default: framed as :func:`render_mesh` frames a mesh).

    ``hidden``: ``"remove"`` (hidden-line removal: a point of an edge is drawn where nothing of
    the mesh lies in front of it, tested against the z-buffer of the mesh's faces, both sides,
    with a relative depth ``tolerance`` plus the surface's depth change over about a pixel), ``"dashed"`` (hidden parts drawn dashed in
    ``hidden_color``) or ``"show"`` (every edge whole, no removal). Edges are sampled once per
    pixel along their projection (the DDA's steps) after clipping to the near plane; each edge
    of the mesh's graph (:func:`shapekit.graph.edges`) is drawn once. With
    ``return_visibility`` also returns, per edge, the fraction of its samples that are visible."""
    if hidden not in HIDDEN_LINES:
        raise ValueError(f"hidden must be 'remove', 'dashed' or 'show', got {hidden!r}")
    mesh = _as_mesh(mesh)
    v = np.asarray(mesh.vertices, dtype=np.float64)
    _check_vertices(v)
    if camera is None:
        if len(v) == 0:
            raise ValueError("camera=None frames the mesh, but the mesh has no vertices")
        camera = Camera.framing(v)
    edges = graph.edges(mesh).astype(np.int64)
    image = np.empty((camera.height, camera.width, 3))
    image[:] = _vec3(background, "background")
    a, b = v[edges[:, 0]], v[edges[:, 1]]
    # Clip each edge to the part in front of the near plane (view-space depth >= near).
    view = camera.view_matrix
    depth_a = -(a @ view[2, :3] + view[2, 3])
    depth_b = -(b @ view[2, :3] + view[2, 3])
    near = camera.near * (1 + 1e-9)
    keep = (depth_a >= near) | (depth_b >= near)
    with np.errstate(divide="ignore", invalid="ignore"):
        cut = np.where(depth_a != depth_b, (near - depth_a) / (depth_b - depth_a), 0.0)
    a2 = np.where((depth_a < near)[:, None], a + cut[:, None] * (b - a), a)
    b2 = np.where((depth_b < near)[:, None], a + cut[:, None] * (b - a), b)
    pa, pb = camera.project(a2[keep]), camera.project(b2[keep])
    steps = np.ceil(np.max(np.abs(pb[:, :2] - pa[:, :2]), axis=1)).astype(np.int64) + 1
    steps = np.minimum(steps, 4 * (camera.width + camera.height))  # far off-screen edges
    edge = np.repeat(np.arange(len(pa)), steps)
    t = (np.arange(len(edge)) - np.repeat(np.cumsum(steps) - steps, steps)) / np.maximum(steps - 1, 1)[edge]
    # NDC depth is affine in screen space along a projected segment (perspective-correct).
    samples = pa[edge] + t[:, None] * (pb[edge] - pa[edge])
    col, row = np.floor(samples[:, 0]).astype(np.int64), np.floor(samples[:, 1]).astype(np.int64)
    inside = (col >= 0) & (col < camera.width) & (row >= 0) & (row < camera.height)
    visible = np.ones(len(samples), bool)
    if hidden != "show" and mesh.n_faces:
        tris, tri_face = fan_triangulate(mesh.face_offsets, mesh.face_indices)
        front = camera.linear_depth(rasterize(camera, v, tris, tri_face, cull_backfaces=False).depth)
        # The buffer holds the surface's depth at pixel centres, an edge point lies anywhere in
        # its pixel: allow the surface's depth change over about a pixel there.
        slope = _depth_slope(front)
        theirs = front[row[inside], col[inside]]
        ours = camera.linear_depth(samples[inside, 2])
        visible[inside] = ~np.isfinite(theirs) | (
            ours <= theirs * (1.0 + tolerance) + 1.5 * slope[row[inside], col[inside]]
        )
    fraction = np.zeros(len(edges))
    fraction[keep] = np.bincount(edge, weights=visible & inside, minlength=len(pa)) / np.maximum(
        np.bincount(edge, weights=inside, minlength=len(pa)), 1
    )
    draw = inside & visible
    if hidden == "dashed":
        dashes = (
            inside & ~visible & ((np.arange(len(samples)) - np.repeat(np.cumsum(steps) - steps, steps)) // 4 % 2 == 0)
        )
        image[row[dashes], col[dashes]] = _vec3(hidden_color, "hidden_color")
    image[row[draw], col[draw]] = _vec3(color, "color")
    image = _to_image(image, np.uint8)
    return (image, fraction) if return_visibility else image


def _depth_slope(depth: np.ndarray) -> np.ndarray:
    """(H, W) the largest change of a depth image to a 4-neighbour pixel where both are covered."""
    slope = np.zeros_like(depth)
    for axis in (0, 1):
        with np.errstate(invalid="ignore"):
            step = np.abs(np.diff(depth, axis=axis))
        step[~np.isfinite(step)] = 0.0
        lead = [slice(None)] * 2
        lead[axis] = slice(1, None)
        trail = [slice(None)] * 2
        trail[axis] = slice(None, -1)
        slope[tuple(lead)] = np.maximum(slope[tuple(lead)], step)
        slope[tuple(trail)] = np.maximum(slope[tuple(trail)], step)
    return slope
