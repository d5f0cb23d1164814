"""Checks of :mod:`shapekit.raster` against :mod:`shapekit.reference.raster`: lines, conics,
polygon masks and fills drawn pixel by pixel in Python, on images and shapes up to the
``raster.*`` limits. The checks of painting calls (``lines``, the fills) take the paint itself
as a callable, so that they can keep the image as it was before it."""

from __future__ import annotations

from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, TypeVar

import numpy as np

from ..checked import array_differences, verify, within
from ..reference import raster as _reference

T = TypeVar("T")
Shape = Tuple[int, ...]


def _hw(shape: Shape) -> Tuple[int, int]:
    return int(shape[0]), int(shape[1])


def _pixels(got: np.ndarray, exp: np.ndarray) -> List[str]:
    return array_differences("pixels", got, exp)


def _line(algorithm: str) -> Callable[[int, int, int, int], np.ndarray]:
    return _reference.bresenham if algorithm == "bresenham" else _reference.dda


def _length(x0: float, y0: float, x1: float, y1: float) -> float:
    return max(abs(x1 - x0), abs(y1 - y0))


def line_pixels(result: np.ndarray, x0: int, y0: int, x1: int, y1: int, algorithm: str) -> np.ndarray:
    """The line's pixels against the reference's Bresenham or DDA steps."""
    return verify(
        "raster.line_pixels",
        result,
        lambda: _line(algorithm)(x0, y0, x1, y1),
        _pixels,
        "raster.line_length",
        _length(x0, y0, x1, y1),
    )


def line(result: np.ndarray, shape: Shape, x0: int, y0: int, x1: int, y1: int, algorithm: str) -> np.ndarray:
    """The painted pixels against the reference's line clipped to the image of ``shape``."""
    return verify(
        "raster.line",
        result,
        lambda: _reference.clip(_line(algorithm)(x0, y0, x1, y1), _hw(shape)),
        _pixels,
        "raster.line_length",
        _length(x0, y0, x1, y1),
    )


def lines(image: np.ndarray, seg: np.ndarray, color: np.ndarray, algorithm: str, paint: Callable[[], T]) -> T:
    """``paint()`` (the segments drawn into ``image``) and, for Bresenham lines, the painted
    image against the image before it with the reference's clipped lines painted in Python."""
    operation = "raster.lines"
    if not (
        algorithm == "bresenham"
        and within(operation, "raster.pixels", image.shape[0] * image.shape[1])
        and within(operation, "raster.segments", len(seg))
        and within(operation, "raster.coordinates", np.abs(seg).max(initial=0))
    ):
        return paint()
    before = image.copy()
    painted = paint()

    def reference() -> np.ndarray:
        expected = before.copy().reshape(image.shape[0], image.shape[1], -1)
        for x0, y0, x1, y1 in seg.tolist():
            p = _reference.clip(_reference.bresenham(x0, y0, x1, y1), image.shape[:2])
            expected[p[:, 1], p[:, 0]] = color
        return expected.reshape(image.shape)

    verify(operation, image, reference, lambda got, exp: array_differences("image", got, exp))
    return painted


def aa_line(
    result: Tuple[np.ndarray, np.ndarray], shape: Shape, x0: float, y0: float, x1: float, y1: float
) -> Tuple[np.ndarray, np.ndarray]:
    """Wu's pixels and weights (summed per pixel) against the reference's, within 1e-6."""
    if not within("raster.aa_line", "raster.coordinates", max(abs(x0), abs(y0), abs(x1), abs(y1))):
        return result
    h, w = shape[:2]

    def reference() -> Dict[Tuple[int, int], float]:
        return {p: wt for p, wt in _reference.wu(x0, y0, x1, y1).items() if 0 <= p[0] < w and 0 <= p[1] < h}

    def differences(got: Tuple[np.ndarray, np.ndarray], expected: Dict[Tuple[int, int], float]) -> List[str]:
        found: Dict[Tuple[int, int], float] = {}
        for (px, py), wt in zip(got[0].tolist(), got[1].tolist()):
            found[(px, py)] = found.get((px, py), 0.0) + wt
        return [
            f"pixel {p}: weight {found.get(p, 0.0)} != reference {expected.get(p, 0.0)}"
            for p in sorted(set(found) | set(expected))
            if abs(found.get(p, 0.0) - expected.get(p, 0.0)) > 1e-6
        ]

    return verify("raster.aa_line", result, reference, differences, "raster.line_length", _length(x0, y0, x1, y1))


