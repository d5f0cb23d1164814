"""The half-edge polygon mesh, :class:`Mesh`, on OpenMesh's PolyMesh (C++).

Index arrays coming out are int32 (the core's index type); coordinates are float64. A Mesh's
connectivity is fixed once built: operations that change it (repair, subdivision, ...) return
a new Mesh. Vertex positions can be edited in place through the ``vertices`` view.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any, Dict, NamedTuple, Optional

import numpy as np

from . import _core
from ._faces import as_csr, as_vertices
from .checked import array_differences, verify
from .reference import mesh as _reference

_INDEX_LIMIT = np.iinfo(np.int32).max
# Attributes with one row per stored vertex; vertex copies made by a split inherit their row.
_PER_VERTEX_ATTRIBUTES = ("vertex_normals", "vertex_colors", "vertex_texcoords", "source_vertex")


class Csr(NamedTuple):
    """A ragged table in compressed sparse row form: row ``r`` is ``indices[offsets[r]:offsets[r+1]]``.

    ``offsets`` has shape (rows + 1,), both arrays are int32."""

    offsets: np.ndarray
    indices: np.ndarray

    def row(self, r: int) -> np.ndarray:
        """Entries of row ``r``."""
        return self.indices[self.offsets[r]:self.offsets[r + 1]]

    @property
    def lengths(self) -> np.ndarray:
        """(rows,) number of entries in each row."""
        return np.diff(self.offsets)

    def to_lists(self) -> list:
        """Rows as Python lists (for small tables and printing)."""
        return [self.row(r).tolist() for r in range(len(self.offsets) - 1)]


@dataclass(frozen=True)
class SplitReport:
    """What building the half-edge structure changed so that the input fits it.

    ``source_vertex`` (k,) int32: vertex ``n_stored_vertices + i`` is a copy of stored vertex
    ``source_vertex[i]``. ``cut_edges`` (c, 2) int32: stored edges (sorted pairs) whose faces
    could not share them: more than two faces, or two faces wound the same way along it.
    ``detached_faces`` (d,) int32: faces that got private copies of all their corners
    (faces repeating a vertex). An empty report means the mesh was stored as given."""

    source_vertex: np.ndarray
    cut_edges: np.ndarray
    detached_faces: np.ndarray

    @property
    def split_vertices(self) -> np.ndarray:
        """Sorted stored vertices that have at least one copy."""
        return np.unique(self.source_vertex)

    def __bool__(self) -> bool:
        return bool(len(self.source_vertex))

    def summary(self) -> str:
        return (f"vertices split: {len(self.split_vertices)} ({len(self.source_vertex)} extra copies), "
                f"edges cut: {len(self.cut_edges)}, faces detached: {len(self.detached_faces)}")


@dataclass(frozen=True)
class Halfedges:
    """Half-edge connectivity as arrays of shape (n_halfedges,), int32; -1 where absent.

    Half-edges ``h`` and ``h ^ 1`` are opposite and form edge ``h // 2``; ``face`` is -1 on the
    boundary; ``next``/``prev`` walk a face (or a boundary loop) counter-clockwise."""

    to_vertex: np.ndarray
    from_vertex: np.ndarray
    next: np.ndarray
    prev: np.ndarray
    opposite: np.ndarray
    face: np.ndarray
    edge: np.ndarray


class Mesh:
    """A polygon mesh (triangles, quads, n-gons) on a half-edge structure.

    ``vertices``: (n, 3) array of float64 coordinates. ``faces``: an (m, k) integer array, a list
    of polygons of any sizes, or a CSR tuple ``(offsets, indices)``; corners counter-clockwise
    seen from outside. Input the half-edge structure cannot hold (edges with three or more
    faces, faces wound against each other, fans meeting at a vertex, faces repeating a vertex)
    is split by copying vertices (``on_nonmanifold="split"``, the default, with a warning and
    the details in ``split``) or rejected with :class:`shapekit.NonManifoldError`
    (``on_nonmanifold="raise"``). No face is ever dropped: face ``f`` of the input is face
    ``f`` of the mesh. ``attributes`` holds optional per-vertex and per-corner data (as read
    from files: ``vertex_normals``, ``vertex_colors``, ``texcoords``, ``corner_texcoords``, ...).
    Building 1M triangles takes well under a second.
    """

    def __init__(self, vertices: Any, faces: Any, *, on_nonmanifold: str = "split",
                 attributes: Optional[Dict[str, Any]] = None) -> None:
        if on_nonmanifold not in ("split", "raise"):
            raise ValueError(f"on_nonmanifold must be 'split' or 'raise', got {on_nonmanifold!r}")
        points = as_vertices(vertices)
        offsets, indices = as_csr(faces, len(points))
        if len(points) > _INDEX_LIMIT or len(indices) > _INDEX_LIMIT:
            raise ValueError(f"meshes are limited to {_INDEX_LIMIT} vertices and face corners")
        self._he = _core.HalfEdgeMesh(points, offsets.astype(np.int32), indices.astype(np.int32),
                                      raise_on_nonmanifold=on_nonmanifold == "raise")
        self.split = SplitReport(*self._he.split_report())
        self.attributes: Dict[str, Any] = dict(attributes or {})
        self._faces_cache: Optional[Csr] = None
        if self.split:
            for key in _PER_VERTEX_ATTRIBUTES:
                value = self.attributes.get(key)
                if value is not None and len(value) == len(points):
                    self.attributes[key] = np.concatenate([value, np.asarray(value)[self.split.source_vertex]])
            warnings.warn(f"the mesh was split to fit the half-edge structure: {self.split.summary()} "
                          "(see Mesh.split; pass on_nonmanifold='raise' to refuse)", stacklevel=2)

    # ------------------------------------------------------------------ sizes and arrays
    @property
    def vertices(self) -> np.ndarray:
        """(n_vertices, 3) float64, a writable view on the half-edge structure's point storage."""
        return self._he.points

    @property
    def n_vertices(self) -> int:
        return self._he.n_vertices

    @property
    def n_stored_vertices(self) -> int:
        """Vertices as given to the constructor; copies made by a split come after them."""
        return self._he.n_stored_vertices

    @property
    def n_faces(self) -> int:
        return self._he.n_faces

    @property
    def n_edges(self) -> int:
        return self._he.n_edges

    @property
    def n_halfedges(self) -> int:
        return self._he.n_halfedges

    def _csr_faces(self) -> Csr:
        if self._faces_cache is None:
            self._faces_cache = Csr(*self._he.faces())
        return self._faces_cache

    @property
    def face_offsets(self) -> np.ndarray:
        """(n_faces + 1,) int32 CSR offsets of the faces (half-edge numbering)."""
        return self._csr_faces().offsets

    @property
    def face_indices(self) -> np.ndarray:
        """(sum of face sizes,) int32 corner vertex indices, face by face, in winding order."""
        return self._csr_faces().indices

    @property
    def face_sizes(self) -> np.ndarray:
        """(n_faces,) number of corners of each face."""
        return self._csr_faces().lengths

    @property
    def faces(self) -> np.ndarray:
        """(n_faces, k) int32 for a mesh whose faces all have k corners; ValueError otherwise."""
        lengths = self.face_sizes
        if len(lengths) and lengths.min() != lengths.max():  # O(F), where np.unique would sort
            sizes = np.unique(lengths)
            raise ValueError(f"the mesh mixes faces of {', '.join(map(str, sizes))} corners; "
                             "use face_offsets and face_indices")
        k = int(lengths[0]) if len(lengths) else 3
        return self.face_indices.reshape(-1, k)

    @property
    def is_triangle_mesh(self) -> bool:
        return bool(np.all(self.face_sizes == 3))

    def stored_faces(self) -> Csr:
        """The faces in the constructor's vertex numbering (undoing any split)."""
        return Csr(*self._he.stored_faces())

    def copy(self) -> "Mesh":
        """An independent mesh with the same vertices, faces, split and attributes."""
        new = Mesh.__new__(Mesh)
        new._he = self._he.copy()  # OpenMesh's arrays copied whole in C++: no rebuild
        new.split = self.split
        new.attributes = {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in self.attributes.items()}
        new._faces_cache = None
        return new

    # ------------------------------------------------------------------ half-edge navigation
    @property
    def halfedges(self) -> Halfedges:
        """All half-edge arrays at once (see :class:`Halfedges`)."""
        a = self._he.halfedge_arrays()
        h = np.arange(self.n_halfedges, dtype=np.int32)
        return Halfedges(a["to_vertex"], a["from_vertex"], a["next"], a["prev"], h ^ 1, a["face"], h // 2)

    def next_halfedge(self, h: int) -> int:
        """The half-edge after ``h`` around its face (or boundary loop)."""
        return self._he.next_halfedge(h)

    def prev_halfedge(self, h: int) -> int:
        return self._he.prev_halfedge(h)

    def opposite_halfedge(self, h: int) -> int:
        if not 0 <= h < self.n_halfedges:
            raise IndexError(f"half-edge {h} out of range ({self.n_halfedges} half-edges)")
        return h ^ 1

    def to_vertex(self, h: int) -> int:
        return self._he.to_vertex(h)

    def from_vertex(self, h: int) -> int:
        return self._he.from_vertex(h)

    def halfedge_face(self, h: int) -> int:
        """The face left of ``h``, or -1 for a boundary half-edge."""
        return self._he.halfedge_face(h)

    def halfedge_edge(self, h: int) -> int:
        if not 0 <= h < self.n_halfedges:
            raise IndexError(f"half-edge {h} out of range ({self.n_halfedges} half-edges)")
        return h // 2

    def vertex_halfedge(self, v: int) -> int:
        """An outgoing half-edge of vertex ``v`` (a boundary one if ``v`` is on the boundary), or -1."""
        return self._he.vertex_halfedge(v)

    def face_halfedge(self, f: int) -> int:
        return self._he.face_halfedge(f)

    def is_boundary_vertex(self, v: int) -> bool:
        return self._he.is_boundary_vertex(v)

    # ------------------------------------------------------------------ tables and adjacency
    @property
    def edges(self) -> np.ndarray:
        """The edge table: (n_edges, 2) int32, edge ``e`` runs from ``edges[e, 0]`` to ``edges[e, 1]``
        along half-edge ``2e``."""
        return self._he.edge_vertices()

    def edge_faces(self) -> np.ndarray:
        """(n_edges, 2) int32: the faces left of half-edges 2e and 2e+1 (-1 on the boundary)."""
        return self._he.edge_faces()

    def face_edges(self) -> Csr:
        """The face table: face ``f``'s edges, entry k joining corner k and corner k+1."""
        return Csr(*self._he.face_edges())

    def vertex_neighbors(self) -> Csr:
        """One-ring: for each vertex, its neighbours counter-clockwise (outward-facing meshes)."""
        result = Csr(*self._he.vertex_vertices())
        return verify("Mesh.vertex_neighbors", result,
                      lambda: _reference.vertex_neighbor_sets(self.n_vertices, self._csr_faces()),
                      lambda got, ref: _ring_differences("vertex_neighbors", got, ref))

    def vertex_ring(self, rings: int) -> Csr:
        """n-ring: every vertex within ``rings`` edges of each vertex, nearer layers first."""
        return Csr(*self._he.vertex_ring(int(rings)))

    def valence(self) -> np.ndarray:
        """(n_vertices,) int32 number of edges at each vertex."""
        return self._he.valence()

    def vertex_faces(self) -> Csr:
        """For each vertex, the faces around it, counter-clockwise."""
        result = Csr(*self._he.vertex_faces())
        return verify("Mesh.vertex_faces", result,
                      lambda: _reference.vertex_face_sets(self.n_vertices, self._csr_faces()),
                      lambda got, ref: _ring_differences("vertex_faces", got, ref))

    def face_faces(self) -> Csr:
        """For each face, the faces across its edges in winding order (boundary edges skipped)."""
        return Csr(*self._he.face_faces())

    # ------------------------------------------------------------------ geometry
    def face_normals(self) -> np.ndarray:
        """(n_faces, 3) float64 unit normals (Newell's method; zero for degenerate faces)."""
        return verify("Mesh.face_normals", self._he.face_normals(),
                      lambda: _reference.face_normals(self.vertices, self._csr_faces()),
                      lambda got, ref: array_differences("face_normals", got, ref, atol=1e-9))

    def vertex_normals(self, weighting: str = "area") -> np.ndarray:
        """(n_vertices, 3) float64 unit vertex normals.

        ``weighting``: ``"unweighted"`` (the plain average of the unit face normals),
        ``"area"`` (face normals weighted by face area) or ``"angle"`` (weighted by the
        corner angle). Isolated vertices get zero."""
        return verify("Mesh.vertex_normals", self._he.vertex_normals(weighting),
                      lambda: _reference.vertex_normals(self.vertices, self._csr_faces(), weighting),
                      lambda got, ref: array_differences("vertex_normals", got, ref, atol=1e-9))

    def face_planes(self) -> np.ndarray:
        """(n_faces, 4) float64 plane equations (A, B, C, D): A x + B y + C z + D = 0 with
        (A, B, C) the unit normal and the plane through the face centroid."""
        return verify("Mesh.face_planes", self._he.face_planes(),
                      lambda: _reference.face_planes(self.vertices, self._csr_faces()),
                      lambda got, ref: array_differences("face_planes", got, ref, atol=1e-9))

    def plane_side(self, points: Any, faces: Any = None, tolerance: float = 1e-12) -> np.ndarray:
        """The point-vs-plane sign test: +1 in front of a face's plane (the side its normal
        points to), -1 behind, 0 within ``tolerance`` (distance units) of it.

        ``points``: (p, 3). With ``faces`` None the result is (p, n_faces) int8, every point
        against every face; with ``faces`` a (p,) index array, point i is tested against
        face ``faces[i]`` and the result is (p,)."""
        pts = as_vertices(points)
        planes = self.face_planes()
        if faces is None:
            distance = pts @ planes[:, :3].T + planes[:, 3]
        else:
            f = np.asarray(faces)
            if f.shape != (len(pts),) or not np.issubdtype(f.dtype, np.integer):
                raise ValueError(f"faces must be an integer array of shape ({len(pts)},), got {f.dtype} {f.shape}")
            if len(f) and (f.min() < 0 or f.max() >= self.n_faces):
                bad = int(np.flatnonzero((f < 0) | (f >= self.n_faces))[0])
                raise ValueError(f"faces[{bad}] = {int(f[bad])} is not a face (the mesh has {self.n_faces})")
            distance = np.einsum("ij,ij->i", pts, planes[f, :3]) + planes[f, 3]
        return np.where(distance > tolerance, 1, np.where(distance < -tolerance, -1, 0)).astype(np.int8)

    def topology(self):
        """The topology report (:class:`shapekit.Topology`) of the mesh as stored: counted on the
        constructor's own vertices and faces, before any split, unreferenced vertices included."""
        from .reference.topology import topology as reference_topology
        from .topology import Topology, topology_differences

        points = self.vertices[: self.n_stored_vertices]
        offsets, indices = self.stored_faces()
        report = Topology(**_core.topology(points, offsets, indices))
        return verify("Mesh.topology", report, lambda: reference_topology(points, (offsets, indices)),
                      topology_differences)

    def save(self, path: str, format: Optional[str] = None, *, binary: bool = True) -> None:
        """Write the mesh to ``path`` (OBJ, OFF, STL or PLY, from the extension unless ``format``);
        see :func:`shapekit.save`."""
        from .io import save

        save(self, path, format, binary=binary)

    # Boolean operations (exact, on CGAL; see shapekit.csg): a | b, a - b, a & b, a ^ b.
    def __or__(self, other: "Mesh") -> "Mesh":
        from .csg import union

        return union(self, other)

    def __sub__(self, other: "Mesh") -> "Mesh":
        from .csg import difference

        return difference(self, other)

    def __and__(self, other: "Mesh") -> "Mesh":
        from .csg import intersection

        return intersection(self, other)

    def __xor__(self, other: "Mesh") -> "Mesh":
        from .csg import symmetric_difference

        return symmetric_difference(self, other)

    # Interop with the peer libraries (shapekit.interop documents what is shared and what copied).
    @staticmethod
    def from_trimesh(tm: Any, **options: Any) -> "Mesh":
        from .interop import from_trimesh

        return from_trimesh(tm, **options)

    def to_trimesh(self, *, copy: bool = False):
        from .interop import to_trimesh

        return to_trimesh(self, copy=copy)

    @staticmethod
    def from_meshio(m: Any, **options: Any) -> "Mesh":
        from .interop import from_meshio

        return from_meshio(m, **options)

    def to_meshio(self, *, copy: bool = False):
        from .interop import to_meshio

        return to_meshio(self, copy=copy)

    @staticmethod
    def from_open3d(m: Any, **options: Any) -> "Mesh":
        from .interop import from_open3d

        return from_open3d(m, **options)

    def to_open3d(self):
        from .interop import to_open3d

        return to_open3d(self)

    @staticmethod
    def from_pyvista(poly: Any, **options: Any) -> "Mesh":
        from .interop import from_pyvista

        return from_pyvista(poly, **options)

    def to_pyvista(self, *, copy: bool = False):
        from .interop import to_pyvista

        return to_pyvista(self, copy=copy)

    def __repr__(self) -> str:
        sizes = np.unique(self.face_sizes)
        kinds = "/".join(map(str, sizes)) + "-gons" if len(sizes) else "no faces"
        return f"Mesh({self.n_vertices} vertices, {self.n_faces} faces ({kinds}), {self.n_edges} edges)"


def _ring_differences(name: str, got: Csr, expected: list) -> list:
    if len(got.offsets) - 1 != len(expected):
        return [f"{name}: {len(got.offsets) - 1} rows != reference {len(expected)}"]
    out = []
    for r, ref in enumerate(expected):
        row = got.row(r).tolist()
        if len(row) != len(set(row)) or set(row) != ref:
            out.append(f"{name} row {r}: {sorted(row)} != reference {sorted(ref)}")
    return out
