"""
Mesh repair over stored CSR arrays (see shapekit.repair).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['orient_consistently', 'orient_outward', 'remove_degenerate_faces', 'remove_unreferenced_vertices', 'triangulate', 'weld_vertices']
def orient_consistently(offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], n_vertices: typing.SupportsInt | typing.SupportsIndex) -> dict:
    ...
def orient_outward(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> dict:
    ...
def remove_degenerate_faces(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], area_tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> dict:
    ...
def remove_unreferenced_vertices(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> dict:
    ...
def triangulate(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], method: str = 'ear') -> dict:
    ...
def weld_vertices(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0, remove_degenerate: bool = False) -> dict:
    ...
