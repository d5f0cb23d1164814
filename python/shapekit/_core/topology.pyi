"""
The topology report of a mesh as stored (shapekit.topology).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['report']
def report(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: numpy.ndarray, indices: numpy.ndarray) -> dict:
    """
    Topology report of the mesh as stored: a dict with the fields of shapekit.topology.Topology.
    points (n, 3) float64; faces in CSR form (offsets (m + 1,), indices), int32.
    """
