"""Plain-numpy subdivision written from the published rules, to check OpenSubdiv against.

Catmull-Clark (Catmull & Clark 1978, in DeRose, Kass & Truong's form with crease rules) and Loop
(Loop 1987, with the original weights beta = (5/8 - (3/8 + cos(2 pi / n) / 4)^2) / n) on
manifold polygon meshes with boundaries, creases and corners of any sharpness, with the crease
rules of DeRose, Kass & Truong (1998) as OpenSubdiv states them:

* face point: the centroid of the face (Catmull-Clark);
* edge point: smooth edges (v0 + v1 + f0 + f1) / 4 (CC), 3/8 (v0 + v1) + 1/8 (o0 + o1) (Loop);
  edges of sharpness s >= 1 (boundary edges: infinitely sharp) the midpoint; 0 < s < 1 the
  blend (1 - s) smooth + s midpoint;
* vertex point by the vertex's rule: smooth (at most one sharp edge, no vertex sharpness):
  CC ((n - 2) P + sum(neighbours) / n + sum(face points) / n) / n, Loop (1 - n beta) P + beta
  sum(neighbours); crease (two sharp edges): the cubic B-spline curve rule (a + 6 P + b) / 8;
  corner (more sharp edges, vertex sharpness > 0, or a boundary vertex with a single face under
  "edge-and-corner"): P stays;
* sharpness decays by one per level (the "uniform" crease method); where a vertex's rule
  changes from one level to the next (a sharpness ran out), its point blends the two rules,
  weighted by the mean sharpness of what ran out (capped at 1).

Sharpness 10 or more is infinite, as in OpenSubdiv. Holes do not change the shape:
the hole faces' descendants are dropped at the end. Vertex order is the reference's own
(vertex points, face points, edge points); :func:`mesh_differences` compares meshes up to a
vertex renumbering.
"""

from __future__ import annotations

import functools
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np

INFINITELY_SHARP = 10.0  # OpenSubdiv's Sdc::Crease::SHARPNESS_INFINITE

Csr = Tuple[np.ndarray, np.ndarray]  # (offsets (m+1,), indices)


def _decay(sharpness: np.ndarray) -> np.ndarray:
    """Sharpness one level down (the uniform crease method)."""
    return np.where(sharpness >= INFINITELY_SHARP, sharpness, np.maximum(sharpness - 1.0, 0.0))


def _csr(faces: Any) -> Csr:
    if isinstance(faces, tuple) and len(faces) == 2:
        return np.asarray(faces[0], np.int64), np.asarray(faces[1], np.int64)
    f = np.asarray(faces, np.int64)
    return np.arange(0, f.size + 1, f.shape[1]), f.reshape(-1)


