# Past 800 lines for a reason: one class, Mesh, whose methods are the everyday API; each
# computation lives in its area's module or in C++, and a method here only hands over to it.
"""The polygon mesh, :class:`Mesh`: numpy arrays first, the half-edge structure on demand.

A Mesh holds its vertices ((n, 3) float64) and faces (CSR int32: ``face_offsets``,
``face_indices``) as numpy arrays. Everything computed from the arrays (topology report,
normals, planes, areas, bounds, components, I/O, rays, volumes, rendering, CSG input) reads
them directly. OpenMesh's half-edge structure (C++) is built the first time something needs it
(half-edge arrays, navigation, one-ring order, the edge table, operations that run on OpenMesh)
and kept until the connectivity changes. Index arrays are int32 (the core's index type).
"""

from __future__ import annotations

import functools
import inspect
import os
import sys
import types
import warnings
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, NamedTuple, Optional, Sequence, Tuple, TypeVar

import numpy as np

from . import _checks, _core, transform
from ._faces import as_vertices, face_arrays, vertex_array
from ._types import NormalWeighting, OnNonManifold, PathLike, SubdivisionScheme
from .topology import Topology

# Attributes with one row per stored vertex; vertex copies made by a split inherit their row.
_PER_VERTEX_ATTRIBUTES = ("vertex_normals", "vertex_colors", "vertex_texcoords", "source_vertex")


class Csr(NamedTuple):
    """A ragged table in compressed sparse row form: row ``r`` is ``indices[offsets[r]:offsets[r+1]]``.

    ``offsets`` has shape (rows + 1,), both arrays are int32."""

    offsets: np.ndarray
    indices: np.ndarray

    def row(self, r: int) -> np.ndarray:
        """Entries of row ``r``."""
        return self.indices[self.offsets[r] : self.offsets[r + 1]]

    @property
    def lengths(self) -> np.ndarray:
        """(rows,) number of entries in each row."""
        return np.diff(self.offsets)

    def to_lists(self) -> List[List[int]]:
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
        return (
            f"vertices split: {len(self.split_vertices)} ({len(self.source_vertex)} extra copies), "
            f"edges cut: {len(self.cut_edges)}, faces detached: {len(self.detached_faces)}"
        )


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


MeshLike = Any
"""Anything :func:`as_mesh` accepts: a :class:`Mesh`, a ``(vertices, faces)`` pair, or a trimesh,
meshio, Open3D or PyVista mesh."""

_PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))


def _caller_stacklevel() -> int:
    """The warnings stacklevel of the first frame outside the shapekit package."""
    frame: Optional[types.FrameType] = sys._getframe(1)
    level = 1
    while frame is not None and frame.f_code.co_filename.startswith(_PACKAGE_DIR):
        frame, level = frame.f_back, level + 1
    return level


def _owned(array: np.ndarray, given: Any) -> np.ndarray:
    """``array``, copied if it shares memory with the caller's ``given`` input."""
    sources = given if isinstance(given, tuple) else (given,)
    if any(isinstance(g, np.ndarray) and np.may_share_memory(array, g) for g in sources):
        return array.copy()
    return array


def _read_only(array: np.ndarray) -> np.ndarray:
    """``array`` marked read-only: a mesh's connectivity changes only by assignment, which drops
    the half-edge structure built on it, so meshes made from one another share these arrays."""
    array.flags.writeable = False
    return array


