"""
shapekit's C++ core (OpenMesh, OpenSubdiv, OpenVDB, Embree, TBB). Use the shapekit package, not this.
"""
from __future__ import annotations
import typing
from . import mesh
from . import io
from . import repair
from . import topology
from . import structures
from . import subdivision
from . import rays
from . import volume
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
__all__: list[str] = ['ProgressScope', 'animation', 'curves', 'fractals', 'graph', 'io', 'library_versions', 'mesh', 'octree', 'pointcloud', 'polygons', 'processing', 'raster', 'rays', 'render', 'repair', 'structures', 'subdivision', 'surfaces', 'topology', 'version', 'volume']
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
def library_versions() -> list[tuple[str, str]]:
    """
    {name: version} of the libraries the core was built with.
    """
def version() -> str:
    """
    shapekit's version, as the core was built.
    """