def _corner_tables(
    offsets: np.ndarray, indices: np.ndarray, n: int
) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For every corner: its face, the next corner, and the edge of its outgoing side."""
    sizes = np.diff(offsets)
    face = np.repeat(np.arange(len(sizes)), sizes)
    nxt = np.arange(len(indices)) + 1
    nxt[offsets[1:] - 1] = offsets[:-1]
    a, b = indices, indices[nxt]
    key = np.minimum(a, b) * n + np.maximum(a, b)
    keys, edge = np.unique(key, return_inverse=True)
    edges = np.stack([keys // n, keys % n], 1)
    return face, nxt, edge.reshape(-1), edges


def _edge_ids(edges: np.ndarray, pairs: np.ndarray, n: int) -> np.ndarray:
    keys = edges[:, 0] * n + edges[:, 1]
    pairs = np.asarray(pairs, np.int64).reshape(-1, 2)
    want = np.minimum(pairs[:, 0], pairs[:, 1]) * n + np.maximum(pairs[:, 0], pairs[:, 1])
    pos = np.searchsorted(keys, want)
    ok = (pos < len(keys)) & (keys[np.minimum(pos, len(keys) - 1)] == want)
    if not np.all(ok):
        raise ValueError("a crease pair is not an edge of the mesh")
    return np.asarray(pos)


class Sharpness:
    """Edge sharpness per vertex pair and vertex sharpness per vertex, carried level to level."""

    def __init__(self, pairs: Any = (), values: Any = (), vertices: Optional[np.ndarray] = None) -> None:
        self.pairs = np.asarray(pairs, np.int64).reshape(-1, 2)
        self.values = (
            np.broadcast_to(np.asarray(values, float), (len(self.pairs),)).copy() if len(self.pairs) else np.zeros(0)
        )
        self.vertices = vertices  # (n,) float or None

    def of_edges(self, edges: np.ndarray, boundary_edge: np.ndarray, n: int) -> np.ndarray:
        out = np.zeros(len(edges))
        if len(self.pairs):
            np.maximum.at(out, _edge_ids(edges, self.pairs, n), self.values)
        out[boundary_edge] = np.inf
        return out

    def of_vertices(
        self, n: int, faces_per_vertex: np.ndarray, boundary_edge: np.ndarray, edges: np.ndarray, boundary: str
    ) -> np.ndarray:
        out = np.zeros(n) if self.vertices is None else np.array(self.vertices[:n], float)
        if boundary == "edge-and-corner":
            on_boundary = np.bincount(edges[boundary_edge].ravel(), minlength=n) > 0
            out[on_boundary & (faces_per_vertex == 1)] = np.inf
        return out


SMOOTH, CREASE, CORNER = 0, 1, 2


def _rules(edges: np.ndarray, edge_sharp: np.ndarray, vertex_sharp: np.ndarray, n: int) -> np.ndarray:
    count = np.bincount(edges[edge_sharp > 0].ravel(), minlength=n)
    return np.where((vertex_sharp > 0) | (count > 2), CORNER, np.where(count == 2, CREASE, SMOOTH))


def _rule_points(
    V: np.ndarray, edges: np.ndarray, edge_sharp: np.ndarray, rule: np.ndarray, smooth: np.ndarray
) -> np.ndarray:
    """The vertex point each vertex would get under ``rule`` (sharp edges: sharpness > 0)."""
    n = len(V)
    hard = edge_sharp > 0
    other = np.zeros((n, V.shape[1]))
    np.add.at(other, edges[hard, 0], V[edges[hard, 1]])
    np.add.at(other, edges[hard, 1], V[edges[hard, 0]])
    return np.where((rule == SMOOTH)[:, None], smooth, np.where((rule == CREASE)[:, None], (other + 6.0 * V) / 8.0, V))


def _vertex_rule(
    V: np.ndarray, edges: np.ndarray, edge_sharp: np.ndarray, vertex_sharp: np.ndarray, smooth: np.ndarray
) -> np.ndarray:
    """Vertex points from the parent's and the child's rules, blended where they differ."""
    n = len(V)
    child_edge, child_vertex = _decay(edge_sharp), _decay(vertex_sharp)
    parent_rule = _rules(edges, edge_sharp, vertex_sharp, n)
    child_rule = _rules(edges, child_edge, child_vertex, n)
    out = _rule_points(V, edges, edge_sharp, parent_rule, smooth)
    blend = parent_rule != child_rule
    if blend.any():
        # Transition weight: the mean sharpness of the vertex and edges whose sharpness ran out.
        ran_out_v = (vertex_sharp > 0) & (child_vertex <= 0)
        total = np.where(ran_out_v, vertex_sharp, 0.0)
        count = ran_out_v.astype(float)
        ran_out_e = (edge_sharp > 0) & (child_edge <= 0)
        for k in (0, 1):
            np.add.at(total, edges[ran_out_e, k], edge_sharp[ran_out_e])
            np.add.at(count, edges[ran_out_e, k], 1.0)
        weight = np.minimum(np.where(count > 0, total / np.maximum(count, 1), 0.0), 1.0)[:, None]
        child_pt = _rule_points(V, edges, child_edge, child_rule, smooth)
        out = np.where(blend[:, None], weight * out + (1.0 - weight) * child_pt, out)
    return out


def _edge_points(edge_sharp: np.ndarray, smooth: np.ndarray, mid: np.ndarray) -> np.ndarray:
    w = np.clip(edge_sharp, 0.0, 1.0)[:, None]
    return np.asarray((1.0 - w) * smooth + w * mid)


def _child_sharpness(
    edges: np.ndarray,
    edge_sharp: np.ndarray,
    boundary_edge: np.ndarray,
    vertex_sharp: np.ndarray,
    edge_point_id: np.ndarray,
    n_new: int,
) -> Sharpness:
    """Sharpness of the next level: each sharp parent edge's two halves and every vertex, decayed."""
    keep = (edge_sharp > 0) & ~boundary_edge
    child = _decay(edge_sharp[keep])
    mids = edge_point_id[keep]
    pairs = np.concatenate([np.stack([edges[keep, 0], mids], 1), np.stack([mids, edges[keep, 1]], 1)])
    vertices = np.zeros(n_new)
    vertices[: len(vertex_sharp)] = np.where(np.isinf(vertex_sharp), 0.0, _decay(vertex_sharp))
    live = np.concatenate([child, child]) > 0
    return Sharpness(pairs[live], np.concatenate([child, child])[live], vertices)


