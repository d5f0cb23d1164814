"""
The topology report of a mesh as stored (shapekit.topology).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Report', 'report']
class Report:
    """
    The fields of shapekit.topology.Topology (see there).
    """
    @property
    def area(self) -> float:
        ...
    @property
    def bbox(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def boundary_loops(self) -> list:
        ...
    @property
    def euler_characteristic(self) -> int:
        ...
    @property
    def genus(self) -> int | None:
        ...
    @property
    def is_closed(self) -> bool:
        ...
    @property
    def is_consistently_oriented(self) -> bool:
        ...
    @property
    def is_edge_manifold(self) -> bool:
        ...
    @property
    def is_orientable(self) -> bool:
        ...
    @property
    def is_vertex_manifold(self) -> bool:
        ...
    @property
    def n_boundary_edges(self) -> int:
        ...
    @property
    def n_boundary_loops(self) -> int:
        ...
    @property
    def n_components(self) -> int:
        ...
    @property
    def n_edges(self) -> int:
        ...
    @property
    def n_faces(self) -> int:
        ...
    @property
    def n_unreferenced_vertices(self) -> int:
        ...
    @property
    def n_vertices(self) -> int:
        ...
    @property
    def nonmanifold_edges(self) -> numpy.typing.NDArray[numpy.int64]:
        ...
    @property
    def nonmanifold_vertices(self) -> numpy.typing.NDArray[numpy.int64]:
        ...
    @property
    def signed_volume(self) -> float | None:
        ...
def report(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: numpy.ndarray, indices: numpy.ndarray) -> Report:
    """
    Topology report of the mesh as stored: a Report with the fields of shapekit.topology.Topology.
    points (n, 3) float64; faces in CSR form (offsets (m + 1,), indices), int32.
    """
