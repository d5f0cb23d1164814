"""Conversion to and from the mesh types of trimesh, meshio, Open3D and PyVista.

Every converter works on the mesh *as stored* (``mesh.vertices[:mesh.n_stored_vertices]`` and
``mesh.stored_faces()``, the same arrays :func:`shapekit.save` writes), so a non-manifold input
that shapekit split internally goes out exactly as it came in. The peer libraries are optional:
each converter imports its library on first use and raises ImportError naming the package.

What is copied. Building a :class:`shapekit.Mesh` from a peer's mesh copies its arrays once.
Going out, the vertex array handed to trimesh, meshio and PyVista is a zero-copy view on the
Mesh's own vertex array (float64, C-contiguous), so editing the peer's vertices edits the
shapekit mesh; pass ``copy=True`` for an independent array. Faces are always new arrays: trimesh and Open3D want an
(m, 3) triangle table (polygons are ear-clipped first, :func:`shapekit.repair.triangulate`),
meshio one block per face size, PyVista its own ``[n, i0, ..., n, ...]`` cell array. Open3D's
``Vector3dVector`` always copies (its C++ vector owns the memory).
"""

from __future__ import annotations

import importlib
from typing import Any, Dict, List, Tuple

import numpy as np

from .mesh import Mesh, mesh_arguments
from .repair import triangulate

__all__ = [
    "from_trimesh",
    "to_trimesh",
    "from_meshio",
    "meshio_arrays",
    "to_meshio",
    "from_open3d",
    "to_open3d",
    "from_pyvista",
    "to_pyvista",
    "MESHIO_FACE_ID",
]

#: meshio cell-data key holding each cell's face number, so a mixed-polygon mesh keeps its face order.
MESHIO_FACE_ID = "shapekit:face_id"
_MESHIO_SURFACE_CELLS = {"triangle": 3, "quad": 4}
# Per-vertex attributes carried as meshio point data / PyVista point arrays.
_POINT_ATTRIBUTES = ("vertex_normals", "vertex_colors")


def _require(module: str, package: str) -> Any:
    try:
        return importlib.import_module(module)
    except ImportError as error:
        raise ImportError(f"this conversion needs the '{package}' package (pip install {package})") from error


def _stored(mesh: Mesh, copy: bool) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    if not isinstance(mesh, Mesh):
        raise TypeError(f"expected a shapekit.Mesh, got {type(mesh).__name__}")
    vertices = mesh.vertices[: mesh.n_stored_vertices]
    offsets, indices = mesh.stored_faces()
    return (vertices.copy() if copy else vertices), np.asarray(offsets), np.asarray(indices)


def _triangles(mesh: Mesh, copy: bool) -> Tuple[np.ndarray, np.ndarray]:
    """(vertices, (m, 3) triangles) of the stored mesh; polygons ear-clipped."""
    vertices, offsets, indices = _stored(mesh, copy)
    sizes = np.diff(offsets)
    if len(sizes) and (sizes == 3).all():
        return vertices, indices.reshape(-1, 3)
    triangulated, _ = triangulate(mesh)  # works on the mesh as stored
    return vertices, np.asarray(triangulated.stored_faces()[1]).reshape(-1, 3)


def _point_attributes(mesh: Mesh) -> Dict[str, np.ndarray]:
    n = mesh.n_stored_vertices
    return {
        key: np.asarray(mesh.attributes[key])[:n]
        for key in _POINT_ATTRIBUTES
        if mesh.attributes.get(key) is not None and len(mesh.attributes[key]) >= n
    }


# ------------------------------------------------------------------------------ trimesh


@mesh_arguments("mesh")
def to_trimesh(mesh: Mesh, *, copy: bool = False) -> Any:
    """A ``trimesh.Trimesh`` with the stored vertices ((n, 3) float64, a view unless ``copy``)
    and (m, 3) triangles; polygons are ear-clipped (face numbers then change). trimesh's
    processing (merging, removing) is off, so vertex numbering is kept."""
    trimesh = _require("trimesh", "trimesh")
    vertices, triangles = _triangles(mesh, copy)
    kwargs: Dict[str, Any] = {}
    attributes = _point_attributes(mesh)
    if "vertex_colors" in attributes:
        kwargs["vertex_colors"] = attributes["vertex_colors"]
    if "vertex_normals" in attributes:
        kwargs["vertex_normals"] = attributes["vertex_normals"]
    return trimesh.Trimesh(vertices=vertices, faces=triangles, process=False, validate=False, **kwargs)