def circle_pixels(result: np.ndarray, xc: int, yc: int, r: int) -> np.ndarray:
    """The midpoint circle's pixels against the reference's."""
    return verify(
        "raster.circle_pixels", result, lambda: _reference.midpoint_circle(xc, yc, r), _pixels, "raster.conic_radius", r
    )


def ellipse_pixels(result: np.ndarray, xc: int, yc: int, a: int, b: int) -> np.ndarray:
    """The midpoint ellipse's pixels against the reference's."""
    return verify(
        "raster.ellipse_pixels",
        result,
        lambda: _reference.midpoint_ellipse(xc, yc, a, b),
        _pixels,
        "raster.conic_radius",
        a + b,
    )


def _outline_fill(outline: np.ndarray, shape: Shape) -> np.ndarray:
    """Every pixel between a convex outline's extremes on each row (the reference for filled)."""
    mask = np.zeros(shape, dtype=bool)
    for y in np.unique(outline[:, 1]):
        if 0 <= y < shape[0]:
            xs = outline[outline[:, 1] == y, 0]
            mask[y, max(xs.min(), 0) : max(min(xs.max(), shape[1] - 1) + 1, 0)] = True
    return mask


def conic(out: np.ndarray, shape: Shape, xc: int, yc: int, rx: int, ry: int, filled: bool, circle: bool) -> np.ndarray:
    """A painted circle or ellipse: outline pixels against the reference's clipped outline, or
    filled spans against every pixel between the outline's extremes on each row."""
    operation = "raster.filled" if filled else "raster.outline"
    if not within(operation, "raster.pixels", shape[0] * shape[1]):
        return out
    from ..raster import _spans_to_mask

    def outline() -> np.ndarray:
        return _reference.midpoint_circle(xc, yc, rx) if circle else _reference.midpoint_ellipse(xc, yc, rx, ry)

    if filled:
        verify(
            operation,
            _spans_to_mask(out, shape[:2]),
            lambda: _outline_fill(outline(), shape[:2]),
            lambda got, exp: array_differences("mask", got, exp),
            "raster.conic_radius",
            rx + ry,
        )
    else:
        verify(
            operation,
            out,
            lambda: _reference.clip(outline(), _hw(shape)),
            _pixels,
            "raster.conic_radius",
            rx + ry,
        )
    return out


def polygon_mask(mask: np.ndarray, parts: Sequence[np.ndarray], rule: str, n_points: int) -> np.ndarray:
    """The scan-line mask against every pixel centre tested against the rings."""
    if not within("raster.polygon_mask", "raster.pixels", mask.size):
        return mask
    return verify(
        "raster.polygon_mask",
        mask,
        lambda: _reference.polygon_mask(_hw(mask.shape), parts, rule),
        lambda got, exp: array_differences("mask", got, exp),
        "raster.polygon_corners",
        n_points,
    )


def polygon(painted: int, shape: Shape, parts: Sequence[np.ndarray], rule: str, n_points: int) -> int:
    """A filled polygon: its spans checked as :func:`shapekit.raster.polygon_mask` checks them."""
    if within("raster.polygon_mask", "raster.pixels", shape[0] * shape[1]) and within(
        "raster.polygon_mask", "raster.polygon_corners", n_points
    ):
        from ..raster import polygon_mask as checked_mask

        checked_mask(_hw(shape), parts, rule=rule)
    return painted


def fill(
    image: np.ndarray,
    seed: Tuple[int, int],
    connectivity: int,
    edge: Optional[np.ndarray],
    color: np.ndarray,
    paint: Callable[[], Tuple[Any, np.ndarray]],
) -> Tuple[Any, np.ndarray]:
    """``paint()`` (the fill, returning its count and uint8 mask) and the filled region against
    the reference's flood of the image as it was before."""
    if not within("raster.fill", "raster.pixels", image.shape[0] * image.shape[1]):
        return paint()
    before = image.copy()
    count, mask = paint()
    verify(
        "raster.fill",
        mask.view(bool),
        lambda: _reference.flood_region(before, seed, connectivity, edge, color),
        lambda got, exp: array_differences("mask", got, exp),
    )
    return count, mask
