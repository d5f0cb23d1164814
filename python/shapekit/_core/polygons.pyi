"""
Polygon mesh checks and bilinear coordinates (shapekit.polygons).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['bilinear_coordinates', 'overlapping_faces', 'self_intersections', 't_vertices']
def bilinear_coordinates(quads: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], iterations: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    (n, 2) bilinear parameters (u, v) of the points.
    """
def overlapping_faces(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], tolerance: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.int32]:
    """
    Face pairs (f, g) that are coplanar and share area.
    """
def self_intersections(xy: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], max_pairs: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.int32]:
    """
    Edge pairs (i, j) of a closed plane polygon that meet where they should not.
    """
def t_vertices(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], edges: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], tolerance: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.int32]:
    """
    Rows (vertex, u, v): vertices inside edge {u, v}.
    """
