"""
Isotropic remeshing and hole filling (shapekit.processing.remesh_isotropic, fill_holes).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['fill_holes', 'isotropic_remesh']
def fill_holes(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], max_hole_edges: typing.SupportsInt | typing.SupportsIndex, refine: bool, fair: bool) -> tuple[numpy.typing.NDArray[numpy.float64], tuple, numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32]]:
    ...
def isotropic_remesh(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], target_edge_length: typing.SupportsFloat | typing.SupportsIndex, iterations: typing.SupportsInt | typing.SupportsIndex, protect_boundary: bool) -> tuple[numpy.typing.NDArray[numpy.float64], tuple]:
    ...
