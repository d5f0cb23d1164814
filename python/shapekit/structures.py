"""The textbook mesh data structures, as conversions from a :class:`shapekit.Mesh`.

Each function takes a Mesh and returns a small frozen dataclass of numpy arrays (computed in
C++ on the half-edge mesh, with the GIL released, and handed to numpy without copies). Every
result knows its size: ``nbytes`` (all its arrays, each counted once) and ``bytes_per_vertex``
(``nbytes / mesh.n_vertices``); :func:`memory_report` lists them all side by side. Indices are
the half-edge mesh's: vertex ``v`` is ``mesh.vertices[v]``, face ``f`` is face ``f`` of the mesh,
edge ``e`` is ``mesh.edges[e]`` (half-edges ``2e`` and ``2e + 1``).

==========================  ===============================================================
function                    structure
==========================  ===============================================================
triangle_soup               face set (STL): 3 corner positions per triangle
indexed_face_set            shared vertex: vertex positions + faces as vertex indices
extended_shared_vertex      indexed face set + the neighbour face across each side + one face per vertex
winged_edge                 Baumgart's winged edge: 8 indices per edge, + vertex/face edge
quad_edge                   Guibas and Stolfi's quad-edge: 4 quarter-edges (onext + origin) per edge
corner_table                Rossignac's corner table: V and O per corner (triangles only)
triangle_strips             OpenMesh's stripifier (OpenMesh/Tools/Utils/StripifierT.hh)
triangle_fans               a greedy cover by triangle fans
quad_strips                 a greedy cover of a quad mesh by quad strips
vertex_table / edge_table / face_table   the polygon tables (thin wrappers over Mesh)
==========================  ===============================================================

Memory per vertex
-----------------
Botsch, Kobbelt, Pauly, Alliez and Lévy (*Polygon Mesh Processing*, 2010, ch. 2) count bytes
per vertex for a triangle mesh with F ≈ 2V faces and E ≈ 3V edges, 32-bit floats and indices.
Our arrays hold float64 coordinates (24 bytes a vertex instead of 12) and int32 indices, so
the measured figures differ predictably. For a closed genus-0 triangle mesh (F = 2V - 4,
E = 3V - 6) our sizes are exactly (the tests assert these):

======================  ==========  =====================================  ==============
structure               textbook    ours: bytes                            bunny (V=3485)
======================  ==========  =====================================  ==============
triangle_soup           72          72 F (9 float64 per triangle)          143.92
indexed_face_set        36          24 V + 12 F                            47.99
extended_shared_vertex  64          24 V + 4 V + 24 F                      75.97
winged_edge             120         24 V + 4 V + 4 F + 32 E                131.94
quad_edge               (120)       24 V + 4 V + 4 F + 32 E                131.94
corner_table            (60)        24 V + 24 F (V and O: 3 F int32 each)  71.97
halfedge (OpenMesh)     96 – 144    24 V + 4 V + 4 F + 32 E + (V+H+E+F)    143.93
polygon tables          —           24 V + 8 E + 4 (F + 1) + 12 F          79.97
======================  ==========  =====================================  ==============

(per vertex for genus 0: 144 - 288/V, 48 - 48/V, 76 - 96/V, 132 - 208/V, 72 - 96/V,
144 - 230/V, 80 - 108/V.) With 12-byte positions and F = 2V, E = 3V the same formulas give the
textbook figures: 72, 36, 64 for the extended shared vertex (12 + 4 bytes a vertex, 24 a face,
as the course text "Geometric Models" counts it), 120, and 120 for OpenMesh's half-edge
connectivity, inside the book's 96 – 144 range. The corner table's figure in parentheses is
counted the same way, not quoted: 12 (positions) + 24 (V: 3F = 6V ints) + 24 (O, as many) = 60
-- a figure of 36 (12 + 24) would count only one of V and O; V alone is exactly the
shared-vertex face array. The quad-edge's is too: 12 + 4 + 8 (a quarter-edge per vertex and per
face) + 96 (four onext and four origin indices per edge), the winged edge's size.

The ``halfedge`` figure is an estimate of what OpenMesh's ArrayKernel stores, made from the
element counts: sizeof of its Vertex (an outgoing half-edge handle, 4 bytes), Edge (two
Halfedge items of face, to-vertex, next and prev handles: 32 bytes) and Face (4 bytes) items,
plus every property as OpenMesh reports its size (the float64 points; the empty per-element
traits data, which a std::vector still stores at 1 byte per element — the (V + H + E + F)
term). It leaves out std::vector over-allocation and shapekit's own CSR copy of the faces.

Triangle strips and fans are measured the same way (positions + CSR strips/fans); what they
save is index traffic: see ``vertices_per_triangle`` (3 for separate triangles, about
1 + 2/L for strips of L triangles); quad strips ``vertices_per_quad`` (4 for separate quads,
2 + 2/L for strips of L quads).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Dict, Iterator, List, Optional, Union, cast

import numpy as np
from numpy.typing import ArrayLike

from . import _checks, _core
from .mesh import Csr, Mesh, mesh_arguments
from .reference import structures as _reference

__all__ = [
    "CornerTable",
    "ExtendedSharedVertex",
    "IndexedFaceSet",
    "QuadEdge",
    "QuadStrips",
    "TEXTBOOK_BYTES_PER_VERTEX",
    "TriangleFans",
    "quad_edge",
    "quad_strips",
    "TriangleSoup",
    "TriangleStrips",
    "WingedEdge",
    "corner_table",
    "edge_table",
    "extended_shared_vertex",
    "face_table",
    "halfedge_storage",
    "indexed_face_set",
    "memory_report",
    "triangle_fans",
    "triangle_soup",
    "triangle_strips",
    "vertex_table",
    "winged_edge",
]

_S = _core.structures

# Botsch et al., Polygon Mesh Processing (2010), ch. 2: bytes per vertex of a triangle mesh,
# 32-bit floats and indices, F = 2V, E = 3V. The half-edge figure is a range (96 to 144).
TEXTBOOK_BYTES_PER_VERTEX: Dict[str, Any] = {
    "triangle_soup": 72,
    "indexed_face_set": 36,
    "halfedge": (96, 144),
    "winged_edge": 120,
    # The course text "Geometric Models": 16 bytes a vertex (position, one face) + 24 a face.
    "extended_shared_vertex": 64,
    # Not in the book's table: counted the same way, 12 + 24 (V) + 24 (O).
    "corner_table": 60,
    # Nor the quad-edge: 12 + 4 (vertex edge) + 8 (face edge) + 96 (8 indices per edge).
    "quad_edge": 120,
}


def _arrays(value: Any) -> Iterator[np.ndarray]:
    if isinstance(value, np.ndarray):
        yield value
    elif isinstance(value, tuple):  # Csr
        for item in value:
            yield from _arrays(item)


def _step_in_group(index: ArrayLike, size: int, step: int) -> np.ndarray:
    """The element ``step`` places further round the group of ``size`` consecutive indices that
    ``index`` belongs to (a quad-edge's four quarter-edges, a triangle's three corners)."""
    i = np.asarray(index)
    return np.asarray(size * (i // size) + (i + step) % size)


class _Measured:
    """Size accounting shared by the structures: every array field counted once."""

    n_vertices: int

    @property
    def nbytes(self) -> int:
        """Bytes of all the structure's arrays (an array shared by two fields counts once)."""
        seen: Dict[int, int] = {}
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            for a in _arrays(getattr(self, f.name)):
                seen[id(a)] = a.nbytes
        return sum(seen.values())

    @property
    def bytes_per_vertex(self) -> float:
        """``nbytes / n_vertices`` (nan for a mesh without vertices)."""
        return self.nbytes / self.n_vertices if self.n_vertices else float("nan")


