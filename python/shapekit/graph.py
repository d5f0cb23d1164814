"""A polygon mesh read as a graph (V, E): shortest edge paths between vertices (Dijkstra in C++
over edge lengths or hop counts), connected components, planarity of the mesh's graph by
Euler's formula with the outer face counted, and the count relations of triangle and quad
meshes (3F = 2E, E ~ 3V, F ~ 2V, mean valence below 6 or 4) as a report.

Everything works on the mesh's arrays as stored (the half-edge structure is not built), so a
non-manifold mesh or a polygon soup is a graph too. Edges are the distinct undirected pairs of
consecutive face corners; lengths are in the units of the vertices. In checked mode results
are compared with ``shapekit.reference.graph``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _checks, _core
from .mesh import Mesh, as_mesh

__all__ = [
    "edges",
    "ShortestPath",
    "shortest_path",
    "distances",
    "components",
    "Planarity",
    "planarity",
    "is_planar",
    "CountReport",
    "count_report",
]


def _mesh_arrays(mesh: Any) -> Tuple[Mesh, np.ndarray, np.ndarray, np.ndarray]:
    mesh = as_mesh(mesh)
    return mesh, np.ascontiguousarray(mesh.vertices, dtype=float), mesh.face_offsets, mesh.face_indices


def edges(mesh: Any) -> np.ndarray:
    """The graph's edge set E: (n_edges, 2) int32 rows (u, v) with u < v, sorted, one per
    distinct pair of consecutive face corners (repeated corners make no edge)."""
    mesh, points, offsets, indices = _mesh_arrays(mesh)
    result = _core.graph.mesh_edges(len(points), offsets, indices)
    return _checks.graph.edges(result, offsets, indices)


def _vertex(v: Any, n: int, what: str) -> int:
    if isinstance(v, bool) or not float(v).is_integer() or not 0 <= v < n:
        raise ValueError(f"{what} must be a vertex index in [0, {n}), got {v!r}")
    return int(v)


def _weight(weight: str, points: np.ndarray) -> Optional[np.ndarray]:
    if weight not in ("length", "hops"):
        raise ValueError(f"weight must be 'length' or 'hops', got {weight!r}")
    return points if weight == "length" else None


@dataclass(frozen=True)
class ShortestPath:
    """A shortest edge path: ``vertices`` (int64, source first, target last; empty when the
    target cannot be reached) and its ``length`` (sum of edge lengths, or the number of edges
    for ``weight="hops"``; inf when unreachable)."""

    vertices: np.ndarray
    length: float

    @property
    def n_edges(self) -> int:
        return max(len(self.vertices) - 1, 0)


def _walk_back(previous: np.ndarray, target: int) -> np.ndarray:
    path = [target]
    while previous[path[-1]] >= 0:
        path.append(int(previous[path[-1]]))
    return np.array(path[::-1], dtype=np.int64)


def shortest_path(mesh: Any, source: int, target: int, *, weight: str = "length") -> ShortestPath:
    """The shortest path along mesh edges from vertex ``source`` to vertex ``target`` by
    Dijkstra's algorithm (C++, GIL released; stops once the target is settled). ``weight``:
    ``"length"`` (Euclidean edge lengths) or ``"hops"`` (every edge counts 1). Among equally
    short paths the one through smaller vertex indices is taken, so the result is deterministic."""
    mesh, points, offsets, indices = _mesh_arrays(mesh)
    n = len(points)
    s, t = _vertex(source, n, "source"), _vertex(target, n, "target")
    e = _core.graph.mesh_edges(n, offsets, indices)
    w = _weight(weight, points)
    distance, previous = _core.graph.dijkstra(w, n, e, np.array([s], dtype=np.int32), t)
    result = (
        ShortestPath(_walk_back(previous, t), float(distance[t]))
        if np.isfinite(distance[t])
        else ShortestPath(np.zeros(0, dtype=np.int64), float("inf"))
    )
    return _checks.graph.shortest_path(result, w, n, e, s, t)


def distances(mesh: Any, sources: Union[int, Sequence[int]], *, weight: str = "length") -> np.ndarray:
    """(n_vertices,) float64 edge-path distance from the nearest of ``sources`` (one vertex or
    several) to every vertex: the graph distance of :func:`shortest_path` (inf where no path
    exists)."""
    mesh, points, offsets, indices = _mesh_arrays(mesh)
    n = len(points)
    src = np.atleast_1d(np.asarray(sources)).reshape(-1)
    src = np.array([_vertex(v, n, "source") for v in src], dtype=np.int32)
    e = _core.graph.mesh_edges(n, offsets, indices)
    w = _weight(weight, points)
    result, _ = _core.graph.dijkstra(w, n, e, src, -1)
    return _checks.graph.distances(result, w, n, e, src)


def components(mesh: Any) -> np.ndarray:
    """(n_vertices,) int32 connected-component label of every vertex of the edge graph, numbered
    0, 1, ... in the order of each component's smallest vertex; a vertex on no edge is a
    component of its own."""
    mesh, points, offsets, indices = _mesh_arrays(mesh)
    e = _core.graph.mesh_edges(len(points), offsets, indices)
    result = _core.graph.components(len(points), e)
    return _checks.graph.components(result, len(points), e)


@dataclass(frozen=True)
class Planarity:
    """Euler's formula per connected component of a mesh's graph, with the outer face counted.

    A component drawn in the plane by its own faces has every boundary loop as one more face
    of the plane (one of them the surrounding, outer face; a closed component gives one of its
    faces that role), and then V - E + F = 2. ``euler`` holds V - E + F + (boundary loops) per
    component; ``planar`` is True when every component gives 2. ``edge_bound`` is the necessary
    condition E <= 3V - 6 of simple planar graphs (V >= 3), per component."""

    n_components: int
    n_vertices: np.ndarray
    n_edges: np.ndarray
    n_faces: np.ndarray
    n_outer_faces: np.ndarray
    euler: np.ndarray
    edge_bound: np.ndarray
    planar: bool

    def __bool__(self) -> bool:
        return self.planar


def planarity(mesh: Any) -> Planarity:
    """Planarity of a manifold mesh's graph by Euler's formula, the outer face counted: each
    connected component of the graph is planar as drawn by its
    faces when V - E + F + b = 2, b its boundary loops (the holes and the outer face become
    faces of the plane). A disk or a closed genus-0 mesh is planar; a torus or a Moebius band is
    not drawn in the plane by its faces. Unreferenced vertices are left out. Raises ValueError on
    a non-manifold mesh (its faces do not define a drawing)."""
    mesh = as_mesh(mesh)
    report = mesh.topology()
    if not (report.is_edge_manifold and report.is_vertex_manifold):
        where = (
            f"edges {report.nonmanifold_edges[:5].tolist()}"
            if len(report.nonmanifold_edges)
            else f"vertices {report.nonmanifold_vertices[:5].tolist()}"
        )
        raise ValueError(f"planarity needs a manifold mesh; non-manifold {where}")
    points, offsets, indices = mesh.vertices, mesh.face_offsets, mesh.face_indices
    e = _core.graph.mesh_edges(len(points), offsets, indices)
    label = _core.graph.components(len(points), e)
    referenced = np.zeros(len(points), dtype=bool)
    referenced[indices] = True
    used = np.unique(label[referenced])
    k = len(used)
    relabel = np.full(label.max() + 1 if len(label) else 0, -1, dtype=np.int64)
    relabel[used] = np.arange(k)
    v = np.bincount(relabel[label[referenced]], minlength=k)
    ec = np.bincount(relabel[label[e[:, 0]]], minlength=k) if len(e) else np.zeros(k, dtype=np.int64)
    fc = (
        np.bincount(relabel[label[indices[offsets[:-1]]]], minlength=k) if mesh.n_faces else np.zeros(k, dtype=np.int64)
    )
    loops = [loop[0] for loop in report.boundary_loops]
    bc = (
        np.bincount(relabel[label[np.array(loops, dtype=np.int64)]], minlength=k)
        if loops
        else np.zeros(k, dtype=np.int64)
    )
    euler = v - ec + fc + bc
    bound = (ec <= 3 * v - 6) | (v < 3)
    return Planarity(k, v, ec, fc, bc, euler, bound, bool(k > 0 and (euler == 2).all()))


def is_planar(mesh: Any) -> bool:
    """True when :func:`planarity` finds every component's V - E + F (outer face counted) = 2."""
    return planarity(mesh).planar


