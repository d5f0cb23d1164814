"""
Parametric surfaces (shapekit.surfaces).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['basis_patches', 'bspline']
def basis_patches(basis_u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], basis_v: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], patches: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], patch_id: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], v: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], order: typing.SupportsInt | typing.SupportsIndex = 0) -> numpy.typing.NDArray[numpy.float64]:
    ...
def bspline(degree_u: typing.SupportsInt | typing.SupportsIndex, degree_v: typing.SupportsInt | typing.SupportsIndex, knots_u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], knots_v: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], control: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], weights: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], v: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], grid: bool = False, order: typing.SupportsInt | typing.SupportsIndex = 0) -> numpy.typing.NDArray[numpy.float64]:
    ...