def _field(doc: str) -> Any:
    return dataclasses.field(metadata={"doc": doc})


@dataclass(frozen=True, eq=False)
class TriangleSoup(_Measured):
    """The face set: ``corners`` (t, 3, 3) float64, triangle t's three corner positions in
    winding order. Polygon faces are fan-triangulated, (c0, ci, ci+1); ``face_of_triangle``
    (t,) int32 then names each triangle's face (None for a triangle mesh, where t = f)."""

    corners: np.ndarray
    face_of_triangle: Optional[np.ndarray]
    n_vertices: int

    @property
    def n_triangles(self) -> int:
        return len(self.corners)


@dataclass(frozen=True, eq=False)
class IndexedFaceSet(_Measured):
    """The shared-vertex representation: ``vertices`` (n, 3) float64 and ``faces``, an (m, 3)
    int32 array for a triangle mesh (its CSR offsets 0, 3, 6, ... left implicit) or a
    :class:`~shapekit.Csr` for a polygon mesh."""

    vertices: np.ndarray
    faces: Union[np.ndarray, Csr]
    n_vertices: int

    def face_csr(self) -> Csr:
        """The faces as CSR whatever their sizes."""
        return _as_csr(self.faces)


@dataclass(frozen=True, eq=False)
class ExtendedSharedVertex(_Measured):
    """The indexed face set plus, for each face, the face across each of its sides, and for
    each vertex one face using it (the course texts' face-based connectivity). ``neighbors``
    has the layout of ``faces`` ((m, 3) int32 for triangles, CSR sharing the faces' offsets for
    polygons); entry k is the face across the side opposite corner k, the side from corner
    k + 1 to corner k + 2 (cyclically, which for polygons is the side leaving the next corner),
    -1 on the boundary. ``vertex_face`` (n,) int32: the smallest-numbered face using each
    vertex, -1 for an isolated vertex. For the text's tetrahedron (faces 0 1 2, 0 2 3, 0 3 1,
    3 2 1) the neighbours are 3 1 2, 3 2 0, 3 0 1, 0 2 1 and the vertex faces 0 0 0 1."""

    vertices: np.ndarray
    faces: Union[np.ndarray, Csr]
    neighbors: Union[np.ndarray, Csr]
    vertex_face: np.ndarray
    n_vertices: int


