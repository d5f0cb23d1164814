"""
Decimation and smoothing (shapekit/processing.hpp).
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import shapekit._core.mesh
import typing
__all__: list[str] = ['decimate_levels', 'minimum_face_count', 'quadric_collapse_trace', 'smooth']
def decimate_levels(mesh: shapekit._core.mesh.HalfEdgeMesh, targets: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], max_error: typing.SupportsFloat | typing.SupportsIndex, lock_boundary: bool, feature_angle: typing.SupportsFloat | typing.SupportsIndex, max_normal_deviation: typing.SupportsFloat | typing.SupportsIndex, min_aspect_ratio: typing.SupportsFloat | typing.SupportsIndex, method: str, random_samples: typing.SupportsInt | typing.SupportsIndex, parallel: bool = True) -> tuple[int, list]:
    ...
def minimum_face_count(mesh: shapekit._core.mesh.HalfEdgeMesh, lock_boundary: bool) -> int:
    ...
def quadric_collapse_trace(mesh: shapekit._core.mesh.HalfEdgeMesh, count: typing.SupportsInt | typing.SupportsIndex, max_error: typing.SupportsFloat | typing.SupportsIndex, lock_boundary: bool, feature_angle: typing.SupportsFloat | typing.SupportsIndex, max_normal_deviation: typing.SupportsFloat | typing.SupportsIndex) -> tuple[numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
    ...
def smooth(mesh: shapekit._core.mesh.HalfEdgeMesh, iterations: typing.SupportsInt | typing.SupportsIndex, lambda_: typing.SupportsFloat | typing.SupportsIndex, mu: typing.SupportsFloat | typing.SupportsIndex, weights: str, fix_boundary: bool) -> numpy.typing.NDArray[numpy.float64]:
    ...
