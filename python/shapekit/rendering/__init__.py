"""Viewing and rendering: :class:`Camera`, the C++ z-buffer rasterizer, shading, PNG output.

Conventions
-----------
* Matrices come from :mod:`shapekit.transform` (column vectors, OpenGL clip space): the view
  matrix is ``look_at(position, target, up)``, the projection ``perspective(fov_y, ...)`` or
  ``orthographic(...)``, and ``viewport(width, height)`` maps NDC to pixels with row 0 at the
  top. Pixel ``(i, j)`` (column ``i``, row ``j``) covers ``[i, i+1) x [j, j+1)``; it is
  sampled at its centre.
* The depth buffer holds NDC depth ``z/w`` in ``[-1, 1]`` (near plane -1, far plane +1; the
  z-buffer compares it, smaller wins), ``inf`` where nothing was drawn. :meth:`Camera.linear_depth`
  turns it into distances along the view axis. The course text's z-buffer runs the other way:
  depth in ``[0, 1]``, 0 on the back (far) clipping plane and 1 on the front (near) one, the
  buffer cleared to 0 and a larger depth winning; :func:`unit_depth` (also
  ``RasterBuffers.unit_depth`` and ``RenderResult.unit_depth``) gives the buffer in that
  convention, ``(1 - z_ndc) / 2`` and 0 where nothing was drawn. Both pick the same surfaces.
* Front faces are counter-clockwise seen from the camera (the mesh convention: outward
  faces counter-clockwise seen from outside).

``shapekit.render(mesh, camera, ...)`` is :func:`render_mesh` (also ``render`` here and
``shapekit.render_mesh``).

The rasterizer (C++, ``cpp/src/render/zbuffer.cpp``): triangles are clipped in homogeneous clip space
before the divide, against the near plane ``z >= -w`` (a triangle crossing it is clipped into
one or two pieces, never dropped) and a guard band ``|x|, |y| <= 16 w`` far outside the image;
the far plane is a per-pixel test. Vertices are snapped to 1/256 pixel and the edge
functions are exact 64-bit integers with the top-left fill rule, so adjacent triangles leave
no gaps and draw no pixel twice. Depth is linear in screen space; attributes (colours,
normals, positions) are interpolated perspective-correctly. Work is split over 32x32 tiles
with TBB, each tile owning its pixels.
"""

from __future__ import annotations

# One module per concern, each importing only those before it in this order: camera, lights,
# material, helpers (mesh input), rasterizer, images (PNG and other files), shading, bsp, raytrace,
# wireframes, volume, points, mesh (render_mesh), notebook (picture, show).
from .bsp import BSPTree
from .camera import MAX_IMAGE_SIZE as MAX_IMAGE_SIZE
from .camera import Camera
from .helpers import _face_means as _face_means
from .helpers import back_faces, fan_triangulate
from .images import _png_bytes_zlib as _png_bytes_zlib
from .images import png_bytes, save_image, save_png
from .lights import DirectionalLight, Light, PointLight, three_point_lights
from .material import Material
from .mesh import ALGORITHMS, SHADINGS, RenderOptions, render_mesh
from .mesh import QUAD_INTERPOLATIONS as QUAD_INTERPOLATIONS
from .mesh import render as render
from .notebook import picture, show
from .points import render_points
from .rasterizer import SPLIT_PIXEL_FRACTION as SPLIT_PIXEL_FRACTION
from .rasterizer import TIE_DEPTH as TIE_DEPTH
from .rasterizer import RasterBuffers as RasterBuffers
from .rasterizer import rasterize, unit_depth, visibility_differences
from .raytrace import primary_rays
from .shading import SPECULAR_MODELS as SPECULAR_MODELS
from .shading import RenderResult, corner_normals
from .shading import _shade as _shade
from .volume import VOLUME_RENDER_MODES as VOLUME_RENDER_MODES
from .volume import VolumeRenderOptions, render_volume
from .wireframes import HIDDEN_LINES as HIDDEN_LINES
from .wireframes import WireframeOptions, wireframe

__all__ = [
    "Camera",
    "DirectionalLight",
    "PointLight",
    "Light",
    "Material",
    "RenderResult",
    "RenderOptions",
    "render_mesh",
    "rasterize",
    "BSPTree",
    "unit_depth",
    "corner_normals",
    "three_point_lights",
    "render_points",
    "picture",
    "wireframe",
    "WireframeOptions",
    "render_volume",
    "VolumeRenderOptions",
    "save_image",
    "ALGORITHMS",
    "SHADINGS",
    "visibility_differences",
    "primary_rays",
    "show",
    "png_bytes",
    "back_faces",
    "fan_triangulate",
    "save_png",
]