def catmull_clark_step(
    V: np.ndarray,
    offsets: np.ndarray,
    indices: np.ndarray,
    sharpness: Sharpness,
    boundary: str = "edge-and-corner",
    bilinear: bool = False,
) -> Tuple[np.ndarray, np.ndarray, np.ndarray, Sharpness, np.ndarray]:
    """One Catmull-Clark level (``bilinear``: the bilinear scheme, same topology, vertices kept,
    edge midpoints, face centroids). ``sharpness``: a :class:`Sharpness`. Returns (V', offsets',
    indices', sharpness', parent face)."""
    n = len(V)
    face, nxt, edge, edges = _corner_tables(offsets, indices, n)
    n_faces, n_edges = len(offsets) - 1, len(edges)
    sizes = np.diff(offsets)
    face_pt = np.zeros((n_faces, V.shape[1]))
    np.add.at(face_pt, face, V[indices])
    face_pt /= sizes[:, None]
    edge_faces = np.bincount(edge, minlength=n_edges)
    boundary_edge = edge_faces == 1
    faces_per_vertex = np.bincount(indices, minlength=n).astype(float)
    edge_sharp = sharpness.of_edges(edges, boundary_edge, n)
    vertex_sharp = sharpness.of_vertices(n, faces_per_vertex, boundary_edge, edges, boundary)
    mid = (V[edges[:, 0]] + V[edges[:, 1]]) / 2.0
    fsum = np.zeros((n_edges, V.shape[1]))
    np.add.at(fsum, edge, face_pt[face])
    smooth_edge = np.where(boundary_edge[:, None], mid, (V[edges[:, 0]] + V[edges[:, 1]] + fsum) / 4.0)
    edge_pt = _edge_points(edge_sharp, smooth_edge, mid)

    valence = np.bincount(edges.ravel(), minlength=n).astype(float)
    nbr = np.zeros_like(V)
    np.add.at(nbr, edges[:, 0], V[edges[:, 1]])
    np.add.at(nbr, edges[:, 1], V[edges[:, 0]])
    fp_sum = np.zeros_like(V)
    np.add.at(fp_sum, indices, face_pt[face])
    nv = np.maximum(valence, 1)[:, None]
    # A vertex on no edge (no face uses it) stays where it is, as OpenSubdiv leaves it.
    smooth = np.where(valence[:, None] > 0, ((nv - 2) * V + nbr / nv + fp_sum / nv) / nv, V)
    vert_pt = _vertex_rule(V, edges, edge_sharp, vertex_sharp, smooth)
    if bilinear:
        vert_pt, edge_pt = V, mid

    V2 = np.concatenate([vert_pt, face_pt, edge_pt])
    prev = np.empty_like(nxt)
    prev[nxt] = np.arange(len(nxt))
    quads = np.stack([indices, n + n_faces + edge, n + face, n + n_faces + edge[prev]], 1)
    offsets2 = np.arange(0, 4 * len(indices) + 1, 4)
    child = _child_sharpness(edges, edge_sharp, boundary_edge, vertex_sharp, n + n_faces + np.arange(n_edges), len(V2))
    return V2, offsets2, quads.reshape(-1), child, face