@dataclass(frozen=True)
class CountReport:
    """The counts of a mesh's graph beside the relations they obey.

    For a closed mesh every edge lies on two faces, so the corners sum to 2E (3F = 2E for
    triangles, 4F = 2E for quads); with V - E + F = chi this gives, for triangle meshes,
    E = 3V - 3 chi and F = 2V - 2 chi (V : F : E ~ 1 : 2 : 3) and a mean valence 2E / V =
    6 - 6 chi / V, below 6 for chi > 0; for quad meshes E = 2V - 2 chi, F = V - chi and a mean
    valence 4 - 4 chi / V. ``relations`` lists (relation, left side, right side) with the
    values of this mesh."""

    n_vertices: int
    n_edges: int
    n_faces: int
    n_corners: int
    euler_characteristic: int
    face_size: Optional[int]
    mean_valence: float
    edges_per_vertex: float
    faces_per_vertex: float
    relations: List[Tuple[str, float, float]]

    def table(self) -> str:
        head = (
            f"V = {self.n_vertices}, E = {self.n_edges}, F = {self.n_faces}, "
            f"V - E + F = {self.euler_characteristic}, mean valence {self.mean_valence:.4f}"
        )
        rows = [f"  {name:<18} {left:>12g}  {right:>12g}" for name, left, right in self.relations]
        return "\n".join([head] + rows)

    def __str__(self) -> str:
        return self.table()


