"""2D raster algorithms painting numpy images in place, in C++.

An image is a C-contiguous, writeable numpy array of shape (H, W) or (H, W, C) with any
integer, float32/float64 or bool dtype and any number of channels C; a colour is a scalar
(every channel) or C values, converted to the image's dtype (a value that does not fit
raises ValueError). Pixel (x, y) is column x, row y (row 0 at the top), and its centre is the
integer point (x, y), as in scikit-image's ``skimage.draw`` (which names them (row, col) =
(y, x)). Everything clips to the image: nothing outside is touched, and the work follows the
visible pixels, so a line from -1e8 to 1e8 costs what its visible part costs. Functions that
return pixels return an (n, 2) int32 array of (x, y).

Lines: Bresenham (every octant, exact halves rounded towards the start), DDA, Wu's
anti-aliased lines; midpoint circles and ellipses, outline or filled; scan-line polygon fill
with several rings by the even-odd or non-zero rule; flood fill and boundary fill with 4- or
8-connectivity, span-based or breadth-first, never recursive (a 4096x4096 region is fine).
In checked mode, results on images up to 256x256 are compared with ``shapekit.reference.raster``
(the limits ``raster.*`` of :data:`shapekit.checked.LIMITS`).
"""

from __future__ import annotations

import functools
from typing import Any, List, Tuple

import numpy as np

from . import _checks, _core
from ._types import FillMethod, LineAlgorithm

__all__ = [
    "line",
    "line_pixels",
    "lines",
    "aa_line",
    "circle",
    "circle_pixels",
    "ellipse",
    "ellipse_pixels",
    "polygon",
    "polygon_mask",
    "flood_fill",
    "boundary_fill",
    "fill_region",
]


def _image(image: Any) -> np.ndarray:
    if not isinstance(image, np.ndarray):
        raise ValueError(f"image must be a numpy array painted in place, got {type(image).__name__}")
    if image.ndim not in (2, 3):
        raise ValueError(f"image must have shape (H, W) or (H, W, C), got shape {image.shape}")
    if 0 in image.shape:
        raise ValueError(f"image has a zero-size dimension: shape {image.shape}")
    if not image.flags.c_contiguous:
        raise ValueError("image must be C-contiguous (np.ascontiguousarray makes a copy, which would not be painted)")
    if not image.flags.writeable:
        raise ValueError("image is read-only; it is painted in place")
    return image


def _color(image: np.ndarray, color: Any, name: str = "color") -> np.ndarray:
    channels = image.shape[2] if image.ndim == 3 else 1
    key = color if isinstance(color, (int, float)) else tuple(color) if isinstance(color, (tuple, list)) else None
    if key is not None and all(isinstance(v, (int, float)) for v in (key if isinstance(key, tuple) else (key,))):
        return _color_cached(image.dtype.str, channels, key, name)  # small calls: no numpy work per call
    return _convert_color(image.dtype, channels, color, name)


@functools.lru_cache(maxsize=256)
def _color_cached(dtype: str, channels: int, color: Any, name: str) -> np.ndarray:
    converted = _convert_color(np.dtype(dtype), channels, color, name)
    converted.flags.writeable = False
    return converted


def _convert_color(dtype: np.dtype, channels: int, color: Any, name: str) -> np.ndarray:
    values = np.asarray(color)
    if values.ndim == 0:
        values = np.full(channels, values)
    values = values.reshape(-1)
    if values.size != channels:
        raise ValueError(f"{name} has {values.size} values but the image has {channels} channels")
    if values.dtype.kind not in "biuf":
        raise ValueError(f"{name} must be numeric, got dtype {values.dtype}")
    if not np.isfinite(values.astype(float)).all() and dtype.kind != "f":
        raise ValueError(f"{name} {values.tolist()} is not finite")
    converted = values.astype(dtype)
    if dtype.kind in "iub" and not np.array_equal(converted.astype(float), values.astype(float)):
        raise ValueError(f"{name} {values.tolist()} does not fit the image's dtype {dtype}")
    return np.ascontiguousarray(converted)