def _loop_beta(n: np.ndarray) -> np.ndarray:
    n = np.maximum(n, 1).astype(float)
    return np.asarray((5.0 / 8.0 - (3.0 / 8.0 + np.cos(2.0 * np.pi / n) / 4.0) ** 2) / n)


def loop_step(
    V: np.ndarray, offsets: np.ndarray, indices: np.ndarray, sharpness: Sharpness, boundary: str = "edge-and-corner"
) -> Tuple[np.ndarray, np.ndarray, np.ndarray, Sharpness, np.ndarray]:
    """One Loop level on triangles. Returns (V', offsets', indices', sharpness', parent face)."""
    n = len(V)
    _face, nxt, edge, edges = _corner_tables(offsets, indices, n)
    n_edges = len(edges)
    edge_faces = np.bincount(edge, minlength=n_edges)
    boundary_edge = edge_faces == 1
    faces_per_vertex = np.bincount(indices, minlength=n)
    edge_sharp = sharpness.of_edges(edges, boundary_edge, n)
    vertex_sharp = sharpness.of_vertices(n, faces_per_vertex, boundary_edge, edges, boundary)
    opposite = np.zeros((n_edges, V.shape[1]))
    np.add.at(opposite, edge, V[indices[nxt[nxt]]])
    a, b = V[edges[:, 0]], V[edges[:, 1]]
    mid = (a + b) / 2.0
    smooth_edge = np.where(boundary_edge[:, None], mid, 3.0 / 8.0 * (a + b) + opposite / 8.0)
    edge_pt = _edge_points(edge_sharp, smooth_edge, mid)

    valence = np.bincount(edges.ravel(), minlength=n)
    nbr = np.zeros_like(V)
    np.add.at(nbr, edges[:, 0], V[edges[:, 1]])
    np.add.at(nbr, edges[:, 1], V[edges[:, 0]])
    beta = _loop_beta(valence)[:, None]
    smooth = (1.0 - valence[:, None] * beta) * V + beta * nbr
    vert_pt = _vertex_rule(V, edges, edge_sharp, vertex_sharp, smooth)

    V2 = np.concatenate([vert_pt, edge_pt])
    tri = indices.reshape(-1, 3)
    e = edge.reshape(-1, 3) + n  # e[:, k] is the edge from corner k to corner k + 1
    t = np.stack(
        [
            np.stack([tri[:, 0], e[:, 0], e[:, 2]], 1),
            np.stack([tri[:, 1], e[:, 1], e[:, 0]], 1),
            np.stack([tri[:, 2], e[:, 2], e[:, 1]], 1),
            np.stack([e[:, 0], e[:, 1], e[:, 2]], 1),
        ],
        1,
    )
    parent = np.repeat(np.arange(len(tri)), 4)
    child = _child_sharpness(edges, edge_sharp, boundary_edge, vertex_sharp, n + np.arange(n_edges), len(V2))
    return V2, np.arange(0, 3 * len(parent) + 1, 3), t.reshape(-1), child, parent


def midpoint_step(
    V: np.ndarray,
    offsets: np.ndarray,
    indices: np.ndarray,
    sharpness: Optional[Sharpness] = None,
    boundary: Optional[str] = None,
) -> Tuple[np.ndarray, np.ndarray, np.ndarray, Sharpness, np.ndarray]:
    """Linear 1-to-4 split of triangles at the edge midpoints (Loop's topology)."""
    n = len(V)
    _face, _nxt, edge, edges = _corner_tables(offsets, indices, n)
    V2 = np.concatenate([V, (V[edges[:, 0]] + V[edges[:, 1]]) / 2.0])
    tri = indices.reshape(-1, 3)
    e = edge.reshape(-1, 3) + n
    t = np.stack(
        [
            np.stack([tri[:, 0], e[:, 0], e[:, 2]], 1),
            np.stack([tri[:, 1], e[:, 1], e[:, 0]], 1),
            np.stack([tri[:, 2], e[:, 2], e[:, 1]], 1),
            np.stack([e[:, 0], e[:, 1], e[:, 2]], 1),
        ],
        1,
    )
    parent = np.repeat(np.arange(len(tri)), 4)
    return V2, np.arange(0, 3 * len(parent) + 1, 3), t.reshape(-1), Sharpness(), parent


