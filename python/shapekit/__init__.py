"""shapekit: geometric object modeling with a C++ core.

Half-edge polygon meshes and their topology, file I/O, the textbook mesh data structures,
repair, transforms, exact geometry on CGAL, subdivision, volumes and level sets, ray queries,
rendering and 2D rasterization, parametric curves and surfaces, fractals, point clouds, mesh
processing and levels of detail, and animation, on one core. numpy arrays in and out:
coordinates float64, indices int32.
"""

from . import (
    animate,
    csg,
    curves,
    fractals,
    graph,
    implicit,
    octree,
    pointcloud,
    polygons,
    primitives,
    processing,
    raster,
    rays,
    rendering,
    repair,
    structures,
    subdivision,
    surfaces,
    transform,
    viewer,
    volume,
)
from ._core import library_versions
from ._core import version as _core_version
from .checked import checked, is_checked
from .csg import difference, intersection, symmetric_difference, union
from .errors import CheckError, MeshFormatError, NonManifoldError
from .io import load, read_arrays, save
from .mesh import Csr, Halfedges, Mesh, MeshLike, SplitReport, as_mesh, concatenate
from .pointcloud import PointCloud
from .rays import RayScene
from .rendering import BSPTree, Camera, DirectionalLight, PointLight, render, render_mesh, save_png, show
from .subdivision import subdivide
from .topology import Topology
from .viewer import Viewer, view
from .volume import Volume

# Written once, in cmake/shapekit_version.cmake; the core reports the version it was built as.
__version__: str = _core_version()

__all__ = [
    # classes and functions
    "BSPTree",
    "Camera",
    "CheckError",
    "Csr",
    "DirectionalLight",
    "Halfedges",
    "Mesh",
    "MeshFormatError",
    "MeshLike",
    "NonManifoldError",
    "PointCloud",
    "PointLight",
    "RayScene",
    "SplitReport",
    "Topology",
    "Volume",
    "checked",
    "is_checked",
    "library_versions",
    "load",
    "read_arrays",
    "render",
    "render_mesh",
    "save",
    "save_png",
    "show",
    "subdivide",
    "union",
    "difference",
    "intersection",
    "symmetric_difference",
    "as_mesh",
    "concatenate",
    "Viewer",
    "view",
    # modules, one per area
    "animate",
    "csg",
    "curves",
    "fractals",
    "graph",
    "implicit",
    "octree",
    "pointcloud",
    "polygons",
    "primitives",
    "processing",
    "raster",
    "rays",
    "rendering",
    "repair",
    "structures",
    "subdivision",
    "surfaces",
    "transform",
    "viewer",
    "volume",
]
