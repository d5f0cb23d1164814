"""
Fractal curves, surfaces, terrains and dimensions (shapekit.fractals).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['box_count', 'chaos_game', 'escape_time', 'gaussian', 'generator_curve', 'ifs_points', 'koch', 'midpoint_1d', 'pyramid_fractal', 'pyramid_subdivision', 'sierpinski_tetrahedron', 'sierpinski_triangle', 'terrain']
def box_count(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], origin: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], sizes: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], polyline: bool, closed: bool) -> numpy.typing.NDArray[numpy.int64]:
    """
    Occupied box counts, one per size.
    """
def chaos_game(maps: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], probabilities: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], start: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], n_points: typing.SupportsInt | typing.SupportsIndex, skip: typing.SupportsInt | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    Chaos game: (n_points, dim).
    """
def escape_time(x0: typing.SupportsFloat | typing.SupportsIndex, x1: typing.SupportsFloat | typing.SupportsIndex, y0: typing.SupportsFloat | typing.SupportsIndex, y1: typing.SupportsFloat | typing.SupportsIndex, rows: typing.SupportsInt | typing.SupportsIndex, cols: typing.SupportsInt | typing.SupportsIndex, max_iter: typing.SupportsInt | typing.SupportsIndex, radius: typing.SupportsFloat | typing.SupportsIndex, julia: bool, cr: typing.SupportsFloat | typing.SupportsIndex, ci: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.int32]:
    """
    Escape-time counts (rows, cols) of z -> z^2 + c.
    """
def gaussian(seed: typing.SupportsInt | typing.SupportsIndex, index: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64]) -> numpy.typing.NDArray[numpy.float64]:
    """
    The counter-based standard Gaussians for the given indices.
    """
def generator_curve(initiator: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], closed: bool, generator: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], depth: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    Initiator with every segment replaced by the generator, depth times.
    """
def ifs_points(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], maps: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], depth: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    Deterministic IFS: k^depth * n points.
    """
def koch(base: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], closed: bool, depth: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    Koch polyline (n, 2) from a base polyline.
    """
def midpoint_1d(depth: typing.SupportsInt | typing.SupportsIndex, hurst: typing.SupportsFloat | typing.SupportsIndex, sigma: typing.SupportsFloat | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    Random midpoint displacement profile (2^d + 1,).
    """
def pyramid_fractal(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], triangles: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], depth: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex, roughness: typing.SupportsFloat | typing.SupportsIndex, position: typing.SupportsFloat | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> tuple:
    """
    The pyramid fractal: one point inserted per triangle per step.
    """
def pyramid_subdivision(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], triangles: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], depth: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> tuple:
    """
    Triangle-to-pyramid subdivision of a triangle mesh.
    """
def sierpinski_tetrahedron(corners: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], depth: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> tuple:
    """
    Sierpinski tetrahedron: (points (4 * 4^d, 3), triangles (4 * 4^d, 3)).
    """
def sierpinski_triangle(corners: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], depth: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> tuple:
    """
    Sierpinski triangle: (points (3 * 3^d, 3), triangles (3^d, 3)).
    """
def terrain(depth: typing.SupportsInt | typing.SupportsIndex, hurst: typing.SupportsFloat | typing.SupportsIndex, sigma: typing.SupportsFloat | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex, diamond_square: bool, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    Heightfield (2^d + 1, 2^d + 1) by midpoint displacement or diamond-square.
    """
