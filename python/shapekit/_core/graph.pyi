"""
Shortest paths and components on mesh edge graphs (shapekit.graph).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['components', 'dijkstra', 'mesh_edges']
def components(n_points: typing.SupportsInt | typing.SupportsIndex, edges: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> numpy.typing.NDArray[numpy.int32]:
    """
    Connected-component label per vertex.
    """
def dijkstra(points: typing.Any, n_points: typing.SupportsInt | typing.SupportsIndex, edges: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], sources: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], target: typing.SupportsInt | typing.SupportsIndex) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int32]]:
    """
    Shortest paths: (distance, previous) per vertex.
    """
def mesh_edges(n_points: typing.SupportsInt | typing.SupportsIndex, offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> numpy.typing.NDArray[numpy.int32]:
    """
    Unique undirected edges (u < v), sorted: (m, 2) int32.
    """
