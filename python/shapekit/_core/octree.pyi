"""
Linear octrees of Morton-coded cells (shapekit.octree).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['contains', 'demorton', 'dense', 'difference', 'from_points', 'intersection', 'morton', 'normalized', 'refine', 'sample_points', 'union']
def contains(levels: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], depth: typing.SupportsInt | typing.SupportsIndex, origin: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], size: typing.SupportsFloat | typing.SupportsIndex, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.uint8]:
    """
    (n,) uint8: 1 where a point lies in a cell.
    """
def demorton(codes: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64]) -> numpy.typing.NDArray[numpy.int64]:
    """
    (n, 3) int64 cell coordinates of Morton codes.
    """
def dense(levels: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], depth: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.uint8]:
    """
    (2^depth,)*3 uint8 occupancy of the finest cells.
    """
def difference(levels_a: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes_a: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], levels_b: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes_b: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], depth: typing.SupportsInt | typing.SupportsIndex) -> tuple:
    """
    The merged cells of a outside b.
    """
def from_points(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], origin: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], size: typing.SupportsFloat | typing.SupportsIndex, depth: typing.SupportsInt | typing.SupportsIndex) -> tuple:
    """
    (levels, codes) of the finest cells holding the points, merged.
    """
def intersection(levels_a: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes_a: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], levels_b: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes_b: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], depth: typing.SupportsInt | typing.SupportsIndex) -> tuple:
    """
    The merged cells of both sets.
    """
def morton(ijk: typing.Annotated[numpy.typing.ArrayLike, numpy.int64]) -> numpy.typing.NDArray[numpy.uint64]:
    """
    (n,) uint64 Morton codes of (n, 3) cell coordinates.
    """
def normalized(levels: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], depth: typing.SupportsInt | typing.SupportsIndex) -> tuple:
    """
    (levels, codes) sorted, unique, covered cells dropped, eight full siblings merged.
    """
def refine(codes: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], level: typing.SupportsInt | typing.SupportsIndex, depth: typing.SupportsInt | typing.SupportsIndex, size: typing.SupportsFloat | typing.SupportsIndex, centre: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], corners: typing.Any, lipschitz: typing.SupportsFloat | typing.SupportsIndex) -> tuple[numpy.typing.NDArray[numpy.uint64], numpy.typing.NDArray[numpy.uint64]]:
    """
    (full codes at level, children codes at level + 1) of one build step.
    """
def sample_points(codes: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], level: typing.SupportsInt | typing.SupportsIndex, origin: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], size: typing.SupportsFloat | typing.SupportsIndex, corners: bool) -> numpy.typing.NDArray[numpy.float64]:
    """
    Cell centres (n, 3), or with corners their eight corners (8n, 3).
    """
def union(levels_a: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes_a: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], levels_b: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes_b: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], depth: typing.SupportsInt | typing.SupportsIndex) -> tuple:
    """
    The merged cells of either set.
    """