def doo_sabin_step(
    V: np.ndarray,
    offsets: np.ndarray,
    indices: np.ndarray,
    sharpness: Optional[Sharpness] = None,
    boundary: Optional[str] = None,
) -> Tuple[np.ndarray, np.ndarray, np.ndarray, None, None]:
    """Doo-Sabin: corner point i of an n-gon is sum_j a_ij v_j with a_ii = (n + 5) / 4n and
    a_ij = (3 + 2 cos(2 pi (i - j) / n)) / 4n; F-faces per face, E-faces per interior edge,
    V-faces per interior vertex (boundary edges and vertices make none). Written corner by corner."""
    n_faces = len(offsets) - 1
    C = np.zeros((len(indices), V.shape[1]))
    nxt = np.arange(len(indices)) + 1
    nxt[offsets[1:] - 1] = offsets[:-1]
    prv = np.empty_like(nxt)
    prv[nxt] = np.arange(len(nxt))
    for f in range(n_faces):
        a, b = offsets[f], offsets[f + 1]
        k = b - a
        for i in range(k):
            for j in range(k):
                w = (k + 5.0) / (4.0 * k) if i == j else (3.0 + 2.0 * np.cos(2.0 * np.pi * (i - j) / k)) / (4.0 * k)
                C[a + i] += w * V[indices[a + j]]
    corner_of = {(int(indices[c]), int(indices[nxt[c]])): c for c in range(len(indices))}
    faces = [list(range(offsets[f], offsets[f + 1])) for f in range(n_faces)]
    for (a, b), c in corner_of.items():
        d = corner_of.get((b, a))
        if d is not None and a < b:
            faces.append([int(nxt[c]), c, int(nxt[d]), d])
    done = set()
    for q in range(len(indices)):
        v = int(indices[q])
        if v in done:
            continue
        done.add(v)
        ring: List[int] = []
        r: Optional[int] = q
        while r is not None:
            ring.append(r)
            r = corner_of.get((v, int(indices[prv[r]])))
            if r == q:
                break
        if r == q:
            faces.append(ring)
    sizes = [len(f) for f in faces]
    return C, np.concatenate([[0], np.cumsum(sizes)]), np.concatenate(faces).astype(np.int64), None, None