def count_report(mesh: Any) -> CountReport:
    """V, E, F of a mesh's graph (referenced vertices), the mean valence 2E / V and the text's
    count relations with both sides evaluated on this mesh: the corner count against 2E
    (3F = 2E on closed triangle meshes), E against 3V - 3 chi and F against 2V - 2 chi
    (triangles; 2V - 2 chi and V - chi for quads), and E / V ~ 3, F / V ~ 2 (1 for quads)."""
    mesh = as_mesh(mesh)
    points, offsets, indices = mesh.vertices, mesh.face_offsets, mesh.face_indices
    e = _core.graph.mesh_edges(len(points), offsets, indices)
    v = len(np.unique(indices))
    ne, nf, corners = len(e), mesh.n_faces, len(indices)
    chi = v - ne + nf
    sizes = np.unique(np.diff(offsets))
    size = int(sizes[0]) if len(sizes) == 1 else None

    def ratio(a: float, b: float) -> float:
        return float(a) / b if b else float("nan")

    relations: List[Tuple[str, float, float]] = [("corners = 2E", corners, 2 * ne)]
    if size == 3:
        relations += [
            ("3F = 2E", 3 * nf, 2 * ne),
            ("E = 3V - 3chi", ne, 3 * v - 3 * chi),
            ("F = 2V - 2chi", nf, 2 * v - 2 * chi),
            ("E / V ~ 3", ratio(ne, v), 3.0),
            ("F / V ~ 2", ratio(nf, v), 2.0),
            ("valence < 6", ratio(2 * ne, v), 6.0),
        ]
    elif size == 4:
        relations += [
            ("4F = 2E", 4 * nf, 2 * ne),
            ("E = 2V - 2chi", ne, 2 * v - 2 * chi),
            ("F = V - chi", nf, v - chi),
            ("E / V ~ 2", ratio(ne, v), 2.0),
            ("F / V ~ 1", ratio(nf, v), 1.0),
            ("valence < 4", ratio(2 * ne, v), 4.0),
        ]
    return CountReport(v, ne, nf, corners, chi, size, ratio(2 * ne, v), ratio(ne, v), ratio(nf, v), relations)
