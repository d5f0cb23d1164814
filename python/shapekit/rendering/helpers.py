"""Mesh input of the renderers: fan triangulation, mesh conversion with finite vertices, back faces,
per-face means of vertex values."""

from __future__ import annotations

from typing import Any, Optional, Tuple

import numpy as np

from .._faces import fan_triangles
from ..mesh import as_mesh
from .camera import Camera, _vec3


def fan_triangulate(offsets: np.ndarray, indices: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Triangles ``(corner 0, i, i + 1)`` of every polygon of a CSR face list.

    Returns (m, 3) int32 vertex indices and (m,) int32 face ids (the polygon each came from)."""
    tris, face = fan_triangles(offsets, indices)
    return tris.astype(np.int32), face.astype(np.int32)


def _as_mesh(mesh: Any) -> Any:
    """A shapekit.Mesh as is; any other mesh-like value converted (:func:`shapekit.mesh.as_mesh`)."""
    if isinstance(mesh, (tuple, list)) and len(mesh) == 2:
        v = np.asarray(mesh[0], dtype=np.float64)
        if v.ndim == 2 and v.shape[1] == 3:
            _check_vertices(v)
    return as_mesh(mesh)


def back_faces(mesh: Any, camera: Camera) -> np.ndarray:
    """(n_faces,) bool: the seeds' back-face test, ``V . N > 0`` is a back face.

    ``N`` is the face normal (Newell), ``V`` the viewing vector from the eye to the face's
    first corner (perspective) or the view direction (orthographic). It agrees with the
    rasterizer's screen-space winding test for faces in front of the camera."""
    m = _as_mesh(mesh)
    v, off, idx = np.asarray(m.vertices), m.face_offsets, m.face_indices
    first = v[idx[off[:-1]]]
    view = np.broadcast_to(camera.forward, first.shape) if camera.orthographic else first - camera.position
    back: np.ndarray = np.einsum("ij,ij->i", view, m.face_normals()) > 0
    return back


def _face_means(values: np.ndarray, off: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """(n_faces, c) mean of per-vertex ``values`` over each face's corners."""
    sizes: np.ndarray = np.diff(np.asarray(off, dtype=np.int64))
    if len(sizes) and (sizes == sizes[0]).all():
        k = int(sizes[0])
        corners = values[idx].reshape(len(sizes), k, -1)
        total = corners[:, 0].copy()
        for c in range(1, k):
            total += corners[:, c]
        mean: np.ndarray = total / k
        return mean
    face_of = np.repeat(np.arange(len(sizes)), sizes)
    corner = values[idx]
    out = np.stack([np.bincount(face_of, corner[:, c], minlength=len(sizes)) for c in range(corner.shape[1])], 1)
    means: np.ndarray = out / np.maximum(sizes, 1)[:, None]
    return means


def _check_vertices(v: np.ndarray) -> None:
    if np.isfinite(v).all():
        return
    bad = np.flatnonzero(~np.all(np.isfinite(v), axis=1))
    if bad.size:
        raise ValueError(f"vertex {int(bad[0])} is not finite: {v[bad[0]].tolist()}")


def _base_colors(mesh: Any, v: np.ndarray, color: Any) -> Tuple[Optional[np.ndarray], np.ndarray]:
    """(per-vertex colours or None, (n, 3) base colour per vertex)."""
    colors = getattr(mesh, "attributes", {}).get("vertex_colors")
    if colors is not None:
        colors = np.asarray(colors, dtype=np.float64)[:, :3]
        if colors.max(initial=0.0) > 1.0:
            colors = colors / 255.0
        if len(colors) != len(v):
            colors = None
    base_v = np.broadcast_to(_vec3(color, "color"), v.shape) if colors is None else colors
    return colors, base_v
