"""
Mesh repair over stored CSR arrays (see shapekit.repair).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['FaceRepair', 'Orientation', 'VertexRemap', 'orient_consistently', 'orient_outward', 'remove_degenerate_faces', 'remove_unreferenced_vertices', 'triangulate', 'weld_vertices']
class Orientation:
    """
    Faces in CSR form (offsets, indices, int32) with the flipped faces, each face's component, the non-orientable components and the same-direction edges (k, 2); orient_outward fills each component's signed volume, closedness and the reversed ones (empty from orient_consistently).
    """
    @property
    def closed_components(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    @property
    def component_volumes(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def face_component(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def flipped_faces(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def inconsistent_edges(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def indices(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def n_components(self) -> int:
        ...
    @property
    def nonorientable_components(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def offsets(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def reversed_components(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
class VertexRemap:
    """
    Vertices (n, 3) and faces (CSR, int32) after renumbering: vertex_map (old -> new, -1 removed), source_vertex (new -> old), face_source; weld_vertices fills n_merged and the degenerate faces (0 and empty otherwise).
    """
    @property
    def degenerate_faces(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def face_source(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def indices(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def n_merged(self) -> int:
        ...
    @property
    def offsets(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def source_vertex(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def vertex_map(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def vertices(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class FaceRepair:
    """
    Faces (CSR, int32) after removing or splitting faces: face_source (new -> old), the removed, repaired and fallback faces, and how many faces were triangulated.
    """
    @property
    def face_source(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def fallback_faces(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def indices(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def n_triangulated(self) -> int:
        ...
    @property
    def offsets(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def removed_faces(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def repaired_faces(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
def orient_consistently(offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], n_vertices: typing.SupportsInt | typing.SupportsIndex) -> Orientation:
    ...
def orient_outward(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> Orientation:
    ...
def remove_degenerate_faces(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], area_tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> FaceRepair:
    ...
def remove_unreferenced_vertices(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> VertexRemap:
    ...
def triangulate(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], method: str = 'ear') -> FaceRepair:
    ...
def weld_vertices(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0, remove_degenerate: bool = False) -> VertexRemap:
    ...
