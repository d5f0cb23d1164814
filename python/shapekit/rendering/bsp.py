"""The :class:`BSPTree` painter: a mesh's faces in a BSP tree built once in C++, painted back to front
for any camera."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _checks, _core
from .camera import Camera
from .helpers import _as_mesh, _check_vertices, fan_triangulate
from .rasterizer import RasterBuffers


class BSPTree:
    """A BSP tree of a mesh's (fan-triangulated) faces, built once in C++ (world space).

    Each node holds a triangle's plane and the pieces lying in it; triangles crossing a plane
    are split into convex pieces. ``render(mesh, camera, algorithm="bsp", bsp=tree)`` paints
    the pieces back to front for any camera without rebuilding. ``n_pieces``, ``n_nodes``,
    ``splits`` and ``depth`` describe the tree. Build O(n^2) worst case (a convex mesh gives
    a chain), O(n log n) for scenes that split well; each traversal O(pieces)."""

    def __init__(self, mesh: Any) -> None:
        m = _as_mesh(mesh)
        self.vertices = np.ascontiguousarray(m.vertices, dtype=np.float64)
        _check_vertices(self.vertices)
        self.triangles, self.face_id = fan_triangulate(m.face_offsets, m.face_indices)
        self._tree = _core.render.BspTree(self.vertices, self.triangles)

    n_pieces = property(lambda self: self._tree.n_pieces)
    n_nodes = property(lambda self: self._tree.n_nodes)
    splits = property(lambda self: self._tree.splits)
    depth = property(lambda self: self._tree.depth)

    @staticmethod
    def eye(camera: Camera) -> np.ndarray:
        """The homogeneous viewpoint: (position, 1), or (-view direction, 0) for orthographic."""
        return np.append(-camera.forward, 0.0) if camera.orthographic else np.append(camera.position, 1.0)

    def back_to_front(self, camera: Camera) -> np.ndarray:
        """(pieces,) piece indices in painting order for ``camera``."""
        return self._tree.back_to_front(self.eye(camera))

    def rasterize(self, camera: Camera, attributes: Any = None, cull_backfaces: bool = True) -> RasterBuffers:
        """Paint the pieces back to front (attributes: (n_vertices, k) per-vertex values).
        Checked mode compares with the numpy z-buffer like :func:`rasterize` (split lines
        may differ on at most 0.2% of the covered pixels)."""
        attr = (
            None if attributes is None else np.ascontiguousarray(attributes, np.float32).reshape(len(self.vertices), -1)
        )
        out = self._tree.render(
            np.ascontiguousarray(camera.clip_matrix),
            self.eye(camera),
            self.face_id,
            attr,
            camera.width,
            camera.height,
            cull_backfaces,
        )
        result = RasterBuffers.from_core(out)
        return _checks.rendering.bsp_rasterize(
            result, self.vertices, self.triangles, self.face_id, camera, attr, cull_backfaces
        )