def subdivide_arrays(
    vertices: Any,
    faces: Any,
    scheme: str = "catmull-clark",
    levels: int = 1,
    boundary: str = "edge-and-corner",
    creases: Any = (),
    holes: Any = (),
    crease_sharpness: Any = INFINITELY_SHARP,
    corners: Any = (),
    corner_sharpness: Any = INFINITELY_SHARP,
) -> Tuple[np.ndarray, Csr]:
    """``levels`` levels of the reference rules; returns (vertices, (offsets, indices)).

    ``creases``: (k, 2) vertex pairs with ``crease_sharpness`` (one value or k; 10 or more is
    infinitely sharp); ``corners``: vertices with ``corner_sharpness``. ``holes``: faces whose
    descendants are dropped (unreferenced vertices removed) at the end."""
    steps: Dict[str, Callable[..., Any]] = {
        "catmull-clark": catmull_clark_step,
        "loop": loop_step,
        "bilinear": functools.partial(catmull_clark_step, bilinear=True),
        "midpoint": midpoint_step,
        "doo-sabin": doo_sabin_step,
    }
    step = steps[scheme]
    V = np.asarray(vertices, np.float64)
    offsets, indices = _csr(faces)
    corner_ids = np.asarray(corners, np.int64).reshape(-1)
    vertex_sharp = np.zeros(len(V))
    vertex_sharp[corner_ids] = np.broadcast_to(np.asarray(corner_sharpness, float), corner_ids.shape)
    pairs = np.asarray(creases, np.int64).reshape(-1, 2)
    sharp = Sharpness(pairs, np.broadcast_to(np.asarray(crease_sharpness, float), (len(pairs),)), vertex_sharp)
    hole = np.zeros(len(offsets) - 1, bool)
    hole[np.asarray(holes, np.int64)] = True
    for _ in range(levels):
        V, offsets, indices, sharp, parent = step(V, offsets, indices, sharp, boundary)
        hole = hole[parent] if parent is not None else np.zeros(len(offsets) - 1, bool)
    if hole.any():
        sizes = np.diff(offsets)
        keep = np.repeat(~hole, sizes)
        indices = indices[keep]
        offsets = np.concatenate([[0], np.cumsum(sizes[~hole])])
        used = np.unique(indices)
        remap = np.full(len(V), -1)
        remap[used] = np.arange(len(used))
        V, indices = V[used], remap[indices]
    return V, (offsets, indices)


def chaikin(points: Any, levels: int = 1, closed: bool = False, keep_ends: bool = True) -> np.ndarray:
    """Chaikin corner cutting, written out point by point (slow; for checking)."""
    p = [np.asarray(q, float) for q in np.asarray(points, float)]
    for _ in range(levels):
        segments = [(p[i], p[(i + 1) % len(p)]) for i in range(len(p) if closed else len(p) - 1)]
        out = [p[0]] if (not closed and keep_ends) else []
        for a, b in segments:
            out += [0.75 * a + 0.25 * b, 0.25 * a + 0.75 * b]
        if not closed and keep_ends:
            out.append(p[-1])
        p = out
    return np.array(p)


def quadratic_bspline(points: Any, t: Any) -> np.ndarray:
    """The closed uniform quadratic B-spline of ``points`` at parameters ``t`` in [0, n)."""
    P = np.asarray(points, float)
    n = len(P)
    t = np.asarray(t, float)
    i = np.floor(t).astype(int)
    s = (t - i)[:, None]
    b0, b1, b2 = (1 - s) ** 2 / 2, (-2 * s * s + 2 * s + 1) / 2, s * s / 2
    return np.asarray(b0 * P[i % n] + b1 * P[(i + 1) % n] + b2 * P[(i + 2) % n])


def cubic_bspline(points: Any, t: Any) -> np.ndarray:
    """The closed uniform cubic B-spline of ``points`` at parameters ``t`` (knot i at P[i])."""
    P = np.asarray(points, float)
    n = len(P)
    t = np.asarray(t, float)
    i = np.floor(t).astype(int)
    s = (t - i)[:, None]
    b0 = (1 - s) ** 3 / 6
    b1 = (3 * s**3 - 6 * s**2 + 4) / 6
    b2 = (-3 * s**3 + 3 * s**2 + 3 * s + 1) / 6
    b3 = s**3 / 6
    return np.asarray(b0 * P[(i - 1) % n] + b1 * P[i % n] + b2 * P[(i + 1) % n] + b3 * P[(i + 2) % n])


def covers(args: Dict[str, Any]) -> bool:
    """Whether the reference rules cover these subdivide() arguments (see the module text)."""
    if args["scheme"] == "bilinear":
        return True
    if args["scheme"] not in ("catmull-clark", "loop") or args["boundary"] == "none":
        return False
    if args["crease_method"] != "uniform":
        return False
    smooth_triangles = args["scheme"] == "catmull-clark" and args["triangle_rule"] == "smooth"
    return not (smooth_triangles and np.any(np.diff(args["offsets"]) == 3))


