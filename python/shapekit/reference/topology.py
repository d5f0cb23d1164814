"""Plain-numpy reference computation of the mesh topology report.

This module is independent of the C++ core and of OpenMesh; it uses only
numpy and ``scipy.sparse.csgraph.connected_components``.  Its definitions,
listed here, are the contract that the C++ core mirrors exactly.  They apply
to the mesh *as stored*: nothing is welded, no face is dropped, and
unreferenced vertices are counted in ``n_vertices``.

Notation
--------
``n`` stored vertices, ``m`` faces.  Face ``f`` with ``k >= 3`` corners has
vertices ``v_0 .. v_{k-1}``; its *corner* ``i`` is the pair (f, i) and
corners are numbered globally in CSR order.  The *half-edge* of corner ``i``
is ``v_i -> v_{(i+1) mod k}``.

Edges
-----
* A half-edge ``u -> v`` with ``u == v`` (repeated consecutive index, also
  last == first) is *degenerate*: it is not an edge and is counted nowhere
  (except that it joins its two corners into one fan, see below).
* The edges are the distinct undirected pairs ``{u, v}`` of the other
  half-edges; ``n_edges`` is their number.
* The *face-count* of an edge is the number of half-edges on it (a face
  using an edge twice counts twice).
* boundary edge: face-count 1.  ``n_boundary_edges`` counts them.
* non-manifold edge: face-count > 2.  ``nonmanifold_edges`` lists them as
  rows ``(u, v)``, ``u < v``, sorted lexicographically.
  ``is_edge_manifold`` = there is none.
* inconsistently oriented edge: face-count exactly 2 and both half-edges go
  the same way.  ``is_consistently_oriented`` = there is none (edges of
  face-count > 2 are not judged).  :func:`count_inconsistent_edges` counts
  them.

Pinch (non-manifold) vertices
-----------------------------
The corners at a vertex are partitioned into *fans*: two corners are in the
same fan when (transitively) they touch the same edge at that vertex, i.e.
corner ``i`` touches its outgoing edge ``{v_i, v_{i+1}}`` and its incoming
edge ``{v_{i-1}, v_i}``, and all corners touching one edge at one of its
endpoints are joined, whatever the edge's face-count or orientation.  In
addition the two corners of a degenerate half-edge ``u -> u`` are joined
(they are one geometric corner).  A referenced vertex whose corners form
more than one fan is a *pinch* vertex; ``nonmanifold_vertices`` lists them
sorted, ``is_vertex_manifold`` = there is none.  (Checked against the shared
data: cow 1, teapot 38, truck 55, catmark_nonman_edges 1 -- 3 without the
degenerate-half-edge rule --, beetle 0, catmark_fan 0.)

Components
----------
Faces are connected when they share a *vertex* (transitively).
``n_components`` is the number of connected components of faces;
unreferenced vertices form no component.  (Sharing an edge instead gives
teapot 19 / truck 59 / catmark_nonman_edges 10, which the data's README
contradicts.)

Euler characteristic and genus
------------------------------
``euler_characteristic = V_ref - E + F`` with ``V_ref`` the referenced
vertices.  ``genus`` is ``None`` unless the mesh is edge-manifold,
vertex-manifold and orientable; then it is ``sum_c (2 - chi_c - b_c) / 2``
over components ``c``, with ``chi_c`` the component's ``V_ref - E + F`` and
``b_c`` its number of boundary loops.  If some term is negative or not an
integer (possible only with degenerate faces), or a face has fewer than 3
distinct vertices, ``genus`` is ``None``.  A mesh without faces has genus 0.

Boundary loops
--------------
``n_boundary_loops`` is the number of connected components of the graph
whose edges are the boundary edges (this is what the data's README counts:
e.g. teapot 10, truck 144, catmark_fan 1; pairing at fans alone would give
25, 153 and 2).  ``boundary_loops`` has one int64 vertex array per such
component, built as follows:

1. *Ends.*  Boundary edge ``e`` has one half-edge ``t -> h`` from corner
   ``i``; its end at ``t`` belongs to corner ``i``, its end at ``h`` to the
   next corner of the face.  Each end has the fan (above) of its corner; a
   fan is identified by its smallest global corner number.
2. *Pairing at each vertex.*  The ends at a vertex are sorted by (fan id,
   other endpoint of the edge).  Within a fan, ends are paired 1st-2nd,
   3rd-4th, ...; the last end of a fan with an odd number is left over.  The
   left-over ends of the vertex, in fan-id order, are paired the same way;
   a final left-over end is *terminal*.  (At an ordinary boundary vertex the
   two ends of its one fan are paired; at a pinch the two edges of each
   fan are paired.)
3. *Trails.*  Following pairings gives trails.  First the open ones: from
   each terminal end, in increasing vertex order, unless already used, walk
   until the other terminal end.  Then the closed ones: for each unused
   boundary edge in increasing ``(u, v)`` order, start at the tail ``t`` of
   its half-edge, traverse it ``t -> h`` and follow pairings until back.
   Trails are vertex lists (a closed one without its closing vertex).
4. *Splicing.*  Per boundary component, the base sequence is the
   concatenation of its open trails in the order found, or, if it has none,
   its first closed trail found.  Then positions ``i = 0, 1, ...`` of the
   sequence are scanned (the sequence grows); if an unused closed trail of
   the component passes through the vertex ``x`` at position ``i``, the one
   found first is rotated to start at its first occurrence of ``x`` and
   inserted before position ``i``; the scan goes on at ``i + 1``.
5. Components are listed in increasing order of their smallest vertex.

So where every boundary vertex has an even number of boundary edges (always
the case for manifold meshes) each loop is a closed walk using each of its
boundary edges once (``loop[j] -> loop[j+1]`` and ``loop[-1] -> loop[0]``
are boundary edges), following the faces' winding when consistent.  Where
there are odd-degree vertices (only at non-manifold edges) the loop is the
concatenation of open trails: the step between two trails and the closing
step are jumps, not edges.

Other fields
------------
* ``is_orientable``: faces can be flipped (per component) so that every edge
  of face-count 2 is used in opposite directions; edges of face-count > 2
  are ignored.  An orientable mesh may still be inconsistently oriented.
* ``is_closed`` = ``n_boundary_edges == 0 and n_faces > 0`` and no face is
  collapsed (fewer than 3 distinct vertices: a point or a segment, which
  bounds nothing, though its degenerate edges leave no boundary).
* ``signed_volume``: ``None`` unless closed; otherwise the sum over faces of
  the fan triangles ``(p_0, p_j, p_{j+1})``, ``j = 1 .. k-2``, of
  ``det[p_0 - a, p_j - a, p_{j+1} - a] / 6`` (positive for outward,
  counter-clockwise winding), with ``a`` the first corner of the first face:
  for a closed surface any ``a`` gives the same sum in exact arithmetic, and
  a corner keeps the differences exact on a mesh far from the origin.
* ``area``: the sum of the areas of the same fan triangles.
* ``bbox``: min (row 0) and max (row 1) over all stored vertices, zeros when
  there are none.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

__all__ = ["Report", "topology", "count_inconsistent_edges"]


@dataclass(frozen=True, eq=False)
class Report:
    """The reference's topology report: the fields of :class:`shapekit.Topology`, defined above.
    ``==`` compares every field exactly, arrays entry by entry."""

    n_vertices: int
    n_edges: int
    n_faces: int
    n_unreferenced_vertices: int
    n_boundary_edges: int
    n_boundary_loops: int
    boundary_loops: List[np.ndarray]
    n_components: int
    euler_characteristic: int
    genus: Optional[int]
    is_closed: bool
    is_edge_manifold: bool
    is_vertex_manifold: bool
    nonmanifold_edges: np.ndarray
    nonmanifold_vertices: np.ndarray
    is_orientable: bool
    is_consistently_oriented: bool
    signed_volume: Optional[float]
    area: float
    bbox: np.ndarray

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Report):
            return NotImplemented
        return all(_same(x, y) for x, y in zip(vars(self).values(), vars(other).values()))

    __hash__ = None  # type: ignore[assignment]  # compared by value: unhashable


def _same(x: Any, y: Any) -> bool:
    if isinstance(x, list):
        return len(x) == len(y) and all(np.array_equal(a, b) for a, b in zip(x, y))
    return bool(np.array_equal(x, y)) if isinstance(x, np.ndarray) else x == y


def _vertices(vertices: Any) -> np.ndarray:
    """``vertices`` as float64 ``(n, 3)``; ValueError for another shape or a non-finite coordinate."""
    v = np.asarray(vertices)
    if v.size == 0:
        v = v.reshape(0, 3)
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"vertices must have shape (n, 3), got {v.shape}")
    if np.iscomplexobj(v) or not np.issubdtype(v.dtype, np.number):
        raise ValueError(f"vertices must have a real numeric dtype, got {v.dtype}")
    v = v.astype(np.float64)
    bad = np.flatnonzero(~np.isfinite(v).all(axis=1))
    if bad.size:
        raise ValueError(f"vertex {bad[0]} has a non-finite coordinate: {v[bad[0]].tolist()}")
    return v


def _ints(values: Any, what: str) -> np.ndarray:
    """``values`` as a flat int64 array; ValueError unless they are integers (or empty)."""
    a = np.asarray(values)
    if a.size and (a.dtype == np.bool_ or not np.issubdtype(a.dtype, np.integer)):
        raise ValueError(f"{what} must have an integer dtype, got {a.dtype}")
    return a.astype(np.int64).reshape(-1)


def _faces(faces: Any, n_vertices: Optional[int] = None) -> Tuple[np.ndarray, np.ndarray]:
    """``faces`` as int64 CSR ``(offsets, indices)``: from an ``(offsets, indices)`` tuple, an
    ``(m, k)`` array or a list of polygons; ValueError for a face of fewer than 3 corners or a
    vertex index outside ``[0, n_vertices)``."""
    if isinstance(faces, tuple) and len(faces) == 2:
        offsets, indices = _ints(faces[0], "offsets"), _ints(faces[1], "indices")
    elif isinstance(faces, np.ndarray) and faces.ndim == 2:
        offsets = np.arange(faces.shape[0] + 1, dtype=np.int64) * faces.shape[1]
        indices = _ints(faces, "faces")
    else:
        polygons = [_ints(p, f"face {f}") for f, p in enumerate(faces)]
        offsets = np.cumsum([0] + [len(p) for p in polygons], dtype=np.int64)
        indices = np.concatenate(polygons) if polygons else np.zeros(0, np.int64)
    short = np.flatnonzero(np.diff(offsets) < 3)
    if short.size:
        raise ValueError(
            f"face {short[0]} has {offsets[short[0] + 1] - offsets[short[0]]} corners (at least 3 are needed)"
        )
    limit = np.iinfo(np.int64).max if n_vertices is None else int(n_vertices)
    bad = np.flatnonzero((indices < 0) | (indices >= limit))
    if bad.size:
        face = int(np.searchsorted(offsets, bad[0], side="right") - 1)
        raise ValueError(
            f"face {face} refers to vertex {indices[bad[0]]} but there are only {limit} vertices"
            if indices[bad[0]] >= 0
            else f"face {face} refers to vertex {indices[bad[0]]}"
        )
    return offsets, indices


def _components(n_nodes: int, a: np.ndarray, b: np.ndarray) -> Tuple[int, np.ndarray]:
    """Connected-component labels of the undirected graph on ``n_nodes``."""
    # scipy is imported here so that importing shapekit does not need it
    # (it is a test/checked-mode dependency only).
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    if n_nodes == 0:
        return 0, np.zeros(0, dtype=np.int64)
    a = np.asarray(a, dtype=np.int64)
    b = np.asarray(b, dtype=np.int64)
    g = sp.coo_matrix((np.ones(a.size, dtype=np.int8), (a, b)), shape=(n_nodes, n_nodes)).tocsr()
    k, labels = connected_components(g, directed=False)
    return int(k), np.asarray(labels, dtype=np.int64)


def _run_ranks(*keys: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """For rows already sorted by ``keys``: (rank within its run of equal
    keys, length of that run)."""
    size = keys[0].size
    if size == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    new = np.zeros(size, dtype=bool)
    new[0] = True
    for k in keys:
        new[1:] |= k[1:] != k[:-1]
    starts = np.flatnonzero(new)
    run = np.cumsum(new) - 1
    rank = np.arange(size) - starts[run]
    length = np.diff(np.append(starts, size))[run]
    return rank, length


class _Mesh:
    """Corner, half-edge and edge tables shared by the computations."""

    def __init__(self, n_vertices: int, offsets: np.ndarray, indices: np.ndarray) -> None:
        n = int(n_vertices)
        self.n = n
        self.offsets = offsets
        self.indices = indices
        m = offsets.size - 1
        c = indices.size
        self.m, self.c = m, c
        sizes = np.diff(offsets)
        self.sizes = sizes
        self.face_of_corner = np.repeat(np.arange(m, dtype=np.int64), sizes)
        nxt = np.arange(1, c + 1, dtype=np.int64)
        if m:
            nxt[offsets[1:] - 1] = offsets[:-1]
        self.nxt = nxt
        tail = indices
        head = indices[nxt]
        self.degenerate = np.flatnonzero(tail == head)
        hc = np.flatnonzero(tail != head)  # corner of each proper half-edge
        self.hc = hc
        ht, hh = tail[hc], head[hc]
        self.forward = ht < hh
        lo = np.minimum(ht, hh)
        hi = np.maximum(ht, hh)
        keys, he_edge, counts = np.unique(lo * n + hi, return_inverse=True, return_counts=True)
        self.he_edge = he_edge.reshape(-1)
        self.counts = counts
        if n:
            self.edges = np.stack([keys // n, keys % n], axis=1)
        else:
            self.edges = np.zeros((0, 2), dtype=np.int64)
        self.n_edges = keys.size
        # half-edges grouped by edge: he_order[edge_start[e] : edge_start[e] + counts[e]]
        self.he_order = np.argsort(self.he_edge, kind="stable")
        self.edge_start = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
        nfwd = np.bincount(self.he_edge, weights=self.forward, minlength=self.n_edges)
        self.inconsistent = (counts == 2) & ((nfwd == 0) | (nfwd == 2))

    def fans(self) -> Tuple[np.ndarray, np.ndarray]:
        """Fan label of every corner (see module docstring) and, per label,
        its smallest corner number."""
        hc, nxt = self.hc, self.nxt
        e = np.concatenate([self.he_edge, self.he_edge])
        corner = np.concatenate([hc, nxt[hc]])
        vert = self.indices[corner]
        at_hi = vert == self.edges[e, 1]
        key = 2 * e + at_hi
        order = np.argsort(key, kind="stable")
        ks = key[order]
        first = np.ones(ks.size, dtype=bool)
        first[1:] = ks[1:] != ks[:-1]
        first_pos = np.maximum.accumulate(np.where(first, np.arange(ks.size), 0))
        a = np.concatenate([corner[order], self.degenerate])
        b = np.concatenate([corner[order][first_pos], nxt[self.degenerate]])
        k, labels = _components(self.c, a, b)
        smallest = np.full(k, self.c, dtype=np.int64)
        np.minimum.at(smallest, labels, np.arange(self.c, dtype=np.int64))
        return labels, smallest


def count_inconsistent_edges(faces: Any, n_vertices: Optional[int] = None) -> int:
    """Number of edges with exactly two half-edges going the same way."""
    offsets, indices = _faces(faces, n_vertices)
    if n_vertices is None:
        n_vertices = int(indices.max()) + 1 if indices.size else 0
    n = int(n_vertices)
    return int(np.count_nonzero(_Mesh(n, offsets, indices).inconsistent))


def _boundary_loops(
    mesh: _Mesh, fan_labels: np.ndarray, fan_id: np.ndarray
) -> Tuple[np.ndarray, int, List[np.ndarray]]:
    """Return (boundary-component label per boundary edge, number of
    components, list of loops); see the module docstring."""
    n = mesh.n
    bedges = np.flatnonzero(mesh.counts == 1)
    nb = bedges.size
    if nb == 0:
        return np.zeros(0, np.int64), 0, []
    he = mesh.he_order[mesh.edge_start[bedges]]  # the single half-edge of each
    c_tail = mesh.hc[he]
    c_head = mesh.nxt[c_tail]
    # end 2j is edge j's end at its half-edge tail, 2j+1 at its head
    ecorner = np.empty(2 * nb, dtype=np.int64)
    ecorner[0::2] = c_tail
    ecorner[1::2] = c_head
    ev = mesh.indices[ecorner]
    ew = ev.reshape(-1, 2)[:, ::-1].reshape(-1)  # other endpoint
    eg = fan_id[fan_labels[ecorner]]

    partner = np.full(2 * nb, -1, dtype=np.int64)
    o = np.lexsort((ew, eg, ev))
    rank, length = _run_ranks(ev[o], eg[o])
    p = np.flatnonzero((rank % 2 == 0) & (rank + 1 < length))
    partner[o[p]] = o[p + 1]
    partner[o[p + 1]] = o[p]
    left = o[(rank % 2 == 0) & (rank + 1 == length)]  # sorted by (vertex, fan)
    rank2, length2 = _run_ranks(ev[left])
    q = np.flatnonzero((rank2 % 2 == 0) & (rank2 + 1 < length2))
    partner[left[q]] = left[q + 1]
    partner[left[q + 1]] = left[q]

    # boundary components
    _, vlab = _components(n, ev[0::2], ev[1::2])
    elab = vlab[ev[0::2]]
    comps, comp_of_edge = np.unique(elab, return_inverse=True)
    comp_of_edge = comp_of_edge.reshape(-1)
    ncomp = comps.size
    comp_min_vertex = np.full(ncomp, n, dtype=np.int64)
    np.minimum.at(comp_min_vertex, np.repeat(comp_of_edge, 2), ev)

    ev_l = ev.tolist()
    partner_l = partner.tolist()
    used = bytearray(nb)

    def walk(x0: int) -> Tuple[List[int], bool]:
        verts = [ev_l[x0]]
        x = x0
        while True:
            used[x >> 1] = 1
            y = x ^ 1
            z = partner_l[y]
            if z == x0:
                return verts, True
            verts.append(ev_l[y])
            if z < 0:
                return verts, False
            x = z

    chains: List[List[List[int]]] = [[] for _ in range(ncomp)]
    terminals = np.flatnonzero(partner < 0)
    terminals = terminals[np.argsort(ev[terminals], kind="stable")]
    for x0 in terminals.tolist():
        if not used[x0 >> 1]:
            verts, _ = walk(x0)
            chains[comp_of_edge[x0 >> 1]].append(verts)
    cycles: List[List[int]] = []
    cycle_comp: List[int] = []
    for j in range(nb):  # boundary edges are in increasing (u, v) order
        if not used[j]:
            verts, _ = walk(2 * j)
            cycles.append(verts)
            cycle_comp.append(int(comp_of_edge[j]))

    degree = np.bincount(ev, minlength=n)
    through: Dict[int, List[int]] = {}
    for cid, cyc in enumerate(cycles):
        for v in cyc:
            if degree[v] > 2:
                lst = through.setdefault(v, [])
                if not lst or lst[-1] != cid:
                    lst.append(cid)
    cycle_used = bytearray(len(cycles))
    first_cycle = [-1] * ncomp
    for cid in range(len(cycles) - 1, -1, -1):
        first_cycle[cycle_comp[cid]] = cid

    loops: List[np.ndarray] = [np.zeros(0, np.int64)] * ncomp
    for comp in range(ncomp):
        if chains[comp]:
            seq = [v for ch in chains[comp] for v in ch]
        else:
            cid = first_cycle[comp]
            cycle_used[cid] = 1
            seq = list(cycles[cid])
        i = 0
        while i < len(seq):
            passing = through.get(seq[i])
            if passing:
                x = seq[i]
                for cid in passing:
                    if not cycle_used[cid]:
                        cycle_used[cid] = 1
                        cyc = cycles[cid]
                        j = cyc.index(x)
                        seq[i:i] = cyc[j:] + cyc[:j]
                        break
            i += 1
        loops[comp] = np.asarray(seq, dtype=np.int64)
    order = np.argsort(comp_min_vertex, kind="stable")
    loops = [loops[k] for k in order.tolist()]
    return comp_of_edge, ncomp, loops


def _fan_triangles(mesh: _Mesh, V: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Corner positions (p0, p1, p2) of the fan triangles of every face."""
    local = np.arange(mesh.c, dtype=np.int64) - mesh.offsets[mesh.face_of_corner]
    k = mesh.sizes[mesh.face_of_corner]
    t = np.flatnonzero((local >= 1) & (local <= k - 2))
    idx = mesh.indices
    p0 = V[idx[mesh.offsets[mesh.face_of_corner[t]]]]
    return p0, V[idx[t]], V[idx[t + 1]]


