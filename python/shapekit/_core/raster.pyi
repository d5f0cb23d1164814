"""
2D rasterization: lines, conics, polygons and fills (shapekit.raster).
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['conic_pixels', 'draw_conic', 'draw_line', 'draw_lines', 'draw_polygon', 'fill', 'line_pixels', 'polygon_spans', 'wu_line']
def conic_pixels(xc: typing.SupportsInt | typing.SupportsIndex, yc: typing.SupportsInt | typing.SupportsIndex, rx: typing.SupportsInt | typing.SupportsIndex, ry: typing.SupportsInt | typing.SupportsIndex, circle: bool) -> numpy.typing.NDArray[numpy.int32]:
    """
    Every (x, y) outline pixel of a midpoint circle (rx = radius) or ellipse, unclipped.
    """
def draw_conic(image: numpy.ndarray, xc: typing.SupportsInt | typing.SupportsIndex, yc: typing.SupportsInt | typing.SupportsIndex, rx: typing.SupportsInt | typing.SupportsIndex, ry: typing.SupportsInt | typing.SupportsIndex, circle: bool, filled: bool, color: numpy.ndarray) -> typing.Any:
    """
    Draws a midpoint circle or ellipse; returns the outline pixels (n, 2) or the filled spans (n, 3): y, x0, x1.
    """
def draw_line(image: numpy.ndarray, x0: typing.SupportsInt | typing.SupportsIndex, y0: typing.SupportsInt | typing.SupportsIndex, x1: typing.SupportsInt | typing.SupportsIndex, y1: typing.SupportsInt | typing.SupportsIndex, color: numpy.ndarray, algorithm: str) -> numpy.typing.NDArray[numpy.int32]:
    """
    Draws a line; returns the (x, y) pixels painted.
    """
def draw_lines(image: numpy.ndarray, segments: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], color: numpy.ndarray, algorithm: str) -> int:
    """
    Draws n lines; returns the number of pixels painted (with repeats).
    """
def draw_polygon(image: numpy.ndarray, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], rule: str, color: numpy.ndarray) -> int:
    """
    Scan-line fills the polygon; returns the number of pixels painted.
    """
def fill(image: numpy.ndarray, seed_x: typing.SupportsInt | typing.SupportsIndex, seed_y: typing.SupportsInt | typing.SupportsIndex, color: numpy.ndarray, connectivity: typing.SupportsInt | typing.SupportsIndex, method: str, boundary: typing.Any, paint: bool) -> tuple[int, numpy.typing.NDArray[numpy.uint8]]:
    """
    Flood fill (boundary None) or boundary fill from a seed; returns (count, (H, W) uint8 mask).
    """
def line_pixels(x0: typing.SupportsInt | typing.SupportsIndex, y0: typing.SupportsInt | typing.SupportsIndex, x1: typing.SupportsInt | typing.SupportsIndex, y1: typing.SupportsInt | typing.SupportsIndex, algorithm: str) -> numpy.typing.NDArray[numpy.int32]:
    """
    Every (x, y) pixel of the line, unclipped.
    """
def polygon_spans(height: typing.SupportsInt | typing.SupportsIndex, width: typing.SupportsInt | typing.SupportsIndex, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], rule: str) -> numpy.typing.NDArray[numpy.int32]:
    """
    Scan-line spans (n, 3): y, x0, x1 of the polygon's pixels in an image of the given size.
    """
def wu_line(image: numpy.ndarray, x0: typing.SupportsFloat | typing.SupportsIndex, y0: typing.SupportsFloat | typing.SupportsIndex, x1: typing.SupportsFloat | typing.SupportsIndex, y1: typing.SupportsFloat | typing.SupportsIndex, color: numpy.ndarray, color_values: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> tuple[numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.float64]]:
    """
    Blends Wu's anti-aliased line; returns ((n, 2) pixels, (n,) weights).
    """