def _point(p: Any, name: str, integer: bool = True) -> Tuple[Any, ...]:
    if (
        isinstance(p, (tuple, list))
        and len(p) == 2
        and all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in p)
    ):
        return (int(p[0]), int(p[1])) if integer else (float(p[0]), float(p[1]))
    a = np.asarray(p, dtype=float).reshape(-1)
    if a.size != 2 or not np.isfinite(a).all():
        raise ValueError(f"{name} must be two finite numbers (x, y), got {p!r}")
    if integer:
        if not np.array_equal(a, np.round(a)):
            raise ValueError(f"{name} must be integer pixel coordinates, got {p!r}")
        return int(a[0]), int(a[1])
    return float(a[0]), float(a[1])


def line_pixels(p0: Any, p1: Any, *, algorithm: LineAlgorithm = "bresenham") -> np.ndarray:
    """Every pixel of the line from integer point p0 to p1 (both included), unclipped, as
    (max(|dx|, |dy|) + 1, 2) int32 (x, y) in order from p0. Both algorithms follow the course
    text: drawn from the endpoint with the smaller major coordinate (x when |dx| >= |dy|, else
    y), so the pixels are the same whichever endpoint comes first; each step takes the pixel
    nearest to the line. ``algorithm`` is ``"bresenham"`` (the text's integer listing: a step
    landing exactly halfway between two pixels takes the one away from that start, as its
    decision variable p = 0 does) or ``"dda"`` (the text's incremental line, y advanced by the
    slope: halfway goes to the start's side, "otherwise the lower pixel"; evaluated exactly)."""
    (x0, y0), (x1, y1) = _point(p0, "p0"), _point(p1, "p1")
    return _checks.raster.line_pixels(_core.raster.line_pixels(x0, y0, x1, y1, algorithm), x0, y0, x1, y1, algorithm)


def line(image: np.ndarray, p0: Any, p1: Any, color: Any, *, algorithm: LineAlgorithm = "bresenham") -> np.ndarray:
    """Paints the line from integer point p0 to p1 (x, y) into ``image`` in place and returns
    the (n, 2) int32 (x, y) pixels painted (the visible part of ``line_pixels``, in order)."""
    image = _image(image)
    (x0, y0), (x1, y1) = _point(p0, "p0"), _point(p1, "p1")
    result = _core.raster.draw_line(image, x0, y0, x1, y1, _color(image, color), algorithm)
    return _checks.raster.line(result, image.shape, x0, y0, x1, y1, algorithm)


def lines(image: np.ndarray, segments: Any, color: Any, *, algorithm: LineAlgorithm = "bresenham") -> int:
    """Paints n lines given as an (n, 4) integer array of x0, y0, x1, y1 in one C++ loop (no
    Python per line) and returns the number of pixels painted, counting repeats."""
    image = _image(image)
    seg = np.asarray(segments)
    if seg.ndim != 2 or seg.shape[1] != 4:
        raise ValueError(f"segments must have shape (n, 4): x0, y0, x1, y1; got shape {seg.shape}")
    if seg.dtype.kind not in "iu" and (not np.isfinite(seg).all() or not np.array_equal(seg, np.round(seg))):
        bad = int(np.argwhere(~np.isfinite(seg) | (seg != np.round(seg)))[0, 0])
        raise ValueError(f"segment {bad} has non-integer coordinates {seg[bad].tolist()}")
    seg = np.ascontiguousarray(seg, dtype=np.int64)
    c = _color(image, color)
    return _checks.raster.lines(
        image, seg, c, algorithm, lambda: int(_core.raster.draw_lines(image, seg, c, algorithm))
    )


def aa_line(image: np.ndarray, p0: Any, p1: Any, color: Any) -> Tuple[np.ndarray, np.ndarray]:
    """Blends Xiaolin Wu's anti-aliased line between real points p0 and p1 into ``image``:
    pixel = pixel (1 - w) + color w (integer images round and saturate). Returns the (n, 2)
    int32 pixels and their (n,) float64 weights w in [0, 1]: two pixels straddle the line at
    every step along its major axis with weights summing to 1, the end pixels are weighted by
    how much of them the segment covers."""
    image = _image(image)
    (x0, y0), (x1, y1) = _point(p0, "p0", integer=False), _point(p1, "p1", integer=False)
    c = _color(image, color)
    values = np.asarray(color, dtype=float).reshape(-1)
    if values.size == 1:
        values = np.full(c.size, values[0])
    pixels, weights = _core.raster.wu_line(image, x0, y0, x1, y1, c, values.tolist())
    return _checks.raster.aa_line((pixels, weights), image.shape, x0, y0, x1, y1)


