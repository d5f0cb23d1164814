"""Type aliases shared by the facade: array shapes and dtypes, and the string options.

The array aliases say the dtype; the shape is in the alias's name and docstrings (numpy's types
do not carry shapes). Each ``Literal`` lists the values its function accepts at run time, and
``tests/test_types.py`` checks them against the tuples the functions validate with."""

from __future__ import annotations

from typing import Callable, Literal, Optional

import numpy as np
import numpy.typing as npt

from ._files import PathLike  # str, bytes or an os.PathLike

__all__ = [
    "PathLike",
    "FloatArray",
    "IndexArray",
    "Points",
    "Vectors",
    "Matrix4",
    "Image",
    "ArrayLike",
    "OnNonManifold",
    "MeshFormat",
    "SubdivisionScheme",
    "NormalWeighting",
    "Shading",
    "RenderAlgorithm",
    "DecimationMethod",
    "SmoothingWeights",
    "NormalEstimation",
    "Reconstruction",
    "LineAlgorithm",
    "FillMethod",
    "ProgressCallback",
]

FloatArray = npt.NDArray[np.float64]
"""float64 array of any shape."""
IndexArray = npt.NDArray[np.int32]
"""int32 array of vertex, face or edge indices (the core's index type)."""
Points = FloatArray
"""(n, 3) float64 coordinates."""
Vectors = FloatArray
"""(n, 3) float64 directions or normals."""
Matrix4 = FloatArray
"""(4, 4) float64 transform acting on column vectors."""
Image = npt.NDArray[np.generic]
"""(H, W) or (H, W, C) image, uint8 unless the function says otherwise."""
ArrayLike = npt.ArrayLike
"""Anything numpy converts to an array."""

OnNonManifold = Literal["split", "raise"]
"""What a Mesh does with input its half-edge structure cannot hold."""
MeshFormat = Literal["obj", "off", "stl", "ply"]
"""The formats shapekit reads and writes itself (meshio adds the others)."""
SubdivisionScheme = Literal["catmull-clark", "loop", "bilinear", "midpoint", "sqrt3", "butterfly", "doo-sabin"]
"""``shapekit.subdivide`` schemes: OpenSubdiv's three, then OpenMesh's and shapekit's own."""
NormalWeighting = Literal["unweighted", "area", "angle"]
"""How ``Mesh.vertex_normals`` weighs the faces around a vertex."""
Shading = Literal["flat", "gouraud", "phong"]
"""Shading models of ``shapekit.render``."""
RenderAlgorithm = Literal["zbuffer", "abuffer", "scanline", "painter", "bsp", "warnock", "raytrace"]
"""Visible-surface algorithms of ``shapekit.render``."""
SpecularModel = Literal["blinn", "phong"]
"""Highlights of ``shapekit.render``: Blinn's half vector or Phong's reflection vector."""
QuadInterpolation = Literal["triangles", "bilinear"]
"""How ``shapekit.render`` interpolates over quads: over their two triangles or bilinearly."""
HiddenLines = Literal["remove", "dashed", "show"]
"""What ``rendering.wireframe`` does with hidden edges."""
VolumeRenderMode = Literal["surface", "emission"]
"""``rendering.render_volume``: a level set's surface or emission-absorption densities."""
DecimationMethod = Literal["quadric", "openmesh", "heap", "multiple-choice"]
"""``processing.decimate`` methods."""
SmoothingWeights = Literal["uniform", "cotangent"]
"""Edge weights of Laplacian and Taubin smoothing."""
NormalEstimation = Literal["pca", "jet"]
"""``PointCloud.estimate_normals`` methods."""
Reconstruction = Literal["poisson", "advancing_front", "level_set"]
"""``pointcloud.reconstruct`` methods."""
LineAlgorithm = Literal["bresenham", "dda"]
"""``raster`` line algorithms."""
FillMethod = Literal["span", "queue"]
"""``raster`` flood and boundary fill methods."""
SelfIntersecting = Literal["refuse", "autorefine"]
"""What the exact Booleans do with an operand whose triangles intersect each other."""

ProgressCallback = Callable[[float], Optional[bool]]
"""The ``progress=`` argument of long operations: called with the fraction done (0 to 1); returning
False (not None) cancels the operation with :class:`shapekit.errors.Cancelled`."""
