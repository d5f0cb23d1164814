"""Checks of :mod:`shapekit.rendering` against :mod:`shapekit.reference.rendering`: the numpy
z-buffer (face ids, depths and attributes; the other visible-surface algorithms may differ
where depths tie, the painter's also along split lines), the A-buffer's colours, and Phong
shading of points and of images, up to the ``rendering.*`` limits."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Dict, List, Optional, Tuple

import numpy as np

from ..checked import array_differences, verify, within
from ..reference import rendering as _reference

if TYPE_CHECKING:
    from ..rendering import RasterBuffers
    from ..rendering.shading import ShadeOptions


def _small(operation: str, pixels: int, triangles: int) -> bool:
    return within(operation, "rendering.pixels", pixels) and within(operation, "rendering.triangles", triangles)


def _raster_differences(got: RasterBuffers, expected: Dict[str, np.ndarray], algorithm: str = "zbuffer") -> List[str]:
    from ..rendering import SPLIT_PIXEL_FRACTION, TIE_DEPTH, visibility_differences

    if algorithm == "zbuffer":
        found = array_differences("face", got.face, expected["face"])
        found += array_differences("depth", got.depth, expected["depth"], rtol=0.0, atol=1e-6)
        if got.attributes.size:
            found += array_differences("attributes", got.attributes, expected["attributes"], rtol=1e-4, atol=1e-5)
        return found
    _ties, others = visibility_differences(got.face, got.depth, expected["face"], expected["depth"])
    allowed = int(SPLIT_PIXEL_FRACTION * (expected["face"] >= 0).sum()) + 2 if algorithm == "painter" else 0
    found = (
        [f"face: {others} pixels differ from the z-buffer without a depth tie (allowed {allowed})"]
        if others > allowed
        else []
    )
    same = got.face == expected["face"]
    # Split pieces of a non-planar polygon may show its other fan triangle along a split line.
    found += array_differences(
        "depth", got.depth[same], expected["depth"][same], rtol=0.0, atol=TIE_DEPTH if algorithm == "painter" else 1e-6
    )
    return found


def rasterize(
    result: RasterBuffers,
    algorithm: str,
    clip: np.ndarray,
    tris: np.ndarray,
    fid: Optional[np.ndarray],
    attr: Optional[np.ndarray],
    width: int,
    height: int,
    cull_backfaces: bool,
    depth_test: bool,
    quads: Any,
) -> RasterBuffers:
    """:func:`shapekit.rendering.rasterize`'s buffers against the reference z-buffer and, for
    the A-buffer, its colours against the reference's."""
    operation = f"render.rasterize ({algorithm})"
    if _small(operation, width * height, len(tris)):
        verify(
            operation,
            result,
            lambda: _reference.rasterize(
                clip, tris, fid, attr, width, height, cull_backfaces=cull_backfaces, depth_test=depth_test
            ),
            lambda got, exp: _raster_differences(got, exp, algorithm if depth_test else "zbuffer"),
        )
    if algorithm == "abuffer" and _small("render A-buffer colours", width * height, len(tris)):
        verify(
            "render A-buffer colours",
            result,
            lambda: _reference.abuffer(
                clip, tris, fid, attr, width, height, cull_backfaces=cull_backfaces, quads=quads
            ),
            lambda got, exp: array_differences("rgba", got.rgba, exp["rgba"], rtol=0, atol=1e-5),
        )
    return result


def bsp_rasterize(
    result: RasterBuffers,
    vertices: np.ndarray,
    triangles: np.ndarray,
    face_id: np.ndarray,
    camera: Any,
    attr: Optional[np.ndarray],
    cull_backfaces: bool,
) -> RasterBuffers:
    """:meth:`BSPTree.rasterize` against the reference z-buffer, as the painter's algorithm."""
    if _small("render BSP tree", camera.width * camera.height, len(triangles)):
        clip = camera.to_clip(vertices)
        verify(
            "render BSP tree",
            result,
            lambda: _reference.rasterize(
                clip, triangles, face_id, attr, camera.width, camera.height, cull_backfaces=cull_backfaces
            ),
            lambda got, exp: _raster_differences(got, exp, "painter"),
        )
    return result


def shade(
    result: np.ndarray, base: np.ndarray, normal: np.ndarray, points: np.ndarray, lighting: Tuple[Any, ...]
) -> np.ndarray:
    """Phong shading of points against the reference's; ``lighting`` is the rest of the
    reference's arguments in its order (eye, forward, lights, the four Phong coefficients,
    visibility, specular model)."""
    return verify(
        "render shading",
        result,
        lambda: _reference.shade(base if base.ndim == 2 else base[None, :], normal, points, *lighting),
        lambda got, exp: array_differences("rgb", got, exp, rtol=1e-9, atol=1e-12),
        "rendering.pixels",
        len(points),
    )


def shade_image(
    image: np.ndarray,
    shading: str,
    buffers: RasterBuffers,
    flat: Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    background: np.ndarray,
    as_float: bool,
    shade: ShadeOptions,
) -> np.ndarray:
    """An image shaded from the buffers against the reference's, within one grey level (or
    1e-6 as floats); flat shading lights each face at its centroid."""
    from ..rendering import _face_means

    fn, verts, off, idx, vb = flat

    def reference() -> np.ndarray:
        points = _face_means(verts, off, idx) if shading == "flat" else None
        base = (_face_means(vb, off, idx) if vb.ndim == 2 else vb) if shading == "flat" else None
        return _reference.shade_image(
            shading, buffers.face, buffers.attributes, fn, points, base, background, as_float, **shade
        )

    return verify(
        "render shade_image",
        image,
        reference,
        lambda got, exp: array_differences(
            "image", got.astype(float), exp.astype(float), rtol=0, atol=1.0 if not as_float else 1e-6
        ),
        "rendering.pixels",
        buffers.face.size,
    )