def _radius(r: Any, name: str) -> int:
    if not float(r).is_integer() or r < 0:
        raise ValueError(f"{name} must be a non-negative integer, got {r!r}")
    return int(r)


def circle_pixels(center: Any, radius: int) -> np.ndarray:
    """The unique outline pixels of the midpoint circle of integer radius around integer
    ``center``, unclipped, (n, 2) int32 (x, y) sorted by (y, x)."""
    r = _radius(radius, "radius")
    xc, yc = _point(center, "center")
    return _checks.raster.circle_pixels(_core.raster.conic_pixels(xc, yc, r, r, True), xc, yc, r)


def ellipse_pixels(center: Any, rx: int, ry: int) -> np.ndarray:
    """The unique outline pixels of the axis-aligned midpoint ellipse with integer semi-axes
    rx (along x) and ry, unclipped, (n, 2) int32 (x, y) sorted by (y, x)."""
    a, b = _radius(rx, "rx"), _radius(ry, "ry")
    xc, yc = _point(center, "center")
    return _checks.raster.ellipse_pixels(_core.raster.conic_pixels(xc, yc, a, b, False), xc, yc, a, b)


def _draw_conic(image: Any, center: Any, rx: int, ry: int, color: Any, filled: bool, circle: bool) -> np.ndarray:
    image = _image(image)
    xc, yc = _point(center, "center")
    out = _core.raster.draw_conic(image, xc, yc, rx, ry, circle, filled, _color(image, color))
    return _checks.raster.conic(out, image.shape, xc, yc, rx, ry, filled, circle)


def _spans_to_mask(spans: np.ndarray, shape: Tuple[int, ...]) -> np.ndarray:
    mask = np.zeros(shape, dtype=bool)
    for y, x0, x1 in np.asarray(spans).tolist():
        mask[y, x0 : x1 + 1] = True
    return mask


def circle(image: np.ndarray, center: Any, radius: int, color: Any, *, filled: bool = False) -> np.ndarray:
    """Paints the midpoint circle of integer ``radius`` around integer ``center`` (x, y).
    Outline: returns its visible (n, 2) pixels. ``filled``: paints, per row, every pixel between
    the outline's extremes (outline included) and returns the (n, 3) int32 spans y, x0, x1."""
    r = _radius(radius, "radius")
    return _draw_conic(image, center, r, r, color, filled, True)


def ellipse(image: np.ndarray, center: Any, rx: int, ry: int, color: Any, *, filled: bool = False) -> np.ndarray:
    """Paints the axis-aligned midpoint ellipse with integer semi-axes ``rx``, ``ry`` around
    ``center``; outline pixels (n, 2) or, ``filled``, spans (n, 3) as for :func:`circle`."""
    return _draw_conic(image, center, _radius(rx, "rx"), _radius(ry, "ry"), color, filled, False)


def _rings(rings: Any) -> Tuple[np.ndarray, np.ndarray, List[np.ndarray]]:
    try:
        single = np.asarray(rings, dtype=float)
    except (ValueError, TypeError):  # ragged: several rings
        single = None
    if single is not None and single.ndim == 2:
        rings = [single]
    parts = []
    for i, ring in enumerate(rings):
        r = np.asarray(ring, dtype=float)
        if r.ndim != 2 or r.shape[1] != 2:
            raise ValueError(f"ring {i} must have shape (n, 2), got {r.shape}")
        bad = np.argwhere(~np.isfinite(r))
        if len(bad):
            raise ValueError(f"ring {i} point {int(bad[0, 0])} is not finite: {r[bad[0, 0]].tolist()}")
        parts.append(r)
    if not parts:
        raise ValueError("polygon needs at least one ring")
    offsets = np.concatenate([[0], np.cumsum([len(p) for p in parts])]).astype(np.int64)
    return np.ascontiguousarray(np.concatenate(parts)), offsets, parts


