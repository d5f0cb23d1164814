"""
Surface reconstruction from point clouds (shapekit.pointcloud.PointCloud.reconstruct).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['PoissonResult', 'advancing_front_reconstruction', 'poisson_reconstruction']
class PoissonResult:
    """
    A Poisson surface: points (v, 3) float64, faces in CSR form (face_offsets, face_indices, int32); seconds, (phase, wall-clock seconds) in order (spacing, refinement, assembly, solve, contouring); the conjugate-gradient iterations, the Delaunay triangulation's vertex count, the average spacing used (world units) and the marching-cubes voxel size (None for the surface mesher).
    """
    @property
    def average_spacing(self) -> float:
        ...
    @property
    def face_indices(self) -> numpy.ndarray:
        ...
    @property
    def face_offsets(self) -> numpy.ndarray:
        ...
    @property
    def points(self) -> numpy.ndarray:
        ...
    @property
    def seconds(self) -> list[tuple[str, float]]:
        ...
    @property
    def solver_iterations(self) -> int:
        ...
    @property
    def triangulation_vertices(self) -> int:
        ...
    @property
    def voxel_size(self) -> float | None:
        ...
def advancing_front_reconstruction(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], radius_ratio_bound: typing.SupportsFloat | typing.SupportsIndex = 5.0, beta: typing.SupportsFloat | typing.SupportsIndex = 0.52) -> tuple:
    ...
def poisson_reconstruction(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], normals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], spacing: typing.SupportsFloat | typing.SupportsIndex = 0.0, mesher: str = 'marching_cubes', voxel_size: typing.SupportsFloat | typing.SupportsIndex = 0.0, solver_tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-06) -> PoissonResult:
    ...