@dataclass(frozen=True, eq=False)
class QuadEdge(_Measured):
    """Guibas and Stolfi's quad-edge (1985). Edge e has four quarter-edges q = 4e + r, each the
    previous turned by 90°: r = 0 is the edge ``Mesh.edges[e]`` (start -> end), r = 2 its
    reverse, r = 1 the dual edge from the face on the right of r = 0 to the face on its left, r = 3
    back. ``onext`` (4e,) int32: the next quarter-edge counter-clockwise around q's origin (seen
    from outside); ``data`` (4e,) int32: that origin, a vertex for even r, a face for odd r (-1
    for a hole: its boundary loop is the dual vertex). ``vertex_edge`` (n,): a quarter-edge
    leaving each vertex (a boundary one for boundary vertices, -1 if isolated); ``face_edge``
    (m,): the quarter-edge from the face's corner 0 to its corner 1, with the face on its left.
    The operators are :meth:`rot`, :meth:`sym`, :meth:`onext`, :meth:`lnext` and the origin /
    destination / left / right lookups; :meth:`faces` walks ``lnext`` and gives the mesh's faces
    back, :meth:`to_mesh` the mesh. ``vertices`` (n, 3) float64."""

    vertices: np.ndarray
    onext_table: np.ndarray
    data: np.ndarray
    vertex_edge: np.ndarray
    face_edge: np.ndarray
    n_vertices: int

    @staticmethod
    def rot(q: ArrayLike) -> np.ndarray:
        return _step_in_group(q, 4, 1)

    @staticmethod
    def sym(q: ArrayLike) -> np.ndarray:
        return _step_in_group(q, 4, 2)

    @staticmethod
    def rot_inverse(q: ArrayLike) -> np.ndarray:
        return _step_in_group(q, 4, 3)

    def onext(self, q: ArrayLike) -> np.ndarray:
        return np.asarray(self.onext_table[np.asarray(q)])

    def lnext(self, q: ArrayLike) -> np.ndarray:
        """The next quarter-edge counter-clockwise around the face on q's left: rot(onext(rot⁻¹ q))."""
        return self.rot(self.onext(self.rot_inverse(q)))

    def origin(self, q: ArrayLike) -> np.ndarray:
        return np.asarray(self.data[np.asarray(q)])

    def destination(self, q: ArrayLike) -> np.ndarray:
        return np.asarray(self.data[self.sym(q)])

    def left(self, q: ArrayLike) -> np.ndarray:
        return np.asarray(self.data[self.rot_inverse(q)])

    def right(self, q: ArrayLike) -> np.ndarray:
        return np.asarray(self.data[self.rot(q)])

    def faces(self) -> Csr:
        """The faces as CSR of vertex indices, each walked by ``lnext`` from ``face_edge``."""
        sizes = np.zeros(len(self.face_edge), dtype=np.int64)
        q = self.face_edge.astype(np.int64)
        rings = []
        active = np.ones(len(q), dtype=bool)
        current = q.copy()
        while active.any():
            rings.append(np.where(active, self.origin(current), -1))
            sizes += active
            current = np.where(active, self.lnext(current), current)
            active &= current != q
            if len(rings) > len(self.onext_table) + 1:
                raise ValueError("quad-edge: a face's lnext walk does not close")
        if not rings:
            return Csr(np.zeros(len(q) + 1, dtype=np.int32), np.zeros(0, dtype=np.int32))
        table = np.stack(rings, axis=1)
        offsets = np.r_[0, np.cumsum(sizes)].astype(np.int32)
        return Csr(offsets, table[table >= 0].astype(np.int32) if table.size else table.reshape(-1))

    def to_mesh(self) -> Mesh:
        """The mesh back from the quad-edge: its vertices and :meth:`faces`."""
        faces = self.faces()
        return Mesh(self.vertices.copy(), faces)