def _canonical_faces(offsets: np.ndarray, indices: np.ndarray) -> List[Tuple[int, ...]]:
    """Each face as its smallest rotation (faces over classes of coincident vertices may repeat
    their smallest label, so starting at its first occurrence would not be canonical), sorted."""
    out: List[Tuple[int, ...]] = []
    for f in range(len(offsets) - 1):
        row = [int(x) for x in indices[offsets[f] : offsets[f + 1]]]
        low = min(row, default=0)
        out.append(min(tuple(row[k:] + row[:k]) for k in range(len(row)) if row[k] == low) if row else ())
    return sorted(out)


def mesh_differences(vertices: Any, faces: Any, ref_vertices: Any, ref_faces: Any, rtol: float = 1e-9) -> List[str]:
    """Differences between two meshes up to a vertex renumbering: every vertex must have a
    partner within rtol * (bounding-box diagonal), one to one, and the faces must agree."""
    from scipy.spatial import cKDTree

    V, R = np.asarray(vertices, float), np.asarray(ref_vertices, float)
    if V.shape != R.shape:
        return [f"vertices: shape {V.shape} != reference {R.shape}"]
    if not len(V):
        return []
    scale = max(float(np.linalg.norm(R.max(0) - R.min(0))), 1e-300)
    # Plus the rounding of the coordinates themselves: a part at x = 5e6 carries 1e-9 per operation.
    tolerance = rtol * scale + 16 * np.finfo(float).eps * float(np.abs(R).max())
    dist, match = cKDTree(R).query(V)
    out = []
    bad = np.flatnonzero(dist > tolerance)
    for v in bad[:10]:
        out.append(
            f"vertex {v} at {V[v].tolist()}: nearest reference vertex {match[v]} is {dist[v]:.3g} away "
            f"(relative {dist[v] / scale:.3g})"
        )
    if len(bad):
        return out + [f"{len(bad)} of {len(V)} vertices have no reference partner"]
    o, i = _csr(faces)
    ro, ri = _csr(ref_faces)
    if len(np.unique(match)) != len(match):
        return _coincident_differences(match, (o, i), R, (ro, ri), tolerance)
    if _canonical_faces(o, match[i]) != _canonical_faces(ro, ri):
        out.append("the faces differ from the reference's")
    return out


def _coincident_differences(
    match: np.ndarray, faces: Csr, R: np.ndarray, ref_faces: Csr, tolerance: float
) -> List[str]:
    """Where vertices coincide (an unwelded soup, parts that touch), a vertex cannot be told from
    its twins by position: compare the meshes on classes of coincident positions instead (as
    many vertices per class on both sides, the same faces over classes, the same corner counts
    per twin, as many edges)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    pairs = cKDTree(R).query_pairs(tolerance, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(R), len(R)))
    _, ref_class = connected_components(graph, directed=False)
    our_class = ref_class[match]
    if not np.array_equal(np.bincount(our_class, minlength=len(R)), np.bincount(ref_class, minlength=len(R))):
        return ["the vertices differ from the reference's: a position has a different number of coincident vertices"]
    (o, i), (ro, ri) = faces, ref_faces
    if _canonical_faces(o, our_class[i]) != _canonical_faces(ro, ref_class[ri]):
        return ["the faces differ from the reference's (over coincident positions)"]

    # Twins used by the same numbers of corners: a face moved onto its twin welds two parts.
    def uses(classes: np.ndarray, indices: np.ndarray) -> List[Tuple[int, int]]:
        return sorted(zip(classes.tolist(), np.bincount(indices, minlength=len(classes)).tolist()))

    if uses(our_class, i) != uses(ref_class, ri):
        return ["coincident vertices carry different numbers of corners than the reference's (parts welded or split)"]
    if _edge_count(o, i) != _edge_count(ro, ri):
        return [f"{_edge_count(o, i)} edges, the reference has {_edge_count(ro, ri)}"]
    return []


def _edge_count(offsets: np.ndarray, indices: np.ndarray) -> int:
    nxt = np.arange(1, len(indices) + 1)
    nxt[offsets[1:] - 1] = offsets[:-1]
    return len(np.unique(np.sort(np.stack([indices, indices[nxt]], axis=1), axis=1), axis=0))