def from_trimesh(tm: Any, **mesh_options: Any) -> Mesh:
    """A Mesh from a ``trimesh.Trimesh`` (its vertices and faces, copied once).
    ``mesh_options`` go to :class:`shapekit.Mesh` (e.g. ``on_nonmanifold``)."""
    if not hasattr(tm, "vertices") or not hasattr(tm, "faces"):
        raise TypeError(f"expected a trimesh.Trimesh, got {type(tm).__name__}")
    return Mesh(np.asarray(tm.vertices, dtype=np.float64), np.asarray(tm.faces), **mesh_options)


# ------------------------------------------------------------------------------ meshio


@mesh_arguments("mesh")
def to_meshio(mesh: Mesh, *, copy: bool = False) -> Any:
    """A ``meshio.Mesh``: points are the stored vertices (a view unless ``copy``), faces go to one
    cell block per size (``triangle``, ``quad``, ``polygon`` for larger ones, in order of first
    appearance), each block's cell data ``shapekit:face_id`` giving the faces' numbers so that
    :func:`from_meshio` restores the order. Vertex normals and colours become point data."""
    meshio = _require("meshio", "meshio")
    vertices, offsets, indices = _stored(mesh, copy)
    sizes = np.diff(offsets)
    cells, face_ids = [], []
    _, first = np.unique(sizes, return_index=True)
    for size in sizes[np.sort(first)]:
        faces = np.flatnonzero(sizes == size)
        corners = offsets[faces][:, None] + np.arange(size)
        kind = {3: "triangle", 4: "quad"}.get(int(size), "polygon")
        cells.append((kind, indices[corners].astype(np.int64)))
        face_ids.append(faces.astype(np.int64))
    return meshio.Mesh(vertices, cells, point_data=_point_attributes(mesh), cell_data={MESHIO_FACE_ID: face_ids})


def from_meshio(m: Any, **mesh_options: Any) -> Mesh:
    """A Mesh from a ``meshio.Mesh`` (so from every format meshio reads: ``meshio.read(path)``).

    Surface cells (``triangle``, ``quad``, ``polygon``/``polygonN``) become faces, in block order
    or in the order of the ``shapekit:face_id`` cell data when present. Point and line cells are
    ignored; volume cells (tetra, hexahedron, ...) raise ValueError naming the cell type.
    Point data ``vertex_normals`` / ``vertex_colors`` go to ``mesh.attributes``."""
    points, offsets, flat, attributes = meshio_arrays(m)
    return Mesh(points, (offsets, flat), attributes=attributes, **mesh_options)


def meshio_arrays(m: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray, Dict[str, np.ndarray]]:
    """``(points, face_offsets, face_indices, point attributes)`` of a ``meshio.Mesh``, as
    :func:`from_meshio` reads it."""
    if not hasattr(m, "points") or not hasattr(m, "cells"):
        raise TypeError(f"expected a meshio.Mesh, got {type(m).__name__}")
    points = np.asarray(m.points, dtype=np.float64)
    if points.ndim == 2 and points.shape[1] == 2:  # planar meshes: z = 0
        points = np.column_stack([points, np.zeros(len(points))])
    blocks: List[np.ndarray] = []
    ids: List[np.ndarray] = []
    stored_ids = m.cell_data.get(MESHIO_FACE_ID) if getattr(m, "cell_data", None) else None
    for b, block in enumerate(m.cells):
        kind, data = block.type, np.asarray(block.data)
        if kind in _MESHIO_SURFACE_CELLS or kind.startswith("polygon"):
            blocks.append(data)
            if stored_ids is not None:
                ids.append(np.asarray(stored_ids[b], dtype=np.int64))
        elif kind not in ("vertex", "line", "line3"):
            raise ValueError(
                f"meshio cell block {b} has volume or unsupported cells '{kind}'; shapekit.Mesh holds "
                "surface polygons (triangle, quad, polygon) only"
            )
    sizes = (
        np.concatenate([np.full(len(d), d.shape[1], dtype=np.int64) for d in blocks])
        if blocks
        else np.zeros(0, np.int64)
    )
    flat = np.concatenate([d.reshape(-1) for d in blocks]) if blocks else np.zeros(0, np.int64)
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    if ids and len(ids) == len(blocks):
        order = np.concatenate(ids)
        if np.array_equal(np.sort(order), np.arange(len(order))):
            inverse = np.argsort(order, kind="stable")
            corners = np.concatenate([np.arange(offsets[f], offsets[f + 1]) for f in inverse]) if len(inverse) else flat
            flat, offsets = flat[corners], np.concatenate([[0], np.cumsum(sizes[inverse])])
    attributes = {
        key: np.asarray(m.point_data[key]) for key in _POINT_ATTRIBUTES if key in getattr(m, "point_data", {})
    }
    return points, offsets, flat, attributes


