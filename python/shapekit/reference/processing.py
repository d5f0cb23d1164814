"""Plain-numpy references for mesh processing (:mod:`shapekit.processing`).

Independent of the C++ core: Laplacian and Taubin smoothing with the same definitions, the
brute-force one-sided distances behind Hausdorff distance, and the Garland-Heckbert quadric
error of a vertex. Used by the tests and by checked mode. Definitions:

* One smoothing step moves every free vertex ``i`` to ``p_i + step * sum_j w_ij (p_j - p_i) /
  sum_j w_ij`` over its edge neighbours ``j``, all vertices from the same old positions (Jacobi).
  ``w_ij = 1`` (uniform) or ``max(0, (cot a_ij + cot b_ij) / 2)`` with ``a_ij``, ``b_ij`` the
  angles opposite edge ``ij`` in its (one or two) triangles (cotangent), recomputed before
  every step; uniform weights where all of a vertex's weights are 0. Laplacian smoothing
  repeats the ``lambda`` step; Taubin follows each ``lambda`` step with a ``mu`` step (``mu <
  -lambda < 0``). Fixed vertices: boundary vertices (when asked) and isolated ones.
* The one-sided distance from point set ``P`` to a surface ``B`` is, per point, the distance to
  the closest point of any triangle of ``B``; its maximum over ``P`` approximates the one-sided
  Hausdorff distance and its mean the mean surface distance.
* The quadric error of placing vertex ``v`` at ``x``: ``sum_f area_f * ((n_f . x + d_f)^2)``
  over the triangles ``f`` around ``v`` with unit normal ``n_f`` and plane offset ``d_f``
  (OpenMesh's ModQuadricT weighting).
* Quadric edge collapses (:func:`quadric_collapses`, brute force, closed meshes or locked
  boundaries, no features): every vertex holds the sum of its faces' area-weighted plane
  quadrics; an edge's cost is the error of the two endpoints' summed quadric at its placement:
  the quadric's minimiser when the 3x3 system is well conditioned (``|det A| > 1e-12 trace(A)^3``)
  and within 4 edge lengths of the midpoint, else the minimum of the error along the segment
  (its midpoint where ``d . A d`` for the edge vector ``d`` is below ``1e-12 trace(A) |d|^2``); a
  locked (boundary) endpoint stays where it is, and an edge between two is never collapsed. The cheapest legal edge goes first: legal means the link condition (the shared
  neighbours of the ends are exactly the apexes of the edge's faces, no tetrahedron, no interior
  edge between two boundary vertices) and no surviving face turning by more than the normal
  limit or shrinking to zero area. The merged vertex carries the sum of both quadrics.
"""

from __future__ import annotations

import math
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import rays as _rays

Faces = Tuple[np.ndarray, np.ndarray]  # (offsets (m+1,), indices)


def _edges_with_cotangents(
    vertices: np.ndarray, triangles: np.ndarray, cotangent: bool
) -> Tuple[np.ndarray, np.ndarray, Optional[np.ndarray]]:
    """Directed edges (i, j) of every triangle corner, with the half cotangent of the angle
    opposite (0 for uniform weights, which do not need it)."""
    t = triangles
    i = np.concatenate([t[:, 0], t[:, 1], t[:, 2]])
    j = np.concatenate([t[:, 1], t[:, 2], t[:, 0]])
    k = np.concatenate([t[:, 2], t[:, 0], t[:, 1]])
    if not cotangent:
        return i, j, None
    u = vertices[i] - vertices[k]
    w = vertices[j] - vertices[k]
    sine = np.linalg.norm(np.cross(u, w), axis=1)
    dot = np.einsum("ij,ij->i", u, w)
    cot = np.divide(dot, sine, out=np.zeros_like(dot), where=sine > 0)
    return i, j, 0.5 * cot


