"""
Queries of a mesh given as arrays (no half-edge structure).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['face_components', 'face_normals', 'face_planes', 'surface_measures', 'validate', 'vertex_normals']
def face_components(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], connectivity: str) -> numpy.typing.NDArray[numpy.int32]:
    ...
def face_normals(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> numpy.typing.NDArray[numpy.float64]:
    ...
def face_planes(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> numpy.typing.NDArray[numpy.float64]:
    ...
def surface_measures(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> tuple[float, float, tuple[float, float, float]]:
    ...
def validate(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> None:
    ...
def vertex_normals(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], weighting: str) -> numpy.typing.NDArray[numpy.float64]:
    ...