@dataclass(frozen=True, eq=False)
class WingedEdge(_Measured):
    """Baumgart's winged edge (1975) with faces traversed counter-clockwise (seen from outside).

    ``edges`` (e, 8) int32, one row per edge e, columns (see the ``START`` ... constants):

    * ``vertex_start``, ``vertex_end``: e runs start -> end (as ``Mesh.edges``, half-edge 2e);
    * ``face_left``: the face that traverses e start -> end (on the left walking along e, with
      the outward normal up); ``face_right``: the face that traverses e end -> start;
    * ``edge_left_prev``, ``edge_left_next``: the edges before and after e in face_left's
      counter-clockwise traversal (Baumgart's clockwise and counter-clockwise wings as seen
      from that face's side); ``edge_right_prev``, ``edge_right_next``: the same in face_right.

    A face absent on a side (boundary) is -1, and so are its two wings. ``vertex_edge`` (n,):
    one edge at each vertex (a boundary edge for boundary vertices; -1 if isolated).
    ``face_edge`` (m,): the edge from the face's corner 0 to its corner 1.
    ``vertices`` (n, 3) float64 are part of the structure (and of its size)."""

    vertices: np.ndarray
    edges: np.ndarray
    vertex_edge: np.ndarray
    face_edge: np.ndarray
    n_vertices: int

    START, END, FACE_LEFT, FACE_RIGHT, LEFT_PREV, LEFT_NEXT, RIGHT_PREV, RIGHT_NEXT = range(8)
    COLUMNS = (
        "vertex_start",
        "vertex_end",
        "face_left",
        "face_right",
        "edge_left_prev",
        "edge_left_next",
        "edge_right_prev",
        "edge_right_next",
    )

    def column(self, name: str) -> np.ndarray:
        """A column of ``edges`` by name (a view)."""
        return self.edges[:, self.COLUMNS.index(name)]

    def face_loop(self, f: int) -> List[int]:
        """The edges of face ``f`` in counter-clockwise order, walked through the wings from
        ``face_edge[f]``."""
        start = int(self.face_edge[f])
        e, out = start, cast(List[int], [])
        while len(out) <= len(self.edges):
            out.append(e)
            row = self.edges[e]
            e = int(row[self.LEFT_NEXT] if row[self.FACE_LEFT] == f else row[self.RIGHT_NEXT])
            if e == start or e < 0:
                break
        return out