def _corner_edges(offsets: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """(corners, 2) undirected edge (lo, hi) from each corner to the next one of its face."""
    nxt = np.arange(len(indices)) + 1
    nxt[offsets[1:] - 1] = offsets[:-1]
    return np.sort(np.stack([indices, indices[nxt]], axis=1), axis=1)


def _unique_edges(offsets: np.ndarray, indices: np.ndarray) -> np.ndarray:
    return np.unique(_corner_edges(offsets, indices), axis=0)


def boundary_vertices(n_vertices: int, faces: Faces) -> np.ndarray:
    """(n,) bool: vertices on an edge with one face corner."""
    offsets, indices = (np.asarray(a) for a in faces)
    uniq, counts = np.unique(_corner_edges(offsets, indices), axis=0, return_counts=True)
    out = np.zeros(n_vertices, bool)
    out[uniq[counts == 1].ravel()] = True
    return out


def smooth(
    vertices: Any,
    faces: Faces,
    iterations: int = 10,
    lam: float = 0.5,
    mu: float = 0.0,
    weights: str = "uniform",
    fix_boundary: bool = True,
) -> np.ndarray:
    """(n, 3) positions after Laplacian (``mu == 0``) or Taubin smoothing (definitions above)."""
    p = np.array(vertices, dtype=float)
    offsets, indices = (np.asarray(a) for a in faces)
    n = len(p)
    cotangent = weights == "cotangent"
    if cotangent:
        triangles = indices.reshape(-1, 3)
    else:
        edges = _unique_edges(offsets, indices)
    fixed = np.zeros(n, bool)
    if fix_boundary:
        fixed |= boundary_vertices(n, (offsets, indices))
    fixed[np.setdiff1d(np.arange(n), indices)] = True

    def uniform_step(q: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        total = np.zeros((n, 3))
        count = np.zeros(n)
        for a, b in ((edges[:, 0], edges[:, 1]), (edges[:, 1], edges[:, 0])):
            np.add.at(total, a, q[b] - q[a])
            np.add.at(count, a, 1.0)
        return total, count

    def cotangent_step(q: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        i, j, half_cot = _edges_with_cotangents(q, triangles, True)
        # Sum the two half cotangents of each undirected edge, then clamp.
        lo, hi = np.minimum(i, j), np.maximum(i, j)
        key = lo.astype(np.int64) * n + hi
        uniq, inverse = np.unique(key, return_inverse=True)
        w = np.maximum(0.0, np.bincount(inverse, weights=half_cot))
        a, b = (uniq // n).astype(np.int64), (uniq % n).astype(np.int64)
        total = np.zeros((n, 3))
        weight = np.zeros(n)
        uniform_total = np.zeros((n, 3))
        degree = np.zeros(n)
        for x, y in ((a, b), (b, a)):
            np.add.at(total, x, w[:, None] * (q[y] - q[x]))
            np.add.at(weight, x, w)
            np.add.at(uniform_total, x, q[y] - q[x])
            np.add.at(degree, x, 1.0)
        zero = weight <= 0
        total[zero] = uniform_total[zero]
        weight[zero] = degree[zero]
        return total, weight

    def step(q: np.ndarray, amount: float) -> np.ndarray:
        total, weight = cotangent_step(q) if cotangent else uniform_step(q)
        move = ~fixed & (weight > 0)
        out = q.copy()
        out[move] += amount * total[move] / weight[move, None]
        return out

    for _ in range(iterations):
        p = step(p, lam)
        if mu != 0.0:
            p = step(p, mu)
    return p


def point_surface_distances(points: Any, vertices: Any, faces: Faces) -> np.ndarray:
    """(n,) brute-force distance from each point to the closest point of the polygons (fan-
    triangulated); O(n * faces)."""
    offsets, indices = (np.asarray(a, np.int32) for a in faces)
    shape = {"kind": "mesh", "vertices": np.asarray(vertices, float), "offsets": offsets, "indices": indices}
    return np.asarray(_rays.closest_point([shape], np.asarray(points, float))["distance"])


def vertex_quadric_error(vertices: Any, triangles: Any, vertex: int, position: Optional[np.ndarray] = None) -> float:
    """Area-weighted sum of squared distances from ``position`` (default: the vertex itself) to
    the planes of the triangles around ``vertex``."""
    V = np.asarray(vertices, float)
    T = np.asarray(triangles).reshape(-1, 3)
    around = T[(T == vertex).any(axis=1)]
    x = V[vertex] if position is None else np.asarray(position, float)
    n = np.cross(V[around[:, 1]] - V[around[:, 0]], V[around[:, 2]] - V[around[:, 0]])
    double_area = np.linalg.norm(n, axis=1)
    ok = double_area > 0
    unit = n[ok] / double_area[ok, None]
    d = -np.einsum("ij,ij->i", unit, V[around[ok, 0]])
    return float(np.sum(0.5 * double_area[ok] * (unit @ x + d) ** 2))


def _face_quadrics(V: np.ndarray, T: np.ndarray) -> np.ndarray:
    """(F, 4, 4) area * p p^T for each triangle's plane p = (n, -n . a) with unit normal n."""
    n = np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]])
    double_area = np.linalg.norm(n, axis=1)
    ok = double_area > 0
    unit = np.zeros_like(n)
    unit[ok] = n[ok] / double_area[ok, None]
    plane = np.concatenate([unit, -np.einsum("ij,ij->i", unit, V[T[:, 0]])[:, None]], axis=1)
    return np.asarray(0.5 * double_area[:, None, None] * plane[:, :, None] * plane[:, None, :])


def _quadric_error(Q: np.ndarray, x: np.ndarray) -> float:
    h = np.append(x, 1.0)
    return float(h @ Q @ h)


def _placement(Q: np.ndarray, pu: np.ndarray, pv: np.ndarray) -> np.ndarray:
    A, b = Q[:3, :3], Q[:3, 3]
    scale = np.trace(A)
    e2 = float(np.sum((pu - pv) ** 2))
    mid = 0.5 * (pu + pv)
    if scale > 0 and abs(np.linalg.det(A)) > 1e-12 * scale**3:
        x = np.linalg.solve(A, -b)
        if np.all(np.isfinite(x)) and np.sum((mid - x) ** 2) <= 16.0 * e2:
            return x
    # Along the segment pv + t (pu - pv) the error is e0 + 2 g t + h t^2: its minimum on [0, 1].
    d = pu - pv
    g, h = float(d @ (A @ pv + b)), float(d @ A @ d)
    t = float(np.clip(-g / h, 0.0, 1.0)) if h > 1e-12 * scale * e2 else 0.5
    return np.asarray(pv + t * d)


def quadric_collapses(
    vertices: Any,
    triangles: Any,
    count: int,
    *,
    follow: Any = None,
    lock_boundary: bool = True,
    max_normal_deviation: Optional[float] = 90.0,
) -> Dict[str, np.ndarray]:
    """The first ``count`` quadric edge collapses (definitions above), by brute force: every step
    evaluates every edge. With ``follow`` ((k, 2) vertex pairs, e.g. what the C++ decimator did)
    the step collapses that pair instead of its own choice, so a run can be checked step by step
    even where costs tie. Returns ``pairs`` ((k, 2) the collapsed edges, sorted per row),
    ``costs`` (each collapse's error), ``positions`` ((k, 3)) and ``cheapest`` (the lowest cost
    of any legal collapse at that step). O(count * E * d)."""
    V = np.array(vertices, float)
    # A local frame: coordinates relative to the bounding box's lowest corner (per axis, where the
    # extent is finite), so that plane offsets and costs are of the mesh's size and not of its
    # distance from the origin; positions are reported back in the input's frame.
    origin = np.zeros(3)
    if len(V):
        with np.errstate(over="ignore", invalid="ignore"):
            low, extent = V.min(axis=0), V.max(axis=0) - V.min(axis=0)
        origin = np.where(np.isfinite(extent), low, 0.0)
    V = V - origin
    T = np.array(triangles, np.int64).reshape(-1, 3).copy()
    alive = np.ones(len(T), bool)
    Q = np.zeros((len(V), 4, 4))
    for k in range(3):
        np.add.at(Q, T[:, k], _face_quadrics(V, T))
    boundary = boundary_vertices(len(V), (np.arange(0, 3 * len(T) + 1, 3), T.ravel()))
    fixed = boundary & lock_boundary
    if (boundary & ~fixed).any():
        raise ValueError("the reference covers closed meshes and locked boundaries only")
    cos_limit = math.cos(math.radians(max_normal_deviation)) if max_normal_deviation else -2.0

    def place(u: int, v: int) -> Optional[Tuple[float, np.ndarray]]:
        if fixed[u] and fixed[v]:
            return None
        if fixed[u] or fixed[v]:
            x = V[u] if fixed[u] else V[v]
        else:
            x = _placement(Q[u] + Q[v], V[u], V[v])
        return max(0.0, _quadric_error(Q[u] + Q[v], x)), x

    def legal(u: int, v: int, x: np.ndarray) -> bool:
        live = T[alive]
        fu, fv = live[(live == u).any(axis=1)], live[(live == v).any(axis=1)]
        shared = fu[(fu == v).any(axis=1)]
        if len(shared) not in (1, 2):
            return False
        apexes = set(shared.ravel()) - {u, v}
        if len(shared) == 2 and boundary[u] and boundary[v]:
            return False
        if (set(fu.ravel()) & set(fv.ravel())) - {u, v} != apexes:
            return False
        if len(shared) == 2:
            a, b = apexes

            def has(faces: np.ndarray, other: int) -> bool:
                return any({a, b} <= set(f) and other not in f for f in faces)

            if has(fu, v) and has(fv, u):
                return False
        for faces, moving, other in ((fu, u, v), (fv, v, u)):
            for f in faces:
                if other in f:
                    continue
                before = np.cross(V[f[1]] - V[f[0]], V[f[2]] - V[f[0]])
                P = V[f].copy()
                P[list(f).index(moving)] = x
                after = np.cross(P[1] - P[0], P[2] - P[0])
                lb, la = before @ before, after @ after
                if not lb > 0:
                    continue
                if not la > 1e-24 * lb or before @ after < cos_limit * math.sqrt(lb * la):
                    return False
        return True

    out: Dict[str, List[Any]] = {"pairs": [], "costs": [], "positions": [], "cheapest": []}
    for step in range(count):
        live = T[alive]
        edges = np.unique(np.sort(np.concatenate([live[:, [0, 1]], live[:, [1, 2]], live[:, [2, 0]]]), axis=1), axis=0)
        scored = sorted((p[0], int(u), int(v), p[1]) for u, v in edges if (p := place(u, v)) is not None)
        cheapest = next(((c, u, v, x) for c, u, v, x in scored if legal(u, v, x)), None)
        if cheapest is None:
            break
        if follow is not None:
            if step >= len(follow):
                break
            u, v = sorted(int(w) for w in follow[step])
            chosen = next(((c, a, b, x) for c, a, b, x in scored if (a, b) == (u, v)), None)
            if chosen is None:
                raise ValueError(f"step {step}: ({u}, {v}) is not a collapsible edge")
        else:
            chosen = cheapest
        cost, u, v, x = chosen
        out["pairs"].append((u, v))
        out["costs"].append(cost)
        out["positions"].append(np.array(x, float) + origin)
        out["cheapest"].append(cheapest[0])
        # Merge into the fixed end if there is one (it does not move), else into u.
        keep, gone = (v, u) if fixed[v] else (u, v)
        V[keep] = x
        Q[keep] = Q[u] + Q[v]
        boundary[keep] |= boundary[gone]
        fixed[keep] |= fixed[gone]
        on_edge = alive & (T == u).any(axis=1) & (T == v).any(axis=1)
        alive &= ~on_edge
        T[T == gone] = keep
    return {
        "pairs": np.array(out["pairs"], np.int64).reshape(-1, 2),
        "costs": np.array(out["costs"]),
        "positions": np.array(out["positions"]).reshape(-1, 3),
        "cheapest": np.array(out["cheapest"]),
    }