class Mesh:
    """A polygon mesh (triangles, quads, n-gons): numpy arrays, with a half-edge structure on demand.

    ``vertices``: (n, 3) array of coordinates (stored as float64). ``faces``: an (m, k) integer
    array, a list of polygons of any sizes, or a CSR tuple ``(offsets, indices)``; corners
    counter-clockwise seen from outside. The arrays are copied once and checked once (finite
    coordinates, indices in range, at least 3 corners per face), with a ValueError naming the
    first bad vertex or face. ``attributes`` holds optional per-vertex and per-corner data (as
    read from files: ``vertex_normals``, ``vertex_colors``, ``texcoords``, ``corner_texcoords``,
    ...).

    The half-edge structure is built on first use of what needs it (:attr:`halfedges`,
    navigation, :attr:`edges`, :meth:`vertex_neighbors` and the other one-ring queries,
    :attr:`split`, and the operations that run on OpenMesh: decimation, smoothing, the textbook
    structures). Input it cannot hold (edges with three or more faces, faces wound against each
    other, fans meeting at a vertex, faces repeating a vertex) is then split by copying
    vertices, with a warning: before the build ``vertices`` and ``faces`` are exactly as given;
    after it the copies are appended to ``vertices`` (``n_stored_vertices`` keeps the given
    count), the faces refer to them, and :attr:`split` says which (``stored_faces()`` gives the
    faces as given). No face is ever dropped: face ``f`` of the input is face ``f`` of the
    mesh. ``on_nonmanifold="raise"`` builds the structure at once and raises
    :class:`shapekit.NonManifoldError` instead of splitting.

    Vertex positions may be edited in place (``mesh.vertices[i] = ...``); the face arrays are
    read-only: assigning ``faces`` (or ``vertices`` of another length) replaces the connectivity
    and drops the half-edge structure.
    """

    def __init__(
        self,
        vertices: Any,
        faces: Any,
        *,
        on_nonmanifold: OnNonManifold = "split",
        attributes: Optional[Dict[str, Any]] = None,
    ) -> None:
        if on_nonmanifold not in ("split", "raise"):
            raise ValueError(f"on_nonmanifold must be 'split' or 'raise', got {on_nonmanifold!r}")
        points = _owned(vertex_array(vertices), vertices)
        offsets, indices = face_arrays(faces, len(points))
        offsets, indices = _owned(offsets, faces), _owned(indices, faces)
        _core.mesh.validate(points, offsets, indices)
        self._adopt(points, offsets, indices, attributes, on_nonmanifold)
        if on_nonmanifold == "raise":
            self._halfedge_structure()

    @classmethod
    def _from_arrays(
        cls,
        points: np.ndarray,
        offsets: np.ndarray,
        indices: np.ndarray,
        attributes: Optional[Dict[str, Any]] = None,
        *,
        on_nonmanifold: OnNonManifold = "split",
    ) -> "Mesh":
        """Wrap arrays that shapekit's own C++ produced (valid by construction: float64 (n, 3)
        points, int32 CSR faces): no check, no copy."""
        mesh = cls.__new__(cls)
        mesh._adopt(points, offsets, indices, attributes, on_nonmanifold)
        if on_nonmanifold == "raise":
            mesh._halfedge_structure()
        return mesh

    @classmethod
    def _from_triangles(
        cls, points: np.ndarray, triangles: np.ndarray, attributes: Optional[Dict[str, Any]] = None
    ) -> "Mesh":
        """:meth:`_from_arrays` for an (m, 3) int32 triangle table (the indices are a view on it)."""
        triangles = np.ascontiguousarray(triangles, dtype=np.int32)
        offsets = np.arange(0, 3 * len(triangles) + 1, 3, dtype=np.int32)
        return cls._from_arrays(points, offsets, triangles.reshape(-1), attributes)

    def _adopt(
        self,
        points: np.ndarray,
        offsets: np.ndarray,
        indices: np.ndarray,
        attributes: Optional[Dict[str, Any]],
        on_nonmanifold: OnNonManifold,
    ) -> None:
        self._points = points
        self._offsets, self._indices = _read_only(offsets), _read_only(indices)
        self._policy = on_nonmanifold
        self.attributes: Dict[str, Any] = dict(attributes or {})
        # What the operation that made this mesh reported (decimation, repair, ...), or None.
        self.report: Any = None
        self._forget_connectivity()

    def _forget_connectivity(self) -> None:
        self._he_cache: Optional[_core.mesh.HalfEdgeMesh] = None
        self._split: Optional[SplitReport] = None
        self._n_stored = len(self._points)
        self._face_size: Optional[int] = -1  # -1: not yet known; None: mixed sizes
        # The digest of the points with which these faces passed the Boolean operand checks
        # (shapekit.csg.operands._known_valid), or None.
        self._valid_operand: Optional[bytes] = None

    # ------------------------------------------------------------------ the half-edge structure
    def _halfedge_structure(self) -> _core.mesh.HalfEdgeMesh:
        """The OpenMesh half-edge structure (connectivity only: its points may be stale; use
        :attr:`_he` where positions matter). Built on first use, splitting non-manifold input."""
        if self._he_cache is None:
            he = _core.mesh.HalfEdgeMesh(
                self._points, self._offsets, self._indices, raise_on_nonmanifold=self._policy == "raise", validated=True
            )
            split = SplitReport(*he.split_report())
            if split:
                n = len(self._points)
                self._points = np.concatenate([self._points, self._points[split.source_vertex]])
                self._offsets, self._indices = map(_read_only, he.faces())
                for key in _PER_VERTEX_ATTRIBUTES:
                    value = self.attributes.get(key)
                    if value is not None and len(value) == n:
                        self.attributes[key] = np.concatenate([value, np.asarray(value)[split.source_vertex]])
                warnings.warn(
                    f"the mesh was split to fit the half-edge structure: {split.summary()} "
                    "(see Mesh.split; pass on_nonmanifold='raise' to refuse)",
                    stacklevel=_caller_stacklevel(),
                )
            self._he_cache, self._split = he, split
        return self._he_cache

    @property
    def _he(self) -> _core.mesh.HalfEdgeMesh:
        """The half-edge structure with the current vertex positions copied in."""
        he = self._halfedge_structure()
        he.set_points(self._points)
        return he

    @property
    def has_halfedge_structure(self) -> bool:
        """Whether the half-edge structure has been built (see the class docstring)."""
        return self._he_cache is not None

    @property
    def split(self) -> SplitReport:
        """What building the half-edge structure changed (builds it); empty for manifold input."""
        self._halfedge_structure()
        assert self._split is not None  # set with the structure
        return self._split

    # ------------------------------------------------------------------ sizes and arrays
    @property
    def vertices(self) -> np.ndarray:
        """(n_vertices, 3) float64 coordinates, writable in place. Assigning an array replaces
        them (checked like the constructor's)."""
        return self._points

    @vertices.setter
    def vertices(self, value: Any) -> None:
        points = _owned(vertex_array(value), value)
        if points is self._points:
            return
        _core.mesh.validate(points, self._offsets, self._indices)
        resized = len(points) != len(self._points)
        self._points = points
        if resized:
            self._forget_connectivity()

    @property
    def n_vertices(self) -> int:
        return len(self._points)

    @property
    def n_stored_vertices(self) -> int:
        """Vertices as given; copies made by a split come after them."""
        return self._n_stored

    @property
    def n_faces(self) -> int:
        return len(self._offsets) - 1

    @property
    def n_edges(self) -> int:
        """Edges of the half-edge structure (builds it; :meth:`topology` counts without it)."""
        return self._halfedge_structure().n_edges

    @property
    def n_halfedges(self) -> int:
        return self._halfedge_structure().n_halfedges

    @property
    def face_offsets(self) -> np.ndarray:
        """(n_faces + 1,) int32 CSR offsets of the faces."""
        return self._offsets

    @property
    def face_indices(self) -> np.ndarray:
        """(sum of face sizes,) int32 corner vertex indices, face by face, in winding order."""
        return self._indices

    @property
    def face_sizes(self) -> np.ndarray:
        """(n_faces,) number of corners of each face."""
        return np.diff(self._offsets)

    def _uniform_face_size(self) -> Optional[int]:
        if self._face_size == -1:
            lengths = self.face_sizes
            uniform = not len(lengths) or lengths.min() == lengths.max()  # O(F), where np.unique sorts
            self._face_size = (int(lengths[0]) if len(lengths) else 3) if uniform else None
        return self._face_size

    @property
    def faces(self) -> np.ndarray:
        """(n_faces, k) int32 for a mesh whose faces all have k corners (a view); ValueError
        otherwise. Assigning faces in any form the constructor takes replaces the connectivity."""
        k = self._uniform_face_size()
        if k is None:
            sizes = np.unique(self.face_sizes)
            raise ValueError(
                f"the mesh mixes faces of {', '.join(map(str, sizes))} corners; use face_offsets and face_indices"
            )
        return self._indices.reshape(-1, k)

    @faces.setter
    def faces(self, value: Any) -> None:
        offsets, indices = face_arrays(value, len(self._points))
        offsets, indices = _owned(offsets, value), _owned(indices, value)
        _core.mesh.validate(self._points, offsets, indices)
        self._offsets, self._indices = _read_only(offsets), _read_only(indices)
        self._forget_connectivity()

    @property
    def is_triangle_mesh(self) -> bool:
        return self._uniform_face_size() == 3

    def stored_faces(self) -> Csr:
        """The faces in the constructor's vertex numbering (undoing any split)."""
        if self._split and self._he_cache is not None:
            return Csr(*self._he_cache.stored_faces())
        return Csr(self._offsets, self._indices)

    def _stored_arrays(self) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(points, offsets, indices) as given, without building anything."""
        offsets, indices = self.stored_faces()
        return self._points[: self._n_stored], offsets, indices

    def copy(self) -> "Mesh":
        """An independent mesh with the same vertices, faces, attributes and (if built) half-edge
        structure (the read-only face arrays are shared)."""
        new = Mesh._from_arrays(
            self._points.copy(),
            self._offsets,
            self._indices,
            {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in self.attributes.items()},
            on_nonmanifold=self._policy,
        )
        new._n_stored, new._face_size, new.report = self._n_stored, self._face_size, self.report
        new._valid_operand = self._valid_operand
        if self._he_cache is not None:
            new._he_cache, new._split = self._he_cache.copy(), self._split  # OpenMesh's arrays copied whole
        return new

    # ------------------------------------------------------------------ everyday geometry
    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) float64: row 0 the minimum, row 1 the maximum corner of the axis-aligned
        bounding box of all vertices; zeros for a mesh without vertices."""
        if not len(self._points):
            return np.zeros((2, 3))
        return np.stack([self._points.min(axis=0), self._points.max(axis=0)])

    @property
    def extents(self) -> np.ndarray:
        """(3,) float64 side lengths of the bounding box."""
        low, high = self.bounds
        return np.asarray(high - low)

    @property
    def area(self) -> float:
        """Total surface area (length units squared), each face fan-triangulated from its first corner."""
        return self.topology().area

    @property
    def volume(self) -> float:
        """Signed enclosed volume (length units cubed; positive for outward winding). ValueError
        for a mesh that is not closed, whose volume is undefined."""
        report = self.topology()
        if report.signed_volume is None:
            raise ValueError(
                f"the mesh is not closed ({report.n_boundary_edges} boundary edges, "
                f"{report.n_faces} faces): its volume is undefined"
            )
        return report.signed_volume

    @property
    def centroid(self) -> np.ndarray:
        """(3,) float64 area-weighted centroid of the surface (of its fan triangles); the mean of
        the vertices for a mesh without area."""
        area, _, centroid = _core.mesh.surface_measures(self._points, self._offsets, self._indices)
        if not area > 0:
            return self._points.mean(axis=0) if len(self._points) else np.zeros(3)
        return np.array(centroid)

    @property
    def is_watertight(self) -> bool:
        """Closed, with every edge between exactly two faces (as stored: no split is assumed)."""
        report = self.topology()
        return report.is_closed and report.is_edge_manifold

    @property
    def euler_characteristic(self) -> int:
        """V - E + F over the referenced vertices, the edges and the faces as stored."""
        return self.topology().euler_characteristic

    def apply_transform(self, matrix: Any) -> "Mesh":
        """Transform the vertices in place by a (4, 4) homogeneous matrix (or a (3, 3) linear
        one) and return the mesh. A mirroring matrix (negative determinant) reverses every
        face's corner order so that outward faces stay outward; ``vertex_normals`` in
        ``attributes`` are transformed as normals. See :mod:`shapekit.transform`."""
        m = np.asarray(matrix, dtype=np.float64)
        if m.shape == (3, 3):
            m = np.block([[m, np.zeros((3, 1))], [np.zeros((1, 3)), np.ones((1, 1))]])
        self._points[...] = transform.apply(m, self._points)
        normals = self.attributes.get("vertex_normals")
        if normals is not None and transform.is_affine(m) and len(normals):
            norms = np.linalg.norm(normals, axis=1)
            safe = np.where(norms[:, None] > 0, normals, [[0.0, 0.0, 1.0]])
            self.attributes["vertex_normals"] = np.where(norms[:, None] > 0, transform.apply_to_normals(m, safe), 0.0)
        if np.linalg.det(m[:3, :3]) < 0:
            self._reverse_faces()
        return self

    def transformed(self, matrix: Any) -> "Mesh":
        """A transformed copy (see :meth:`apply_transform`); this mesh is unchanged."""
        return self.copy().apply_transform(matrix)

    def _reverse_faces(self) -> None:
        offsets, indices = self._offsets, self._indices
        sizes = np.diff(offsets)
        face = np.repeat(np.arange(len(sizes)), sizes)
        position = np.arange(len(indices)) - offsets[:-1][face]
        # Corner 0 stays first; the others run backwards: (c0, c1, ..., ck-1) -> (c0, ck-1, ..., c1).
        source = np.where(position == 0, offsets[:-1][face], offsets[1:][face] - position)
        self._indices = _read_only(np.ascontiguousarray(indices[source], dtype=np.int32))
        corner = self.attributes.get("corner_texcoords"), self.attributes.get("corner_normals")
        for key, value in zip(("corner_texcoords", "corner_normals"), corner):
            if value is not None and len(value) == len(indices):
                self.attributes[key] = np.asarray(value)[source]
        self._forget_connectivity()

    def split_components(self, connectivity: str = "vertex") -> List["Mesh"]:
        """The connected components as separate meshes, in order of their first face.

        ``connectivity="vertex"`` joins faces that share a vertex (the components the topology
        report counts), ``"edge"`` only faces that share an edge. Each part keeps its vertices'
        order and only the vertices its faces use; per-vertex attributes follow."""
        labels = _core.mesh.face_components(self._points, self._offsets, self._indices, connectivity)
        n_parts = int(labels.max()) + 1 if len(labels) else 0
        order = np.argsort(labels, kind="stable")
        lengths = self.face_sizes[order]
        corners = np.repeat(self._offsets[:-1][order] - np.cumsum(lengths) + lengths, lengths) + np.arange(
            lengths.sum()
        )
        # Vertices numbered per part in their original order: unique (part, vertex) keys.
        corner_part = np.repeat(labels[order], lengths).astype(np.int64)
        keys, local = np.unique(corner_part * max(self.n_vertices, 1) + self._indices[corners], return_inverse=True)
        used, key_part = keys % max(self.n_vertices, 1), keys // max(self.n_vertices, 1)
        first_vertex = np.searchsorted(key_part, np.arange(n_parts + 1))
        first_face = np.searchsorted(labels[order], np.arange(n_parts + 1))
        offsets = np.zeros(len(order) + 1, np.int64)
        np.cumsum(lengths, out=offsets[1:])
        local = local.reshape(-1) - np.repeat(first_vertex[:-1], np.diff(offsets[first_face]))
        per_vertex = {
            k: np.asarray(v)
            for k, v in self.attributes.items()
            if k in _PER_VERTEX_ATTRIBUTES and v is not None and len(v) == self.n_vertices
        }
        parts = []
        for part in range(n_parts):
            f0, f1, v0, v1 = first_face[part], first_face[part + 1], first_vertex[part], first_vertex[part + 1]
            c0, c1 = offsets[f0], offsets[f1]
            vertices = used[v0:v1]
            parts.append(
                Mesh._from_arrays(
                    self._points[vertices],
                    (offsets[f0 : f1 + 1] - c0).astype(np.int32),
                    local[c0:c1].astype(np.int32),
                    {k: v[vertices] for k, v in per_vertex.items()},
                )
            )
        return parts

    def __add__(self, other: MeshLike) -> "Mesh":
        """``a + b``: the two meshes in one (see :func:`concatenate`)."""
        return concatenate([self, other])

    def __radd__(self, other: Any) -> "Mesh":
        if isinstance(other, int) and other == 0:  # sum(meshes)
            return self
        return concatenate([other, self])

    # ------------------------------------------------------------------ half-edge navigation
    # Everything in this section builds the half-edge structure on first use.
    @property
    def halfedges(self) -> Halfedges:
        """All half-edge arrays at once (see :class:`Halfedges`)."""
        a = self._halfedge_structure().halfedge_arrays()
        h = np.arange(self.n_halfedges, dtype=np.int32)
        return Halfedges(a.to_vertex, a.from_vertex, a.next, a.prev, h ^ 1, a.face, h // 2)

    def next_halfedge(self, h: int) -> int:
        """The half-edge after ``h`` around its face (or boundary loop)."""
        return self._halfedge_structure().next_halfedge(h)

    def prev_halfedge(self, h: int) -> int:
        return self._halfedge_structure().prev_halfedge(h)

    def opposite_halfedge(self, h: int) -> int:
        if not 0 <= h < self.n_halfedges:
            raise IndexError(f"half-edge {h} out of range ({self.n_halfedges} half-edges)")
        return h ^ 1

    def to_vertex(self, h: int) -> int:
        return self._halfedge_structure().to_vertex(h)

    def from_vertex(self, h: int) -> int:
        return self._halfedge_structure().from_vertex(h)

    def halfedge_face(self, h: int) -> int:
        """The face left of ``h``, or -1 for a boundary half-edge."""
        return self._halfedge_structure().halfedge_face(h)

    def halfedge_edge(self, h: int) -> int:
        if not 0 <= h < self.n_halfedges:
            raise IndexError(f"half-edge {h} out of range ({self.n_halfedges} half-edges)")
        return h // 2

    def vertex_halfedge(self, v: int) -> int:
        """An outgoing half-edge of vertex ``v`` (a boundary one if ``v`` is on the boundary), or -1."""
        return self._halfedge_structure().vertex_halfedge(v)

    def face_halfedge(self, f: int) -> int:
        return self._halfedge_structure().face_halfedge(f)

    def is_boundary_vertex(self, v: int) -> bool:
        return self._halfedge_structure().is_boundary_vertex(v)

    # ------------------------------------------------------------------ tables and adjacency
    @property
    def edges(self) -> np.ndarray:
        """The edge table: (n_edges, 2) int32, edge ``e`` runs from ``edges[e, 0]`` to ``edges[e, 1]``
        along half-edge ``2e``."""
        return self._halfedge_structure().edge_vertices()

    def edge_faces(self) -> np.ndarray:
        """(n_edges, 2) int32: the faces left of half-edges 2e and 2e+1 (-1 on the boundary)."""
        return self._halfedge_structure().edge_faces()

    def face_edges(self) -> Csr:
        """The face table: face ``f``'s edges, entry k joining corner k and corner k+1."""
        return Csr(*self._halfedge_structure().face_edges())

    def vertex_neighbors(self) -> Csr:
        """One-ring: for each vertex, its neighbours counter-clockwise (outward-facing meshes)."""
        result = Csr(*self._halfedge_structure().vertex_vertices())
        return _checks.mesh.vertex_neighbors(result, self)

    def vertex_ring(self, rings: int) -> Csr:
        """n-ring: every vertex within ``rings`` edges of each vertex, nearer layers first."""
        return Csr(*self._halfedge_structure().vertex_ring(int(rings)))

    def valence(self) -> np.ndarray:
        """(n_vertices,) int32 number of edges at each vertex."""
        return self._halfedge_structure().valence()

    def vertex_faces(self) -> Csr:
        """For each vertex, the faces around it, counter-clockwise."""
        result = Csr(*self._halfedge_structure().vertex_faces())
        return _checks.mesh.vertex_faces(result, self)

    def face_faces(self) -> Csr:
        """For each face, the faces across its edges in winding order (boundary edges skipped)."""
        return Csr(*self._halfedge_structure().face_faces())

    # ------------------------------------------------------------------ normals, planes, topology
    # Computed from the arrays: none of these builds the half-edge structure.
    def face_normals(self) -> np.ndarray:
        """(n_faces, 3) float64 unit normals (Newell's method; zero for degenerate faces)."""
        return _checks.mesh.face_normals(_core.mesh.face_normals(self._points, self._offsets, self._indices), self)

    def vertex_normals(self, weighting: NormalWeighting = "area") -> np.ndarray:
        """(n_vertices, 3) float64 unit vertex normals.

        ``weighting``: ``"unweighted"`` (the plain average of the unit face normals),
        ``"area"`` (face normals weighted by face area) or ``"angle"`` (weighted by the
        corner angle). Isolated vertices get zero."""
        result = _core.mesh.vertex_normals(self._points, self._offsets, self._indices, weighting)
        return _checks.mesh.vertex_normals(result, self, weighting)

    def face_planes(self) -> np.ndarray:
        """(n_faces, 4) float64 plane equations (A, B, C, D): A x + B y + C z + D = 0 with
        (A, B, C) the unit normal and the plane through the face centroid."""
        return _checks.mesh.face_planes(_core.mesh.face_planes(self._points, self._offsets, self._indices), self)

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

    def topology(self) -> Topology:
        """The topology report (:class:`shapekit.Topology`) of the mesh as stored: counted on the
        constructor's own vertices and faces, before any split, unreferenced vertices included.
        Computed from the arrays, in C++ (O(V + F)); it never builds the half-edge structure."""
        points, offsets, indices = self._stored_arrays()
        report = Topology.from_report(_core.topology.report(points, offsets, indices))
        return _checks.mesh.topology(report, points, offsets, indices)

    def save(self, path: PathLike, format: Optional[str] = None, *, binary: bool = True) -> None:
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

    def to_trimesh(self, *, copy: bool = False) -> Any:
        from .interop import to_trimesh

        return to_trimesh(self, copy=copy)

    @staticmethod
    def from_meshio(m: Any, **options: Any) -> "Mesh":
        from .interop import from_meshio

        return from_meshio(m, **options)

    def to_meshio(self, *, copy: bool = False) -> Any:
        from .interop import to_meshio

        return to_meshio(self, copy=copy)

    @staticmethod
    def from_open3d(m: Any, **options: Any) -> "Mesh":
        from .interop import from_open3d

        return from_open3d(m, **options)

    def to_open3d(self) -> Any:
        from .interop import to_open3d

        return to_open3d(self)

    @staticmethod
    def from_pyvista(poly: Any, **options: Any) -> "Mesh":
        from .interop import from_pyvista

        return from_pyvista(poly, **options)

    def to_pyvista(self, *, copy: bool = False) -> Any:
        from .interop import to_pyvista

        return to_pyvista(self, copy=copy)

    # ------------------------------------------------------------------ operations, chained
    # Each returns a new Mesh whose ``report`` says what the operation did; the free functions
    # they call (named in each docstring) take the same options.
    def subdivide(self, scheme: SubdivisionScheme = "catmull-clark", levels: int = 1, **options: Any) -> "Mesh":
        """The mesh subdivided ``levels`` times (:func:`shapekit.subdivide`)."""
        from .subdivision import subdivide

        return subdivide(self, scheme, levels, **options)

    def decimate(self, target_faces: Any = None, **options: Any) -> "Mesh":
        """The mesh decimated to ``target_faces`` (a count or a ratio), with its
        :class:`~shapekit.processing.DecimateReport` (:func:`shapekit.processing.decimate`)."""
        from .processing import decimate

        return _reported(*decimate(self, target_faces, **options))

    def smooth(self, iterations: int = 10, *, method: str = "taubin", **options: Any) -> "Mesh":
        """The mesh smoothed by ``method`` ``"taubin"`` (no shrinking) or ``"laplacian"``, with its
        report (:func:`shapekit.processing.smooth_taubin`, :func:`~shapekit.processing.smooth_laplacian`)."""
        from . import processing

        functions = {"taubin": processing.smooth_taubin, "laplacian": processing.smooth_laplacian}
        if method not in functions:
            raise ValueError(f"method must be 'taubin' or 'laplacian', got {method!r}")
        return _reported(*functions[method](self, iterations, **options))

    def remesh(self, target_edge_length: float, iterations: int = 3, **options: Any) -> "Mesh":
        """The mesh remeshed to edges of about ``target_edge_length`` (length units), with its
        report (:func:`shapekit.processing.remesh_isotropic`)."""
        from .processing import remesh_isotropic

        return _reported(*remesh_isotropic(self, target_edge_length, iterations, **options))

    def repair(self, **options: Any) -> "Mesh":
        """The mesh welded, cleaned of degenerate faces and unused vertices and oriented
        outward, with the reports of each step (:func:`shapekit.repair.clean`)."""
        from .repair import clean

        return _reported(*clean(self, **options))

    def union(self, *others: MeshLike, **options: Any) -> "Mesh":
        """The exact union with ``others`` (:func:`shapekit.union`)."""
        from .csg import union

        return union(self, *others, **options)

    def difference(self, *others: MeshLike, **options: Any) -> "Mesh":
        """This mesh minus ``others``, exactly (:func:`shapekit.difference`)."""
        from .csg import difference

        return difference(self, *others, **options)

    def intersection(self, *others: MeshLike, **options: Any) -> "Mesh":
        """The exact intersection with ``others`` (:func:`shapekit.intersection`)."""
        from .csg import intersection

        return intersection(self, *others, **options)

    def _repr_png_(self) -> Optional[bytes]:
        """A notebook's picture of the mesh: :func:`shapekit.render` with its defaults (framed,
        three-point lights, Phong with hard edges kept), 2 x 2 anti-aliased, as PNG bytes;
        None for a mesh without faces."""
        if self.n_faces == 0:
            return None
        from .rendering import png_bytes, render_mesh

        return png_bytes(render_mesh(self, samples=2))

    def __repr__(self) -> str:
        sizes = self.face_sizes
        if not len(sizes):
            kinds = "no faces"
        elif self._uniform_face_size() is not None:
            kinds = {3: "triangles", 4: "quads"}.get(int(sizes[0]), f"{int(sizes[0])}-gons")
        else:
            kinds = "/".join(map(str, np.unique(sizes))) + "-gons"
        extents = ", ".join(f"{x:.4g}" for x in self.extents)
        return f"Mesh({self.n_vertices} vertices, {self.n_faces} faces ({kinds}), extents ({extents}))"


def _reported(mesh: Mesh, report: Any) -> Mesh:
    mesh.report = report
    return mesh


def as_mesh(value: MeshLike, *, name: str = "mesh") -> Mesh:
    """``value`` as a :class:`Mesh`: a Mesh is returned as it is; a ``(vertices, faces)`` pair, a
    ``trimesh.Trimesh``, a ``meshio.Mesh``, an Open3D ``TriangleMesh`` or a PyVista ``PolyData``
    is converted (see :mod:`shapekit.interop`). Every function that takes a mesh accepts these.
    TypeError names ``name`` and the type for anything else."""
    if isinstance(value, Mesh):
        return value
    if isinstance(value, (tuple, list)) and len(value) == 2:
        return Mesh(*value)
    from . import interop

    module = type(value).__module__.split(".")[0]
    converters: Dict[str, Callable[[Any], Mesh]] = {
        "trimesh": interop.from_trimesh,
        "meshio": interop.from_meshio,
        "open3d": interop.from_open3d,
        "pyvista": interop.from_pyvista,
    }
    if module in converters:
        return converters[module](value)
    raise TypeError(
        f"{name} must be a shapekit.Mesh, a (vertices, faces) pair or a trimesh, meshio, Open3D or "
        f"PyVista mesh, not {type(value).__name__}"
    )


_Result = TypeVar("_Result")


def mesh_arguments(*names: str) -> Callable[[Callable[..., _Result]], Callable[..., _Result]]:
    """Decorator: the named parameters of the decorated function go through :func:`as_mesh`,
    so that it takes any mesh-like value there (positionally or by keyword). The function's
    body sees a Mesh; its callers may pass anything :func:`as_mesh` takes, so the decorated
    function's parameters are not checked statically (its return type is)."""

    def decorate(function: Callable[..., _Result]) -> Callable[..., _Result]:
        parameters = list(inspect.signature(function).parameters)
        positions = [(parameters.index(name), name) for name in names]

        @functools.wraps(function)
        def wrapper(*args: Any, **kwargs: Any) -> _Result:
            if any(i < len(args) and not isinstance(args[i], Mesh) for i, _ in positions):
                converted = list(args)
                for i, name in positions:
                    if i < len(converted):
                        converted[i] = as_mesh(converted[i], name=name)
                args = tuple(converted)
            for _, name in positions:
                if name in kwargs:
                    kwargs[name] = as_mesh(kwargs[name], name=name)
            return function(*args, **kwargs)

        return wrapper

    return decorate


def concatenate(meshes: Sequence[MeshLike]) -> Mesh:
    """All ``meshes`` in one Mesh: vertices stacked in order, faces renumbered; per-vertex
    attributes that every mesh has are kept (stacked), others dropped. The meshes are not
    joined where they touch (see :func:`shapekit.repair.weld_vertices`)."""
    parts = [as_mesh(m, name=f"meshes[{i}]") for i, m in enumerate(meshes)]
    if not parts:
        return Mesh._from_arrays(np.zeros((0, 3)), np.zeros(1, np.int32), np.zeros(0, np.int32))
    n_vertices = np.cumsum([0] + [p.n_vertices for p in parts])
    n_corners = np.cumsum([0] + [len(p.face_indices) for p in parts])
    if n_vertices[-1] > np.iinfo(np.int32).max or n_corners[-1] > np.iinfo(np.int32).max:
        raise ValueError(f"meshes are limited to {np.iinfo(np.int32).max} vertices and face corners")
    points = np.concatenate([p.vertices for p in parts])
    offsets = np.concatenate([[0]] + [p.face_offsets[1:] + c for p, c in zip(parts, n_corners[:-1])]).astype(np.int32)
    indices = np.concatenate([p.face_indices + v for p, v in zip(parts, n_vertices[:-1])]).astype(np.int32)
    shared = set.intersection(*(set(p.attributes) for p in parts)) & set(_PER_VERTEX_ATTRIBUTES)
    attributes = {}
    for key in sorted(shared):
        values = [np.asarray(p.attributes[key]) for p in parts]
        if all(len(v) == p.n_vertices for v, p in zip(values, parts)) and len({v.shape[1:] for v in values}) == 1:
            attributes[key] = np.concatenate(values)
    return Mesh._from_arrays(points, offsets, indices, attributes)
