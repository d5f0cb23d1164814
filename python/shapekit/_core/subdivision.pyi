"""
Uniform subdivision and limit evaluation on OpenSubdiv (shapekit.subdivision).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Result', 'estimate_subdivided_faces', 'evaluate_limit', 'subdivide', 'subdivide_extra']
class Result:
    """
    A refined mesh: vertices (n, 3) float64, faces in CSR form (face_offsets, face_indices, int32); vertex_data (n, k), fvar_indices / fvar_values and the limit_points / limit_du / limit_dv (n, 3) are None unless asked for.
    """
    @property
    def face_indices(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def face_offsets(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def fvar_indices(self) -> numpy.typing.NDArray[numpy.int32] | None:
        ...
    @property
    def fvar_values(self) -> numpy.typing.NDArray[numpy.float64] | None:
        ...
    @property
    def limit_du(self) -> numpy.typing.NDArray[numpy.float64] | None:
        ...
    @property
    def limit_dv(self) -> numpy.typing.NDArray[numpy.float64] | None:
        ...
    @property
    def limit_points(self) -> numpy.typing.NDArray[numpy.float64] | None:
        ...
    @property
    def vertex_data(self) -> numpy.typing.NDArray[numpy.float64] | None:
        ...
    @property
    def vertices(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
def estimate_subdivided_faces(offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], scheme: str, levels: typing.SupportsInt | typing.SupportsIndex) -> int:
    ...
def evaluate_limit(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], scheme: str, boundary: str, face_varying: str, triangle_rule: str, crease_method: str, crease_vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], crease_sharpness: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], corner_vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], corner_sharpness: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], holes: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], faces: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], subfaces: typing.Any, uv: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], isolation_level: typing.SupportsInt | typing.SupportsIndex = 6) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
    """
    Limit surface positions and derivatives at (face, u, v) (use shapekit.subdivision.evaluate_limit).
    """
def subdivide(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], scheme: str, levels: typing.SupportsInt | typing.SupportsIndex, boundary: str, face_varying: str, triangle_rule: str, crease_method: str, crease_vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], crease_sharpness: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], corner_vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], corner_sharpness: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], holes: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], vertex_data: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, fvar_indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32] | None = None, fvar_values: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, limit: bool = False) -> Result:
    """
    Uniform subdivision on OpenSubdiv Far (use shapekit.subdivide).
    """
def subdivide_extra(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], scheme: str, levels: typing.SupportsInt | typing.SupportsIndex) -> Result:
    ...