def topology(vertices: Any, faces: Any) -> Report:
    """Reference topology report of the mesh ``(vertices, faces)`` as stored.

    ``vertices``: ``(n, 3)`` array-like; ``faces``: an ``(m, k)`` integer
    array, a list of polygons or an ``(offsets, indices)`` tuple, as
    :class:`shapekit.Mesh` takes them.  See the module docstring for the
    exact definitions.
    """
    V = _vertices(vertices)
    n = V.shape[0]
    offsets, indices = _faces(faces, n)
    mesh = _Mesh(n, offsets, indices)
    m = mesh.m

    referenced = np.zeros(n, dtype=bool)
    referenced[indices] = True
    n_ref = int(np.count_nonzero(referenced))

    counts = mesh.counts
    boundary = counts == 1
    nonmanifold = counts > 2
    n_boundary_edges = int(np.count_nonzero(boundary))

    # pinch vertices
    fan_labels, fan_id = mesh.fans()
    o = np.lexsort((fan_labels, indices))
    rank, _ = _run_ranks(indices[o], fan_labels[o])
    fans_per_vertex = np.bincount(indices[o][rank == 0], minlength=n)
    pinch = np.flatnonzero(fans_per_vertex > 1).astype(np.int64)

    # components (faces sharing a vertex)
    _, vlab = _components(n, indices, indices[mesh.nxt])
    comp = np.full(n, -1, dtype=np.int64)
    ref_labels, comp_ref = np.unique(vlab[referenced], return_inverse=True)
    comp[referenced] = comp_ref.reshape(-1)
    n_components = int(ref_labels.size)

    # orientability over edges with exactly two half-edges
    two = np.flatnonzero(counts == 2)
    h1 = mesh.he_order[mesh.edge_start[two]]
    h2 = mesh.he_order[mesh.edge_start[two] + 1]
    f1 = mesh.face_of_corner[mesh.hc[h1]]
    f2 = mesh.face_of_corner[mesh.hc[h2]]
    flip = mesh.forward[h1] == mesh.forward[h2]
    a = np.concatenate([f1, f1 + m])
    b = np.concatenate([np.where(flip, f2 + m, f2), np.where(flip, f2, f2 + m)])
    _, olab = _components(2 * m, a, b)
    is_orientable = not np.any(olab[:m] == olab[m:]) if m else True

    # boundary loops
    comp_of_bedge, n_loops, loops = _boundary_loops(mesh, fan_labels, fan_id)

    chi = n_ref - mesh.n_edges + m
    is_edge_manifold = not np.any(nonmanifold)
    is_vertex_manifold = pinch.size == 0
    # faces collapsed to a point or a segment (fewer than 3 distinct vertices) bound nothing
    face_of = np.repeat(np.arange(m, dtype=np.int64), np.diff(offsets))
    distinct = np.bincount(np.unique(face_of * (n + 1) + indices) // (n + 1), minlength=m)
    collapsed = bool(np.any(distinct < 3))
    genus = None
    if is_edge_manifold and is_vertex_manifold and is_orientable and not collapsed:
        nc = n_components
        chi_c = (
            np.bincount(comp[referenced], minlength=nc)
            - np.bincount(comp[mesh.edges[:, 0]], minlength=nc)
            + np.bincount(comp[indices[offsets[:-1]]], minlength=nc)
        )
        b_c = np.zeros(nc, dtype=np.int64)
        if n_loops:
            bedges = np.flatnonzero(boundary)
            loop_comp = np.full(n_loops, -1, dtype=np.int64)
            loop_comp[comp_of_bedge] = comp[mesh.edges[bedges, 0]]
            b_c = np.bincount(loop_comp, minlength=nc)
        twice = 2 - chi_c - b_c
        if np.all(twice >= 0) and np.all(twice % 2 == 0):
            genus = int(twice.sum() // 2)

    is_closed = n_boundary_edges == 0 and m > 0 and not collapsed
    p0, p1, p2 = _fan_triangles(mesh, V)
    area = float(0.5 * np.linalg.norm(np.cross(p1 - p0, p2 - p0), axis=1).sum())
    signed_volume = None
    if is_closed:
        apex = p0[0]
        signed_volume = float(np.einsum("ij,ij->i", p0 - apex, np.cross(p1 - apex, p2 - apex)).sum() / 6.0)
    bbox = np.zeros((2, 3)) if n == 0 else np.stack([V.min(axis=0), V.max(axis=0)])

    return Report(
        n_vertices=n,
        n_edges=mesh.n_edges,
        n_faces=m,
        n_unreferenced_vertices=n - n_ref,
        n_boundary_edges=n_boundary_edges,
        n_boundary_loops=n_loops,
        boundary_loops=loops,
        n_components=n_components,
        euler_characteristic=chi,
        genus=genus,
        is_closed=is_closed,
        is_edge_manifold=is_edge_manifold,
        is_vertex_manifold=is_vertex_manifold,
        nonmanifold_edges=mesh.edges[nonmanifold],
        nonmanifold_vertices=pinch,
        is_orientable=is_orientable,
        is_consistently_oriented=not np.any(mesh.inconsistent),
        signed_volume=signed_volume,
        area=area,
        bbox=bbox,
    )
