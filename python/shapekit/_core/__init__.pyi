"""
shapekit's C++ core (OpenMesh, OpenSubdiv, OpenVDB, Embree, TBB). Use the shapekit package, not this.
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
from . import mesh
from . import io
from . import repair
from . import topology
from . import structures
from . import subdivision
from . import rays
from . import render
from . import curves
from . import surfaces
from . import fractals
from . import raster
from . import pointcloud
from . import processing
from . import graph
from . import polygons
from . import animation
from . import octree
__all__: list[str] = ['ProgressScope', 'Volume', 'animation', 'curves', 'fractals', 'graph', 'io', 'library_versions', 'marching_cubes', 'mesh', 'octree', 'pointcloud', 'polygons', 'processing', 'raster', 'rays', 'render', 'repair', 'structures', 'subdivision', 'surface_voxels', 'surfaces', 'topology', 'version']
class ProgressScope:
    """
    Reports the fraction done of the core calls made inside it to a Python callable (shapekit._progress.operation; not for direct use).
    """
    def __enter__(self) -> ProgressScope:
        ...
    def __exit__(self, arg0: typing.Any, arg1: typing.Any, arg2: typing.Any) -> bool:
        ...
    def __init__(self, callback: typing.Any, interval: typing.SupportsFloat | typing.SupportsIndex = 0.1) -> None:
        ...
    def stage(self, begin: typing.SupportsFloat | typing.SupportsIndex, end: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        The part [begin, end] of the fraction the next core calls fill.
        """
    @property
    def fraction(self) -> float:
        """
        The fraction done so far, 0 to 1.
        """
class Volume:
    @staticmethod
    def csg(a: Volume, b: Volume, op: str) -> Volume:
        ...
    @staticmethod
    def grid_names(path: bytes | str) -> list[str]:
        ...
    @staticmethod
    def mesh_to_coverage(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], voxel_size: typing.SupportsFloat | typing.SupportsIndex, supersample: typing.SupportsInt | typing.SupportsIndex) -> Volume:
        ...
    @staticmethod
    def mesh_to_exact_level_set(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], voxel_size: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex) -> Volume:
        ...
    @staticmethod
    def mesh_to_level_set(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], voxel_size: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex, renormalize: bool = True, remove_intersecting: bool = True) -> Volume:
        ...
    @staticmethod
    def mesh_to_occupancy(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], voxel_size: typing.SupportsFloat | typing.SupportsIndex) -> Volume:
        ...
    @staticmethod
    def mesh_to_unsigned_distance(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], voxel_size: typing.SupportsFloat | typing.SupportsIndex, band_width: typing.SupportsFloat | typing.SupportsIndex) -> Volume:
        ...
    @staticmethod
    def points_to_level_set(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], radii: typing.Any, radius: typing.SupportsFloat | typing.SupportsIndex, voxel_size: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex) -> Volume:
        ...
    @staticmethod
    def read(path: bytes | str, name: str) -> Volume:
        ...
    @staticmethod
    def sphere(radius: typing.SupportsFloat | typing.SupportsIndex, center: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"], voxel_size: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex) -> Volume:
        ...
    def __init__(self, voxel_size: typing.SupportsFloat | typing.SupportsIndex, origin: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"], background: typing.SupportsFloat | typing.SupportsIndex, grid_class: str, dtype: str = 'float') -> None:
        ...
    def active_voxels(self) -> tuple[numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.float32]]:
        ...
    def converted(self, dtype: str) -> Volume:
        ...
    def copy(self) -> Volume:
        ...
    def finalize_level_set(self) -> None:
        ...
    def index_bbox(self) -> typing.Any:
        ...
    def insert_dense(self, values: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], index_min: typing.Annotated[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], "FixedSize(3)"], tolerance: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def insert_dense_bytes(self, values: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], index_min: typing.Annotated[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], "FixedSize(3)"]) -> None:
        ...
    def intersect_rays(self, origins: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], directions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        ...
    def marching_cubes(self, isovalue: typing.SupportsFloat | typing.SupportsIndex) -> tuple:
        ...
    def morph(self, target: Volume, time: typing.SupportsFloat | typing.SupportsIndex) -> int:
        ...
    def offset(self, distance: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def renormalize(self) -> None:
        ...
    def sample(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        ...
    def smooth(self, filter: str, width: typing.SupportsInt | typing.SupportsIndex, iterations: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def to_dense(self, index_min: typing.Annotated[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], "FixedSize(3)"], dims: typing.Annotated[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], "FixedSize(3)"]) -> numpy.typing.NDArray[numpy.float32]:
        ...
    def to_dense_bytes(self, index_min: typing.Annotated[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], "FixedSize(3)"], dims: typing.Annotated[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], "FixedSize(3)"]) -> numpy.typing.NDArray[numpy.uint8]:
        ...
    def to_mesh(self, isovalue: typing.SupportsFloat | typing.SupportsIndex, adaptivity: typing.SupportsFloat | typing.SupportsIndex) -> tuple:
        ...
    def values_at(self, ijk: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> numpy.typing.NDArray[numpy.float32]:
        ...
    def write(self, path: bytes | str, name: str) -> None:
        ...
    @property
    def active_voxel_count(self) -> int:
        ...
    @property
    def background(self) -> float:
        ...
    @property
    def dense_bytes(self) -> int:
        ...
    @property
    def dtype(self) -> str:
        ...
    @property
    def grid_class(self) -> str:
        ...
    @property
    def leaf_count(self) -> int:
        ...
    @property
    def memory_bytes(self) -> int:
        ...
    @property
    def origin(self) -> typing.Annotated[list[float], "FixedSize(3)"]:
        ...
    @property
    def voxel_size(self) -> float:
        ...
def library_versions() -> list[tuple[str, str]]:
    """
    {name: version} of the libraries the core was built with.
    """
def marching_cubes(values: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], isovalue: typing.SupportsFloat | typing.SupportsIndex, voxel_size: typing.SupportsFloat | typing.SupportsIndex, origin: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"]) -> tuple:
    ...
def surface_voxels(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], voxel_size: typing.SupportsFloat | typing.SupportsIndex, origin: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"]) -> numpy.typing.NDArray[numpy.int32]:
    ...
def version() -> str:
    """
    shapekit's version, as the core was built.
    """