def _rule(rule: str) -> str:
    if rule not in ("even-odd", "non-zero"):
        raise ValueError(f"rule must be 'even-odd' or 'non-zero', got {rule!r}")
    return rule


def polygon_mask(shape: Tuple[int, int], rings: Any, *, rule: str = "even-odd") -> np.ndarray:
    """(H, W) bool mask of the pixel centres inside the polygon: ``rings`` is one (n, 2) array
    of (x, y) vertices or a sequence of them (outer boundaries and holes, each implicitly
    closed, any orientation; the rule decides), scan-line filled in C++ by the even-odd or
    non-zero winding ``rule``. A centre exactly on a left edge is inside, on a right edge not."""
    h, w = (int(v) for v in shape)
    if h <= 0 or w <= 0:
        raise ValueError(f"shape must be positive, got {tuple(shape)}")
    points, offsets, parts = _rings(rings)
    spans = _core.raster.polygon_spans(h, w, points, offsets, _rule(rule))
    return _checks.raster.polygon_mask(_spans_to_mask(spans, (h, w)), parts, rule, len(points))


def polygon(image: np.ndarray, rings: Any, color: Any, *, rule: str = "even-odd") -> int:
    """Scan-line fills the polygon (as in :func:`polygon_mask`) into ``image`` with ``color``;
    returns the number of pixels painted."""
    image = _image(image)
    points, offsets, parts = _rings(rings)
    painted = int(_core.raster.draw_polygon(image, points, offsets, _rule(rule), _color(image, color)))
    return _checks.raster.polygon(painted, image.shape, parts, rule, len(points))


def _fill(
    image: Any, seed: Any, color: Any, connectivity: int, method: str, boundary: Any, paint: bool
) -> Tuple[int, np.ndarray]:
    image = _image(image)
    x, y = _point(seed, "seed")
    h, w = image.shape[:2]
    if not (0 <= x < w and 0 <= y < h):
        raise ValueError(f"seed (x={x}, y={y}) lies outside the {w}x{h} image")
    fill = _color(image, color)
    edge = None if boundary is None else _color(image, boundary, "boundary")
    count, mask = _checks.raster.fill(
        image,
        (x, y),
        int(connectivity),
        edge,
        fill,
        lambda: _core.raster.fill(image, x, y, fill, int(connectivity), method, edge, paint),
    )
    return int(count), mask.view(bool)


def flood_fill(image: np.ndarray, seed: Any, color: Any, *, connectivity: int = 4, method: FillMethod = "span") -> int:
    """Flood fill: repaints with ``color`` every pixel 4- or 8-``connected`` to the integer
    ``seed`` (x, y) that has exactly the seed's colour; returns the number of pixels painted.
    ``method="span"`` grows whole runs per row from a heap stack of seeds (Smith), ``"queue"``
    is breadth-first over pixels; both O(region) and never recursive."""
    return _fill(image, seed, color, connectivity, method, None, True)[0]


def boundary_fill(
    image: np.ndarray, seed: Any, color: Any, boundary: Any, *, connectivity: int = 4, method: FillMethod = "span"
) -> int:
    """Boundary fill: paints ``color`` over the pixels connected to ``seed`` up to pixels of
    the ``boundary`` colour (and, as the classic test has it, pixels already of ``color``
    stop it too); returns the number painted. Connectivity and methods as :func:`flood_fill`."""
    return _fill(image, seed, color, connectivity, method, boundary, True)[0]


def fill_region(
    image: np.ndarray,
    seed: Any,
    *,
    connectivity: int = 4,
    boundary: Any = None,
    color: Any = 0,
    method: FillMethod = "span",
) -> np.ndarray:
    """The (H, W) bool region that :func:`flood_fill` (``boundary=None``) or
    :func:`boundary_fill` (stopping at ``boundary`` and ``color``) would paint, without painting."""
    return _fill(image, seed, color, connectivity, method, boundary, False)[1]
