"""
shapekit's CGAL code (GPL-3.0-or-later). Use shapekit.csg and the other facades, not this.
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
from . import csg
__all__: list[str] = ['advancing_front_reconstruction', 'csg', 'fill_holes', 'isotropic_remesh', 'poisson_reconstruction']
def advancing_front_reconstruction(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], radius_ratio_bound: typing.SupportsFloat | typing.SupportsIndex = 5.0, beta: typing.SupportsFloat | typing.SupportsIndex = 0.52) -> tuple:
    ...
def fill_holes(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], max_hole_edges: typing.SupportsInt | typing.SupportsIndex, refine: bool, fair: bool) -> tuple[numpy.typing.NDArray[numpy.float64], tuple, numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32]]:
    ...
def isotropic_remesh(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], target_edge_length: typing.SupportsFloat | typing.SupportsIndex, iterations: typing.SupportsInt | typing.SupportsIndex, protect_boundary: bool) -> tuple[numpy.typing.NDArray[numpy.float64], tuple]:
    ...
def poisson_reconstruction(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], normals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], spacing: typing.SupportsFloat | typing.SupportsIndex = 0.0, mesher: str = 'marching_cubes', voxel_size: typing.SupportsFloat | typing.SupportsIndex = 0.0, solver_tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-06) -> tuple[numpy.typing.NDArray[numpy.float64], tuple, dict]:
    ...