@dataclass(frozen=True, eq=False)
class CornerTable(_Measured):
    """Rossignac's corner table of a triangle mesh. Corner c = 3f + k is corner k of face f;
    ``V`` (3m,) int32 its vertex; ``O`` (3m,) int32 the opposite corner, the corner facing c
    across the edge (next(c), prev(c)) in the neighbouring triangle, -1 on the boundary.
    next(c) = 3 (c // 3) + (c + 1) % 3, prev(c) = next(next(c)). ``vertices`` (n, 3) float64."""

    vertices: np.ndarray
    V: np.ndarray
    O: np.ndarray
    n_vertices: int

    @staticmethod
    def next(c: ArrayLike) -> np.ndarray:
        return _step_in_group(c, 3, 1)

    @staticmethod
    def prev(c: ArrayLike) -> np.ndarray:
        return _step_in_group(c, 3, 2)

    @staticmethod
    def triangle(c: ArrayLike) -> np.ndarray:
        return np.asarray(np.asarray(c) // 3)


class _Cover(_Measured):
    """Statistics shared by strips and fans (``cover`` is the CSR of the strips or fans)."""

    vertices: np.ndarray

    def _cover(self) -> Csr:
        raise NotImplementedError

    def triangles(self) -> np.ndarray:
        """(t, 3) int32 decoded triangles (degenerate ones dropped), in cover order."""
        raise NotImplementedError

    @property
    def n_triangles(self) -> int:
        return len(self.triangles())

    @property
    def count(self) -> int:
        """Number of strips or fans."""
        return len(self._cover().offsets) - 1

    @property
    def mean_length(self) -> float:
        """Average triangles per strip or fan."""
        return self.n_triangles / self.count if self.count else 0.0

    @property
    def mean_vertices(self) -> float:
        """Average vertex indices per strip or fan."""
        return len(self._cover().indices) / self.count if self.count else 0.0

    @property
    def vertices_per_triangle(self) -> float:
        """Vertex indices sent per triangle drawn (3 for separate triangles)."""
        t = self.n_triangles
        return len(self._cover().indices) / t if t else 0.0


@dataclass(frozen=True, eq=False)
class TriangleStrips(_Cover):
    """Triangle strips from OpenMesh's ``StripifierT`` (polygon meshes: on their fan
    triangulation). ``strips`` CSR of vertex indices; strip s0 s1 s2 ... draws (s_i, s_i+1,
    s_i+2) for even i and (s_i+1, s_i, s_i+2) for odd i (alternating winding), skipping the
    degenerate triangle the stripifier makes by repeating a strip's first vertex to fix its
    parity. ``vertices`` (n, 3) float64."""

    vertices: np.ndarray
    strips: Csr
    n_vertices: int

    def _cover(self) -> Csr:
        return self.strips

    def triangles(self) -> np.ndarray:
        return _reference.strip_triangles(*self.strips).astype(np.int32)


@dataclass(frozen=True, eq=False)
class TriangleFans(_Cover):
    """A greedy cover by triangle fans (polygon meshes: their fan triangulation): repeatedly
    the vertex with the most uncovered triangles (smallest index on ties) emits each maximal
    run of consecutive uncovered triangles around it. ``fans`` CSR: centre, then the rim
    r0 r1 ... rk, drawing (centre, r_i, r_i+1); a full ring closes with rk = r0.
    ``vertices`` (n, 3) float64."""

    vertices: np.ndarray
    fans: Csr
    n_vertices: int

    def _cover(self) -> Csr:
        return self.fans

    def triangles(self) -> np.ndarray:
        return _reference.fan_decoded_triangles(*self.fans).astype(np.int32)


@dataclass(frozen=True, eq=False)
class QuadStrips(_Cover):
    """Quad strips of a quad mesh: ``strips`` CSR of rungs, strip r0 r1 r2 r3 ... drawing the
    quads (r(2i), r(2i+1), r(2i+3), r(2i+2)) counter-clockwise (OpenGL's GL_QUAD_STRIP
    order), each quad sharing its rung (r(2i+2), r(2i+3)) with the next. A greedy cover: the
    lowest-numbered uncovered quad seeds a strip grown backwards, then forwards, across
    opposite sides. ``triangles`` splits each quad (a, b, c, d) into (a, b, c), (a, c, d).
    ``vertices`` (n, 3) float64."""

    vertices: np.ndarray
    strips: Csr
    n_vertices: int

    def _cover(self) -> Csr:
        return self.strips

    def quads(self) -> np.ndarray:
        """(q, 4) int32 decoded quads, in strip order."""
        return _reference.quad_strip_quads(*self.strips).astype(np.int32)

    def triangles(self) -> np.ndarray:
        q = self.quads()
        return np.concatenate([q[:, [0, 1, 2]], q[:, [0, 2, 3]]]).astype(np.int32)

    @property
    def n_quads(self) -> int:
        return len(self.quads())

    @property
    def mean_length(self) -> float:
        """Average quads per strip."""
        return self.n_quads / self.count if self.count else 0.0

    @property
    def vertices_per_quad(self) -> float:
        """Vertex indices sent per quad: 4 for separate quads, 2 + 2 / L for strips of L."""
        return len(self.strips.indices) / self.n_quads if self.n_quads else float("nan")


# ---------------------------------------------------------------------------------- helpers
def _as_csr(faces: Union[np.ndarray, Csr]) -> Csr:
    if isinstance(faces, Csr):
        return faces
    m, k = faces.shape
    return Csr(np.arange(0, k * m + 1, k, dtype=np.int32), faces.reshape(-1))


def _face_layout(mesh: Mesh, per_corner: np.ndarray, offsets: Optional[np.ndarray] = None) -> Union[np.ndarray, Csr]:
    """(m, 3) for a triangle mesh, else CSR (with the given offsets array, to share it)."""
    if mesh.is_triangle_mesh:
        return per_corner.reshape(-1, 3)
    return Csr(mesh.face_offsets if offsets is None else offsets, per_corner)


def _vertices(mesh: Mesh) -> np.ndarray:
    # The structure's own copy: Mesh.vertices is a live view on the half-edge storage.
    return np.array(mesh.vertices, dtype=np.float64, order="C")


# ------------------------------------------------------------------------------ conversions
@mesh_arguments("mesh")
def triangle_soup(mesh: Mesh) -> TriangleSoup:
    """The face set (STL-style): see :class:`TriangleSoup`."""
    corners, face_of_triangle = _S.triangle_soup(mesh._he)
    return _checks.structures.triangle_soup(TriangleSoup(corners, face_of_triangle, mesh.n_vertices), mesh)


@mesh_arguments("mesh")
def indexed_face_set(mesh: Mesh) -> IndexedFaceSet:
    """The shared-vertex representation: see :class:`IndexedFaceSet`."""
    csr = Csr(mesh.face_offsets, mesh.face_indices)
    if mesh.is_triangle_mesh:
        faces: Union[np.ndarray, Csr] = mesh.face_indices.reshape(-1, 3).copy()
    else:
        faces = Csr(csr.offsets.copy(), csr.indices.copy())
    return IndexedFaceSet(_vertices(mesh), faces, mesh.n_vertices)


@mesh_arguments("mesh")
def extended_shared_vertex(mesh: Mesh) -> ExtendedSharedVertex:
    """Indexed face set plus per-face neighbours: see :class:`ExtendedSharedVertex`."""
    ifs = indexed_face_set(mesh)
    neighbors = _S.face_neighbors(mesh._he)
    vertex_face = _S.vertex_first_faces(mesh._he)
    shared = ifs.faces.offsets if isinstance(ifs.faces, Csr) else None  # polygon meshes only
    result = ExtendedSharedVertex(
        ifs.vertices, ifs.faces, _face_layout(mesh, neighbors, shared), vertex_face, mesh.n_vertices
    )
    return _checks.structures.extended_shared_vertex(result, mesh)


@mesh_arguments("mesh")
def winged_edge(mesh: Mesh) -> WingedEdge:
    """Baumgart's winged-edge table: see :class:`WingedEdge`."""
    edges, vertex_edge, face_edge = _S.winged_edge(mesh._he)
    result = WingedEdge(_vertices(mesh), edges, vertex_edge, face_edge, mesh.n_vertices)
    return _checks.structures.winged_edge(result, mesh)


@mesh_arguments("mesh")
def quad_edge(mesh: Mesh) -> QuadEdge:
    """Guibas and Stolfi's quad-edge of any polygon mesh: see :class:`QuadEdge`."""
    onext, data, vertex_edge, face_edge = _S.quad_edge(mesh._he)
    result = QuadEdge(_vertices(mesh), onext, data, vertex_edge, face_edge, mesh.n_vertices)
    return _checks.structures.quad_edge(result, mesh)


@mesh_arguments("mesh")
def quad_strips(mesh: Mesh) -> QuadStrips:
    """A greedy quad-strip cover of a quad mesh: see :class:`QuadStrips`. ValueError naming
    the first face that is not a quad."""
    result = QuadStrips(_vertices(mesh), Csr(*_S.quad_strips(mesh._he)), mesh.n_vertices)
    return _checks.structures.quad_strips(result, mesh)


@mesh_arguments("mesh")
def corner_table(mesh: Mesh) -> CornerTable:
    """Rossignac's corner table: see :class:`CornerTable`. ValueError naming the first
    non-triangle face for polygon meshes."""
    V, O = _S.corner_table(mesh._he)
    result = CornerTable(_vertices(mesh), V, O, mesh.n_vertices)
    return _checks.structures.corner_table(result, mesh)


@mesh_arguments("mesh")
def triangle_strips(mesh: Mesh) -> TriangleStrips:
    """Triangle strips by OpenMesh's stripifier: see :class:`TriangleStrips`."""
    result = TriangleStrips(_vertices(mesh), Csr(*_S.triangle_strips(mesh._he)), mesh.n_vertices)
    return _checks.structures.triangle_strips(result, mesh)


@mesh_arguments("mesh")
def triangle_fans(mesh: Mesh) -> TriangleFans:
    """A greedy triangle-fan cover: see :class:`TriangleFans`."""
    result = TriangleFans(_vertices(mesh), Csr(*_S.triangle_fans(mesh._he)), mesh.n_vertices)
    return _checks.structures.triangle_fans(result, mesh)


# ---------------------------------------------------------------------------- polygon tables
@mesh_arguments("mesh")
def vertex_table(mesh: Mesh) -> np.ndarray:
    """The vertex table: (n, 3) float64 positions (a copy)."""
    return _vertices(mesh)


@mesh_arguments("mesh")
def edge_table(mesh: Mesh) -> np.ndarray:
    """The edge table: (e, 2) int32, edge e's two vertices (``Mesh.edges``)."""
    return mesh.edges


@mesh_arguments("mesh")
def face_table(mesh: Mesh) -> Csr:
    """The face table: face f's edges as CSR, entry k joining corner k and k + 1 (``Mesh.face_edges``)."""
    return mesh.face_edges()


# ------------------------------------------------------------------------------------ memory
@mesh_arguments("mesh")
def halfedge_storage(mesh: Mesh) -> Dict[str, Any]:
    """What OpenMesh's ArrayKernel stores for the mesh (an estimate from the element counts):
    ``item_sizes`` (bytes of one Vertex, Halfedge, Edge and Face item), ``connectivity_bytes``
    (V·Vertex + E·Edge + F·Face; an Edge holds its two Halfedges), ``properties`` (name ->
    bytes, as OpenMesh reports them; the per-element traits data at sizeof each) and
    ``total_bytes``."""
    k = _S.kernel_storage(mesh._he)
    return {
        "item_sizes": {"vertex": k.vertex_item, "halfedge": k.halfedge_item, "edge": k.edge_item, "face": k.face_item},
        "connectivity_bytes": k.connectivity_bytes,
        "properties": dict(k.properties),
        "total_bytes": k.total_bytes,
    }


@mesh_arguments("mesh")
def memory_report(mesh: Mesh) -> Dict[str, float]:
    """Bytes per vertex of every structure for this mesh, by name (the functions' names, plus
    ``polygon_tables`` = vertex + edge + face table, and ``halfedge`` = OpenMesh's own storage,
    estimated by :func:`halfedge_storage`). ``corner_table`` is left out for polygon meshes.
    The module docstring compares the figures with the textbook's."""
    n = mesh.n_vertices

    def per_vertex(nbytes: int) -> float:
        return nbytes / n if n else float("nan")

    report: Dict[str, float] = {
        "triangle_soup": triangle_soup(mesh).bytes_per_vertex,
        "indexed_face_set": indexed_face_set(mesh).bytes_per_vertex,
        "extended_shared_vertex": extended_shared_vertex(mesh).bytes_per_vertex,
        "winged_edge": winged_edge(mesh).bytes_per_vertex,
        "quad_edge": quad_edge(mesh).bytes_per_vertex,
    }
    if mesh.is_triangle_mesh:
        report["corner_table"] = corner_table(mesh).bytes_per_vertex
    report["triangle_strips"] = triangle_strips(mesh).bytes_per_vertex
    report["triangle_fans"] = triangle_fans(mesh).bytes_per_vertex
    if mesh.n_faces and np.all(np.diff(mesh.face_offsets) == 4):
        report["quad_strips"] = quad_strips(mesh).bytes_per_vertex
    tables = {
        "vertex_table": vertex_table(mesh).nbytes,
        "edge_table": edge_table(mesh).nbytes,
        "face_table": sum(a.nbytes for a in face_table(mesh)),
    }
    for name, nbytes in tables.items():
        report[name] = per_vertex(nbytes)
    report["polygon_tables"] = per_vertex(sum(tables.values()))
    report["halfedge"] = per_vertex(halfedge_storage(mesh)["total_bytes"])
    return report