# ------------------------------------------------------------------------------ Open3D


@mesh_arguments("mesh")
def to_open3d(mesh: Mesh) -> Any:
    """An ``open3d.geometry.TriangleMesh`` (copies: Open3D's vectors own their memory);
    polygons are ear-clipped. Vertex normals and colours (scaled to [0, 1]) are carried."""
    o3d = _require("open3d", "open3d")
    vertices, triangles = _triangles(mesh, copy=False)
    # Open3D's vector constructors take writable buffers only, and a mesh's face arrays are
    # read-only: np.array copies (Open3D copies into its own storage anyway).
    out = o3d.geometry.TriangleMesh(
        o3d.utility.Vector3dVector(np.array(vertices, dtype=np.float64)),
        o3d.utility.Vector3iVector(np.array(triangles, dtype=np.int32)),
    )
    attributes = _point_attributes(mesh)
    if "vertex_normals" in attributes:
        out.vertex_normals = o3d.utility.Vector3dVector(np.asarray(attributes["vertex_normals"], dtype=np.float64))
    if "vertex_colors" in attributes:
        colours = np.asarray(attributes["vertex_colors"])[:, :3].astype(np.float64)
        out.vertex_colors = o3d.utility.Vector3dVector(colours / 255.0 if colours.max(initial=0) > 1 else colours)
    return out


def from_open3d(m: Any, **mesh_options: Any) -> Mesh:
    """A Mesh from an ``open3d.geometry.TriangleMesh`` (read through zero-copy numpy views of
    Open3D's vectors, then copied once)."""
    if not hasattr(m, "vertices") or not hasattr(m, "triangles"):
        raise TypeError(f"expected an open3d.geometry.TriangleMesh, got {type(m).__name__}")
    attributes = {}
    if m.has_vertex_normals():
        attributes["vertex_normals"] = np.asarray(m.vertex_normals).copy()
    if m.has_vertex_colors():
        attributes["vertex_colors"] = np.asarray(m.vertex_colors).copy()
    return Mesh(np.asarray(m.vertices), np.asarray(m.triangles), attributes=attributes, **mesh_options)


# ------------------------------------------------------------------------------ PyVista


@mesh_arguments("mesh")
def to_pyvista(mesh: Mesh, *, copy: bool = False) -> Any:
    """A ``pyvista.PolyData`` with polygons kept: points are the stored vertices (shared with
    VTK unless ``copy``), faces VTK's ``[n, i0, ..., n, ...]`` array (a new array). Vertex
    normals and colours become point arrays."""
    pv = _require("pyvista", "pyvista")
    vertices, offsets, indices = _stored(mesh, copy)
    sizes = np.diff(offsets)
    cells = np.empty(len(indices) + len(sizes), dtype=np.int64)
    starts = offsets[:-1] + np.arange(len(sizes))  # where each face's count goes
    cells[starts] = sizes
    mask = np.ones(len(cells), dtype=bool)
    mask[starts] = False
    cells[mask] = indices
    out = pv.PolyData(vertices, cells)
    for key, value in _point_attributes(mesh).items():
        out.point_data[key] = value
    return out


def from_pyvista(poly: Any, **mesh_options: Any) -> Mesh:
    """A Mesh from a ``pyvista.PolyData`` (its polygons; lines, vertices and strips ignored).
    VTK's offsets and connectivity arrays are read as zero-copy views (VTK 9), then copied
    once. Point arrays ``vertex_normals`` / ``vertex_colors`` are kept."""
    if not hasattr(poly, "points") or not hasattr(poly, "GetPolys"):
        raise TypeError(f"expected a pyvista.PolyData, got {type(poly).__name__}")
    from vtkmodules.util.numpy_support import vtk_to_numpy

    polys = poly.GetPolys()
    offsets = vtk_to_numpy(polys.GetOffsetsArray()).astype(np.int64)
    connectivity = vtk_to_numpy(polys.GetConnectivityArray()).astype(np.int64)
    attributes = {key: np.asarray(poly.point_data[key]) for key in _POINT_ATTRIBUTES if key in poly.point_data}
    return Mesh(
        np.asarray(poly.points, dtype=np.float64), (offsets, connectivity), attributes=attributes, **mesh_options
    )
