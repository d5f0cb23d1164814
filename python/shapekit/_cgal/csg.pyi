"""
Exact Booleans, exact solids, repair and self-intersection tests on CGAL (shapekit.csg).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
<<<<<<<< HEAD:python/shapekit/_cgal/__init__.pyi
from . import reconstruction
from . import remeshing
__all__: list[str] = ['ExactSolid', 'SLIVER_TOLERANCE', 'boolean', 'cgal_version', 'inspect_surface', 'reconstruction', 'remeshing', 'repair_for_boolean', 'self_intersecting_face_pairs']
========
__all__: list[str] = ['ExactSolid', 'SLIVER_TOLERANCE', 'boolean', 'cgal_version', 'inspect_surface', 'repair_for_boolean', 'self_intersecting_face_pairs']
>>>>>>>> h/csg3:python/shapekit/_cgal/csg.pyi
class ExactSolid:
    @staticmethod
    def from_mesh(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], name: str, check: bool = True, self_intersecting: str = 'refuse') -> ExactSolid:
        ...
    def __init__(self) -> None:
        ...
    def boolean(self, other: ExactSolid, op: str, engine: str = 'auto') -> ExactSolid:
        ...
    def to_arrays(self, verify: bool = True) -> tuple:
        ...
    def transformed(self, matrix: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> ExactSolid:
        ...
    def volume(self) -> float:
        ...
    @property
    def engine(self) -> str:
        ...
    @property
    def is_empty(self) -> bool:
        ...
    @property
    def is_manifold(self) -> bool:
        ...
    @property
    def n_faces(self) -> int:
        ...
def boolean(points_a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets_a: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices_a: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], points_b: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets_b: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices_b: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], op: str, engine: str = 'corefine', check: bool = True, self_intersecting: str = 'refuse') -> tuple:
    ...
def cgal_version() -> str:
    ...
def inspect_surface(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], relative_tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-10) -> tuple[float, tuple[numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32]], tuple[numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32]]]:
    ...
def repair_for_boolean(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], stitch: bool, orient: bool, remove_self_intersections: bool) -> tuple:
    ...
def self_intersecting_face_pairs(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> numpy.typing.NDArray[numpy.int32]:
    ...
SLIVER_TOLERANCE: float = 1e-10
