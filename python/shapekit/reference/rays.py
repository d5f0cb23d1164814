"""Plain-numpy references for the ray queries (:mod:`shapekit.rays`).

Brute force over every triangle (Möller–Trumbore vectorized over rays x triangles, in chunks),
the quadratic formula for quadrics, closest points by projecting onto every triangle's plane
and its three edges, containment by parity along fixed directions. For small scenes only:
the cost is rays x triangles. Each mesh is worked on in its own frame (:func:`_frame`: the
middle of its box, scaled by a power of two to its size), so a mesh far from the origin or a
tiny one keeps its digits.

A scene here is a list of shapes, each a dict: ``{"kind": "mesh", "vertices": (V, 3) world
coordinates, "offsets", "indices"}`` (polygons fan-triangulated as the C++ core does) or
``{"kind": "quadric", "q": (10,), "lo": (3,), "hi": (3,), "sphere": (center, radius) or None,
"transform": (4, 4) or None}``; a placed quadric is intersected in its own frame (rays mapped by
the inverse transform; an affine map keeps the ray parameter t).
"""

from __future__ import annotations

from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

# The fixed directions the C++ containment test votes with (the first n are used).
CONTAINS_DIRECTIONS = np.array(
    [
        [0.5773502691896258, 0.5773502691896258, 0.5773502691896258],
        [-0.6741998624632421, 0.2630009181348474, 0.6901965803891013],
        [0.1883697049286298, -0.8719898543217645, 0.4518901376345245],
        [-0.3420201433256687, -0.4131759111665348, -0.8440344034224543],
        [0.8112421851755609, -0.3151447707826385, -0.4924038765061041],
        [-0.2268733937712658, 0.9194711580165135, -0.3210770655208627],
        [0.4226182617406994, 0.3830222215594890, -0.8213938048432697],
    ]
)

_CHUNK = 1 << 21  # rays x triangles per vectorized step

Shape = Dict[str, Any]  # one shape of a scene (see the module text)


def fan_triangles(offsets: np.ndarray, indices: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fan-triangulate CSR polygons: (T, 3) corners, (T,) face of each triangle, (T,) fan index."""
    offsets = np.asarray(offsets, dtype=np.int64)
    indices = np.asarray(indices, dtype=np.int64)
    sizes = np.diff(offsets)
    n_tri = sizes - 2
    face = np.repeat(np.arange(len(sizes)), n_tri)
    first = np.concatenate([[0], np.cumsum(n_tri)])[:-1]
    fan = np.arange(int(n_tri.sum())) - np.repeat(first, n_tri)
    start = offsets[:-1][face]
    tris = np.stack([indices[start], indices[start + fan + 1], indices[start + fan + 2]], axis=1)
    return tris, face, fan


def _frame(vertices: Any) -> Tuple[np.ndarray, float]:
    """(centre, scale) of a mesh: the middle of its box and the power of two bringing its largest
    half-extent to [0.5, 1). Computing in (x - centre) * scale (with the directions as they are,
    so t there is t * scale) loses no digits far from the origin and underflows nowhere for tiny
    meshes."""
    V = np.asarray(vertices, float)
    finite = V[np.all(np.isfinite(V), axis=1)]
    if not len(finite):
        return np.zeros(3), 1.0
    lo, hi = finite.min(0), finite.max(0)
    half = float(np.max(0.5 * (hi - lo)))
    exponent = int(np.frexp(half)[1]) if half > 0 and np.isfinite(half) else 0
    return lo + 0.5 * (hi - lo), float(np.ldexp(1.0, -exponent))


def _enter_box(
    origins: Any, directions: Any, tnear: Any, tfar: Any, pad: float = 1.01
) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Rays in a mesh's frame (its box within [-1, 1]^3) restarted where they enter the box
    padded to [-pad, pad]^3, when that is past tnear: a ray meets the same faces from any point
    of its line before them, and a far origin's squares would overflow. Returns the origins,
    tnear, tfar and the shift to add to t."""
    o = np.asarray(origins, float)
    d = np.asarray(directions, float)
    n = len(o)
    tn = np.broadcast_to(np.asarray(tnear, float), (n,)).copy()
    tf = np.broadcast_to(np.asarray(tfar, float), (n,)).copy()
    rows = np.arange(n)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t_lo, t_hi = (-pad - o) / d, (pad - o) / d
        entry = np.where(d != 0, np.minimum(t_lo, t_hi), -np.inf)
        axis = np.argmax(np.nan_to_num(entry, nan=-np.inf), axis=1) if n else np.zeros(0, np.int64)
        enter = entry[rows, axis]
        # On the entry face exactly, the other coordinates along the slopes (o + t d would cancel).
        face = np.where(d[rows, axis] > 0, -pad, pad)
        moved = o + ((face - o[rows, axis]) / d[rows, axis])[:, None] * d
        moved[rows, axis] = face
    move = np.isfinite(enter) & (enter > tn) & (enter <= tf) & np.all(np.isfinite(moved), axis=1)
    shift = np.where(move, enter, 0.0)
    o = np.where(move[:, None], moved, o)
    return o, np.where(move, 0.0, tn), np.where(move, tf - shift, tf), shift


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.stack(
        [
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ],
        axis=-1,
    )


def triangle_hits(
    origins: Any,
    directions: Any,
    v0: np.ndarray,
    v1: np.ndarray,
    v2: np.ndarray,
    tnear: Any,
    tfar: Any,
    edge_eps: float = 1e-5,
) -> Iterator[Tuple[slice, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """Every ray against every triangle (Möller–Trumbore): yields per ray chunk
    (rows, t (R, T) with inf for no hit, u, v, near_edge (R, T)).

    Pairs whose ray line passes farther from the triangle's centroid than its bounding radius
    are culled first (a cheap exact test), the rest go through Möller–Trumbore."""
    origins = np.asarray(origins, float)
    directions = np.asarray(directions, float)
    e1, e2 = v1 - v0, v2 - v0
    centroid = (v0 + v1 + v2) / 3
    radius2 = np.max(np.stack([((w - centroid) ** 2).sum(1) for w in (v0, v1, v2)]), axis=0) * (1 + 1e-6) + 1e-300
    n_t = max(len(v0), 1)
    step = max(1, (1 << 18) // n_t)
    unit = directions / np.linalg.norm(directions, axis=1, keepdims=True)
    for start in range(0, len(origins), step):
        rows = slice(start, min(start + step, len(origins)))
        n_r = rows.stop - rows.start
        t = np.full((n_r, len(v0)), np.inf)
        u = np.full((n_r, len(v0)), np.nan)
        v = np.full((n_r, len(v0)), np.nan)
        near_edge = np.zeros((n_r, len(v0)), bool)
        # Squared distance from each centroid to each ray's line.
        cx, cy, cz = (centroid[None, :, k] - origins[rows, k, None] for k in range(3))
        along = cx * unit[rows, 0, None] + cy * unit[rows, 1, None] + cz * unit[rows, 2, None]
        dist2 = cx * cx + cy * cy + cz * cz - along * along
        ri, ti = np.nonzero(dist2 <= radius2[None, :] + 1e-9 * (cx * cx + cy * cy + cz * cz))
        if len(ri):
            gi = ri + rows.start
            d = directions[gi]
            s_ = origins[gi] - v0[ti]
            a, b = e1[ti], e2[ti]
            p = np.cross(d, b)
            det = (a * p).sum(1)
            with np.errstate(divide="ignore", invalid="ignore"):
                inv = 1.0 / det
                uu = (s_ * p).sum(1) * inv
                q = np.cross(s_, a)
                vv = (d * q).sum(1) * inv
                tt = (b * q).sum(1) * inv
            tn = np.asarray(tnear, float)[gi] if np.ndim(tnear) else tnear
            tf = np.asarray(tfar, float)[gi] if np.ndim(tfar) else tfar
            with np.errstate(invalid="ignore"):
                in_range = (det != 0) & (tt >= tn) & (tt <= tf)
                margin = np.minimum(np.minimum(uu, vv), 1 - uu - vv)
                hit = in_range & (margin >= 0)
            t[ri, ti] = np.where(hit, tt, np.inf)
            u[ri, ti] = uu
            v[ri, ti] = vv
            near_edge[ri, ti] = in_range & (np.abs(margin) <= edge_eps)
        yield rows, t, u, v, near_edge


def quadric_roots(
    q: Any, lo: Any, hi: Any, origins: Any, directions: Any, tnear: Any, tfar: Any, box: bool = True
) -> np.ndarray:
    """(N, 2) accepted roots (inf where none), ascending, of a quadric along each ray."""
    A, B, C, D, E, F, G, H, I, J = [float(x) for x in q]
    o, d = np.asarray(origins, float), np.asarray(directions, float)
    ox, oy, oz = o.T
    dx, dy, dz = d.T
    a = A * dx * dx + B * dy * dy + C * dz * dz + D * dx * dy + E * dx * dz + F * dy * dz
    b = (
        2 * (A * ox * dx + B * oy * dy + C * oz * dz)
        + D * (ox * dy + oy * dx)
        + E * (ox * dz + oz * dx)
        + F * (oy * dz + oz * dy)
        + G * dx
        + H * dy
        + I * dz
    )
    c = A * ox * ox + B * oy * oy + C * oz * oz + D * ox * oy + E * ox * oz + F * oy * oz + G * ox + H * oy + I * oz + J
    with np.errstate(divide="ignore", invalid="ignore"):
        linear = np.abs(a) <= 1e-14 * (np.abs(b) + np.abs(c) + 1e-300)
        disc = b * b - 4 * a * c
        sq = np.sqrt(np.maximum(disc, 0))
        r0 = (-b - sq) / (2 * a)
        r1 = (-b + sq) / (2 * a)
        lin = np.where(b != 0, -c / b, np.inf)
    roots = np.stack([np.minimum(r0, r1), np.maximum(r0, r1)], axis=1)
    roots[disc < 0] = np.inf
    roots[linear] = np.stack([lin, np.full_like(lin, np.inf)], axis=1)[linear]
    tn = np.asarray(tnear, float)[:, None] if np.ndim(tnear) else tnear
    tf = np.asarray(tfar, float)[:, None] if np.ndim(tfar) else tfar
    ok = np.isfinite(roots) & (roots >= tn) & (roots <= tf)
    if box:
        with np.errstate(invalid="ignore"):
            pts = o[:, None, :] + roots[..., None] * d[:, None, :]
        tol = 1e-9 * (1 + np.abs(np.asarray(hi) - np.asarray(lo)))
        with np.errstate(invalid="ignore"):
            ok &= np.all((pts >= np.asarray(lo) - tol) & (pts <= np.asarray(hi) + tol), axis=-1)
    roots = np.where(ok, roots, np.inf)
    return np.sort(roots, axis=1)


def quadric_gradient(q: Any, p: Any) -> np.ndarray:
    A, B, C, D, E, F, G, H, I, _J = [float(x) for x in q]
    x, y, z = np.asarray(p, float).T
    return np.stack(
        [2 * A * x + D * y + E * z + G, 2 * B * y + D * x + F * z + H, 2 * C * z + E * x + F * y + I], axis=-1
    )


def _quadric_hits(
    s: Shape, origins: np.ndarray, directions: np.ndarray, tnear: Any, tfar: Any
) -> Tuple[np.ndarray, Callable[[np.ndarray, np.ndarray], np.ndarray]]:
    """Accepted roots (N, 2) of a quadric shape, and a function giving world normals at the
    first root of chosen rays."""
    xf = s.get("transform")
    to_world: Optional[np.ndarray]
    if xf is None:
        o, d, to_world = origins, directions, None
    else:
        inv = np.linalg.inv(xf)
        o = origins @ inv[:3, :3].T + inv[:3, 3]
        d = directions @ inv[:3, :3].T
        to_world = inv[:3, :3].T  # gradients map by the inverse transpose
    roots = quadric_roots(s["q"], s["lo"], s["hi"], o, d, tnear, tfar, box=s.get("sphere") is None)

    def normals(rows: np.ndarray, r: np.ndarray) -> np.ndarray:
        g = quadric_gradient(s["q"], o[rows] + r[:, None] * d[rows])
        if to_world is not None:
            g = g @ to_world.T
        return np.asarray(g / np.linalg.norm(g, axis=1, keepdims=True))

    return roots, normals


def _ray_arrays(
    origins: Any, directions: Any, tnear: Any, tfar: Any
) -> Tuple[np.ndarray, np.ndarray, Union[float, np.ndarray], Union[float, np.ndarray]]:
    """The rays as :meth:`RayScene.intersect` takes them: ``tnear`` None for 0, ``tfar`` None
    for no bound, scalars or one per ray."""
    tn = 0.0 if tnear is None else np.asarray(tnear, float)
    tf = np.inf if tfar is None else np.asarray(tfar, float)
    return np.asarray(origins, float), np.asarray(directions, float), tn, tf


def intersect(
    shapes: Sequence[Shape], origins: Any, directions: Any, tnear: Any = None, tfar: Any = None
) -> Dict[str, np.ndarray]:
    """First hits: t (inf on a miss), mesh_id, face_id, triangle (fan index), u, v, unit
    normal, near_edge (the ray passes within 1e-5 barycentric of a triangle edge, where
    float32 and float64 may disagree) and tied (another face, of this mesh or another shape, is
    hit at the same t to 1e-9 relative: coincident faces, where any of them is a right answer)."""
    origins, directions, tnear, tfar = _ray_arrays(origins, directions, tnear, tfar)
    n = len(origins)
    t = np.full(n, np.inf)
    shape = np.full(n, -1, np.int32)
    face = np.full(n, -1, np.int32)
    fan = np.full(n, -1, np.int32)
    u = np.full(n, np.nan)
    v = np.full(n, np.nan)
    normal = np.full((n, 3), np.nan)
    near_edge = np.zeros(n, bool)
    tied = np.zeros(n, bool)

    def same_t(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        with np.errstate(invalid="ignore"):  # a miss (inf) ties with nothing
            return np.asarray(np.isfinite(b) & (np.abs(a - b) <= 1e-9 * np.abs(b)))

    def update_ties(rows: Any, candidate_t: np.ndarray, candidate_tied: Any) -> None:
        # A candidate as near as the best so far ties with it; a nearer one replaces it.
        previous = t[rows]
        tie = same_t(candidate_t, previous)
        tied[rows] = np.where((candidate_t < previous) & ~tie, candidate_tied, tied[rows] | tie)

    for sid, s in enumerate(shapes):
        if s["kind"] == "mesh":
            tris, tri_face, tri_fan = fan_triangles(s["offsets"], s["indices"])
            centre, scale = _frame(s["vertices"])
            V = (np.asarray(s["vertices"], float) - centre) * scale
            v0, v1, v2 = V[tris[:, 0]], V[tris[:, 1]], V[tris[:, 2]]
            ng = _cross(v1 - v0, v2 - v0)
            o, tn, tf, shift = _enter_box(
                (origins - centre) * scale, directions, np.multiply(tnear, scale), np.multiply(tfar, scale)
            )
            for rows, tt, uu, vv, ne in triangle_hits(o, directions, v0, v1, v2, tn, tf):
                tt = (tt + shift[rows, None]) / scale  # t along the unscaled directions in the scaled frame
                near_edge[rows] |= ne.any(axis=1)
                if tt.shape[1] == 0:
                    continue
                best = np.argmin(tt, axis=1)
                bt = tt[np.arange(len(best)), best]
                other_face = tri_face[None, :] != tri_face[best][:, None]
                update_ties(rows, bt, (same_t(tt, bt[:, None]) & other_face).any(axis=1))
                better = bt < t[rows]
                idx = np.flatnonzero(better) + rows.start
                b = best[better]
                t[idx] = bt[better]
                shape[idx] = sid
                face[idx] = tri_face[b]
                fan[idx] = tri_fan[b]
                u[idx] = uu[better, b]
                v[idx] = vv[better, b]
                nn = ng[b]
                normal[idx] = nn / np.linalg.norm(nn, axis=1, keepdims=True)
        else:
            roots, normals = _quadric_hits(s, origins, directions, tnear, tfar)
            r = roots[:, 0]
            update_ties(slice(None), r, False)
            better = r < t
            t[better] = r[better]
            shape[better] = sid
            face[better] = 0
            fan[better] = 0
            u[better] = 0
            v[better] = 0
            normal[better] = normals(better, r[better])
    return {
        "t": t,
        "mesh_id": shape,
        "face_id": face,
        "triangle": fan,
        "u": u,
        "v": v,
        "normal": normal,
        "near_edge": near_edge,
        "tied": tied,
    }


def all_hit_counts(
    shapes: Sequence[Shape], origins: Any, directions: Any, tnear: Any = None, tfar: Any = None
) -> Dict[str, np.ndarray]:
    """Per ray, the number of distinct faces (and quadric roots) hit, and near_edge."""
    origins, directions, tnear, tfar = _ray_arrays(origins, directions, tnear, tfar)
    n = len(origins)
    counts = np.zeros(n, np.int64)
    near_edge = np.zeros(n, bool)
    for s in shapes:
        if s["kind"] == "mesh":
            tris, tri_face, _ = fan_triangles(s["offsets"], s["indices"])
            centre, scale = _frame(s["vertices"])
            V = (np.asarray(s["vertices"], float) - centre) * scale
            o, tn, tf, _ = _enter_box(
                (origins - centre) * scale, directions, np.multiply(tnear, scale), np.multiply(tfar, scale)
            )
            for rows, tt, _, _, ne in triangle_hits(o, directions, V[tris[:, 0]], V[tris[:, 1]], V[tris[:, 2]], tn, tf):
                near_edge[rows] |= ne.any(axis=1)
                if tt.shape[1] == 0:
                    continue
                faces = np.sort(np.where(np.isfinite(tt), tri_face[None, :], -1), axis=1)
                counts[rows] += (faces[:, 0] >= 0) + ((faces[:, 1:] != faces[:, :-1]) & (faces[:, 1:] >= 0)).sum(axis=1)
        else:
            roots, _ = _quadric_hits(s, origins, directions, tnear, tfar)
            counts += np.isfinite(roots).sum(axis=1)
    return {"counts": counts, "near_edge": near_edge}


def _dot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.asarray(np.einsum("...i,...i->...", x, y))


def winding_number(shapes: Sequence[Shape], points: Any) -> np.ndarray:
    """Generalized winding number of the mesh shapes around each point: signed solid angles of
    every triangle (Van Oosterom-Strackee) summed over 4 pi; quadrics skipped."""
    points = np.asarray(points, float)
    total = np.zeros(len(points))
    for s in shapes:
        if s["kind"] != "mesh":
            continue
        tris, _, _ = fan_triangles(s["offsets"], s["indices"])
        centre, scale = _frame(s["vertices"])
        V = (np.asarray(s["vertices"], float) - centre) * scale
        step = max(1, _CHUNK // max(len(tris), 1))
        for start in range(0, len(points), step):
            p = (points[start : start + step, None, :] - centre) * scale
            a, b, c = V[tris[:, 0]] - p, V[tris[:, 1]] - p, V[tris[:, 2]] - p
            la, lb, lc = (np.linalg.norm(x, axis=-1) for x in (a, b, c))
            det = np.einsum("...i,...i->...", a, _cross(b, c))
            den = la * lb * lc + _dot(a, b) * lc + _dot(b, c) * la + _dot(c, a) * lb
            total[start : start + step] += 2 * np.arctan2(det, den).sum(axis=1) / (4 * np.pi)
    return total


def contains(shapes: Sequence[Shape], points: Any, n_directions: int = 3, method: str = "vote+winding") -> np.ndarray:
    """Parity of the hits along the fixed directions, majority vote, a point being inside when
    it is inside (odd parity) any one shape along a direction. Directions are taken in order
    until the majority is decided, as the C++ core does; with ``method="vote+winding"`` a point
    whose cast directions disagreed is decided by the winding number (meshes only), and with
    ``"winding"`` every point is."""
    points = np.asarray(points, float)
    meshes_only = all(s["kind"] == "mesh" for s in shapes)

    def by_winding(pts: np.ndarray) -> np.ndarray:
        inside = np.zeros(len(pts), bool)
        for s in shapes:
            inside |= winding_number([s], pts) >= 0.5
        return inside

    if method == "winding":
        return by_winding(points)
    inside_votes = np.zeros(len(points), np.int64)
    outside_votes = np.zeros(len(points), np.int64)
    for d in CONTAINS_DIRECTIONS[:n_directions]:
        open_ = ~((2 * inside_votes > n_directions) | (2 * outside_votes >= n_directions))
        if not open_.any():
            break
        pts = points[open_]
        dirs = np.broadcast_to(d, pts.shape)
        inside = np.zeros(len(pts), bool)
        for s in shapes:
            inside |= (all_hit_counts([s], pts, dirs)["counts"] % 2) == 1
        inside_votes[open_] += inside
        outside_votes[open_] += ~inside
    result = 2 * inside_votes > n_directions
    split = (inside_votes > 0) & (outside_votes > 0)
    if method == "vote+winding" and meshes_only and split.any():
        result[split] = by_winding(points[split])
    return result


def closest_point(shapes: Sequence[Shape], points: Any) -> Dict[str, np.ndarray]:
    """Brute-force closest point on every triangle of every mesh, on spheres (closed form) and
    on clipped quadrics (:func:`closest_on_quadric`): point, mesh_id, face_id, distance."""
    points = np.asarray(points, float)
    n = len(points)
    best_d2 = np.full(n, np.inf)
    best_p = np.full((n, 3), np.nan)
    shape = np.full(n, -1, np.int32)
    face = np.full(n, -1, np.int32)
    for sid, s in enumerate(shapes):
        if s["kind"] == "mesh":
            tris, tri_face, _ = fan_triangles(s["offsets"], s["indices"])
            if not len(tris):
                continue
            # Moved to the mesh's centre only: scaled, squared distances of far points would overflow.
            centre, _ = _frame(s["vertices"])
            V = np.asarray(s["vertices"], float) - centre
            a, b, c = V[tris[:, 0]], V[tris[:, 1]], V[tris[:, 2]]
            step = max(1, _CHUNK // len(tris))
            for start in range(0, n, step):
                rows = slice(start, min(start + step, n))
                cp, d2 = _closest_on_triangles(points[rows] - centre, a, b, c)
                k = np.argmin(d2, axis=1)
                dk = d2[np.arange(len(k)), k]
                better = dk < best_d2[rows]
                idx = np.flatnonzero(better) + start
                best_d2[idx] = dk[better]
                best_p[idx] = cp[np.flatnonzero(better), k[better]] + centre
                shape[idx] = sid
                face[idx] = tri_face[k[better]]
        elif s.get("sphere") is not None:
            center, radius = s["sphere"]
            w = points - np.asarray(center)
            length = np.linalg.norm(w, axis=1)
            d2 = (length - radius) ** 2
            better = d2 < best_d2
            with np.errstate(invalid="ignore", divide="ignore"):
                best_p[better] = np.asarray(center) + w[better] * (radius / length[better])[:, None]
            best_d2[better] = d2[better]
            shape[better] = sid
            face[better] = 0
        else:
            cp, d2 = closest_on_quadric(s, points)
            better = d2 < best_d2
            best_p[better] = cp[better]
            best_d2[better] = d2[better]
            shape[better] = sid
            face[better] = 0
    return {"point": best_p, "mesh_id": shape, "face_id": face, "distance": np.sqrt(best_d2)}


def _closest_on_triangles(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """(R, T, 3) closest points and (R, T) squared distances of R points to T triangles."""
    P = p[:, None, :]
    ab, ac = b - a, c - a
    n = _cross(ab, ac)
    nn = np.einsum("tk,tk->t", n, n)
    with np.errstate(divide="ignore", invalid="ignore"):
        # Projection onto the plane, with barycentrics of the projected point.
        w = P - a[None]
        dist_n = np.einsum("rtk,tk->rt", w, n) / nn
        proj = P - dist_n[..., None] * n[None]
        q = proj - a[None]
        d00, d01, d11 = np.einsum("tk,tk->t", ab, ab), np.einsum("tk,tk->t", ab, ac), np.einsum("tk,tk->t", ac, ac)
        d20, d21 = np.einsum("rtk,tk->rt", q, ab), np.einsum("rtk,tk->rt", q, ac)
        denom = d00 * d11 - d01 * d01
        bv = (d11 * d20 - d01 * d21) / denom
        bw = (d00 * d21 - d01 * d20) / denom
    inside = (nn > 0) & (bv >= 0) & (bw >= 0) & (bv + bw <= 1)
    best = np.where(inside[..., None], proj, np.nan)
    best_d2 = np.where(inside, np.einsum("rtk,rtk->rt", P - proj, P - proj), np.inf)
    for s0, s1 in ((a, b), (b, c), (c, a)):
        e = s1 - s0
        ee = np.einsum("tk,tk->t", e, e)
        with np.errstate(divide="ignore", invalid="ignore"):
            tt = np.clip(np.einsum("rtk,tk->rt", P - s0[None], e) / ee, 0, 1)
        tt = np.where(ee > 0, tt, 0)
        cp = s0[None] + tt[..., None] * e[None]
        d2 = np.einsum("rtk,rtk->rt", P - cp, P - cp)
        better = d2 < best_d2
        best = np.where(better[..., None], cp, best)
        best_d2 = np.where(better, d2, best_d2)
    return best, best_d2


# ---------------------------------------------------------------------- closest point on a clipped quadric
_QUADRIC_GRID = 48  # lines per box side and axis sampling the clipped surface
_QUADRIC_STARTS = 4  # nearest samples refined per query and constraint set


def world_quadric(s: Shape) -> Tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    """World-space (A (3, 3) symmetric, b (3,), c) of a quadric shape, f(x) = xᵀAx + bᵀx + c, and
    the world -> local affine map as a (3, 4) array."""
    A_, B, C, D, E, F, G, H, I, J = [float(x) for x in s["q"]]
    Q = np.array(
        [[A_, D / 2, E / 2, G / 2], [D / 2, B, F / 2, H / 2], [E / 2, F / 2, C, I / 2], [G / 2, H / 2, I / 2, J]]
    )
    xf = s.get("transform")
    N = np.eye(4) if xf is None else np.linalg.inv(xf)
    W = N.T @ Q @ N
    return W[:3, :3], 2 * W[:3, 3], W[3, 3], N[:3]


def _quadric_samples(s: Shape) -> Tuple[np.ndarray, np.ndarray]:
    """Points of the clipped surface in world space, from a grid of lines along each local axis
    (the quadratic formula on each), with the box faces each lies on: a line at a side of the
    grid lies in a face, one at two sides is a box edge. Returns (S, 3) points and (S, 6) bool
    (face 2k: local axis k at lo, 2k + 1: at hi)."""
    lo, hi = np.asarray(s["lo"], float), np.asarray(s["hi"], float)
    xf = s.get("transform")
    points: List[np.ndarray] = []
    faces: List[np.ndarray] = []
    g = _QUADRIC_GRID
    for axis in range(3):
        if hi[axis] == lo[axis]:
            continue
        u, v = (axis + 1) % 3, (axis + 2) % 3
        iu, iv = (grid.ravel() for grid in np.meshgrid(np.arange(g), np.arange(g), indexing="ij"))
        o = np.zeros((len(iu), 3))
        o[:, axis] = lo[axis]
        o[:, u] = lo[u] + (hi[u] - lo[u]) * iu / (g - 1)
        o[:, v] = lo[v] + (hi[v] - lo[v]) * iv / (g - 1)
        d = np.zeros_like(o)
        d[:, axis] = hi[axis] - lo[axis]
        roots = quadric_roots(s["q"], lo, hi, o, d, 0.0, 1.0)
        for k in range(2):
            ok = np.isfinite(roots[:, k])
            p = o[ok] + roots[ok, k, None] * d[ok]
            on = np.zeros((len(p), 6), bool)
            on[:, 2 * u] = iu[ok] == 0
            on[:, 2 * u + 1] = iu[ok] == g - 1
            on[:, 2 * v] = iv[ok] == 0
            on[:, 2 * v + 1] = iv[ok] == g - 1
            points.append(p)
            faces.append(on)
    if not points:
        return np.zeros((0, 3)), np.zeros((0, 6), bool)
    p = np.concatenate(points)
    if xf is not None:
        p = p @ xf[:3, :3].T + xf[:3, 3]
    return p, np.concatenate(faces)


def _refine_on_quadric(
    A: np.ndarray,
    b: np.ndarray,
    c: float,
    planes: Sequence[Tuple[np.ndarray, float]],
    x: np.ndarray,
    p: np.ndarray,
    iterations: int = 30,
) -> Tuple[np.ndarray, np.ndarray]:
    """Local projection of start points x (M, 3) for queries p (M, 3) onto the quadric, within
    the planes n.x + d = 0 (a list of (n, d)): Newton on f along its gradient (kept in the
    planes), then Newton on the Lagrange conditions x - p + lambda grad f + sum mu_j n_j = 0,
    f = 0, n_j.x + d_j = 0 (tangent refinement with the surface's curvature). Returns the points
    and whether they converged."""
    M, k = len(x), len(planes)
    n = np.array([pl[0] for pl in planes]).reshape(k, 3)
    d = np.array([pl[1] for pl in planes]).reshape(k)
    # An orthonormal basis of the directions within the planes, for the gradient steps.
    basis = np.linalg.svd(n)[2][k:] if k else np.eye(3)

    def f(y: np.ndarray) -> np.ndarray:
        return np.asarray(np.einsum("mi,ij,mj->m", y, A, y) + y @ b + c)

    def grad(y: np.ndarray) -> np.ndarray:
        return np.asarray(2 * y @ A + b)

    for _ in range(8):
        g = grad(x) @ basis.T @ basis
        gg = np.einsum("mi,mi->m", g, g)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(gg > 0, f(x) / gg, 0)
        x = x - step[:, None] * g
        if k:  # back onto the planes (their rounding)
            x = x - ((x @ n.T + d) @ np.linalg.pinv(n).T)
    g = grad(x)
    G = np.concatenate([g[:, :, None], np.broadcast_to(n.T, (M, 3, k))], axis=2)  # (M, 3, 1 + k)
    multipliers = np.einsum("mij,mj->mi", np.linalg.pinv(G), p - x)
    y = np.concatenate([x, multipliers], axis=1)
    size = 4 + k
    for _ in range(iterations):
        x, lam, mu = y[:, :3], y[:, 3], y[:, 4:]
        g = grad(x)
        r = np.concatenate([x - p + lam[:, None] * g + mu @ n, f(x)[:, None], x @ n.T + d], axis=1)
        Jm = np.zeros((M, size, size))
        Jm[:, :3, :3] = np.eye(3) + 2 * lam[:, None, None] * A
        Jm[:, :3, 3] = g
        Jm[:, 3, :3] = g
        Jm[:, :3, 4:] = n.T
        Jm[:, 4:, :3] = n
        try:
            y = y - np.linalg.solve(Jm, r[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:  # a singular system somewhere (a cone's apex): least squares
            y = y - np.einsum("mij,mj->mi", np.linalg.pinv(Jm), r)
    x, lam, mu = y[:, :3], y[:, 3], y[:, 4:]
    g = grad(x)
    r = np.concatenate(
        [
            x - p + lam[:, None] * g + mu @ n,
            f(x)[:, None] / np.maximum(np.linalg.norm(g, axis=1), 1e-300)[:, None],
            x @ n.T + d,
        ],
        axis=1,
    )
    scale = 1 + np.linalg.norm(p, axis=1) + np.linalg.norm(x, axis=1)
    return x, np.all(np.isfinite(y), axis=1) & (np.linalg.norm(r, axis=1) <= 1e-9 * scale)


def closest_on_quadric(s: Shape, points: Any) -> Tuple[np.ndarray, np.ndarray]:
    """(N, 3) closest points and (N,) squared distances of points to a quadric clipped to its box,
    by dense sampling plus local projection: the surface is sampled by lines through the box
    (:func:`_quadric_samples`), and the few nearest samples of each query are refined by
    :func:`_refine_on_quadric` on the surface alone, within each box face and (exact already)
    along each box edge; refined points leaving the box are dropped; the samples themselves
    stay as candidates. Slow (samples x points), independent of the C++ solver."""
    points = np.asarray(points, float)
    A, b, c, N = world_quadric(s)
    lo, hi = np.asarray(s["lo"], float), np.asarray(s["hi"], float)
    samples, on_face = _quadric_samples(s)
    best_p = np.full((len(points), 3), np.nan)
    best_d2 = np.full(len(points), np.inf)
    if not len(samples) or not len(points):
        return best_p, best_d2
    tol = 1e-9 * (1 + (hi - lo))

    def offer(rows: np.ndarray, x: np.ndarray, ok: np.ndarray) -> None:
        local = x @ N[:, :3].T + N[:, 3]
        with np.errstate(invalid="ignore"):
            ok = ok & np.all((local >= lo - tol) & (local <= hi + tol), axis=1)
            d2 = np.where(ok, ((x - points[rows]) ** 2).sum(1), np.inf)
        better = d2 < best_d2[rows]
        best_d2[rows[better]] = d2[better]
        best_p[rows[better]] = x[better]

    def face_plane(face: int) -> Tuple[np.ndarray, float]:
        axis, side = divmod(face, 2)
        return N[axis, :3], N[axis, 3] - (hi[axis] if side else lo[axis])

    # (the faces a candidate lies on, which samples lie on all of them)
    sets: List[Tuple[Tuple[int, ...], np.ndarray]] = [((), np.ones(len(samples), bool))]
    sets += [((f,), on_face[:, f]) for f in range(6)]
    for f in range(6):
        for h in range(f + 1, 6):
            if f // 2 != h // 2:
                sets.append(((f, h), on_face[:, f] & on_face[:, h]))
    # A singular point of the surface (a cone's apex: gradient 0 on f = 0) no sample line need meet.
    apex = np.linalg.lstsq(2 * A, -b, rcond=None)[0]
    size = abs(c) + np.abs(b) @ np.abs(apex) + np.abs(apex) @ np.abs(A) @ np.abs(apex)
    if abs(apex @ A @ apex + b @ apex + c) <= 1e-10 * size and np.linalg.norm(2 * A @ apex + b) <= 1e-10 * (
        np.abs(A).sum() * np.abs(apex).sum() + np.abs(b).sum()
    ):
        offer(np.arange(len(points)), np.broadcast_to(apex, points.shape), np.ones(len(points), bool))
    step = max(1, (1 << 22) // len(samples))
    for start in range(0, len(points), step):
        stop = min(start + step, len(points))
        for faces, member in sets:
            cand = samples[member]
            if not len(cand):
                continue
            rows = np.arange(start, stop)
            if len(faces) == 2:  # edge crossings: exact already
                for x in cand:
                    offer(rows, np.broadcast_to(x, (len(rows), 3)), np.ones(len(rows), bool))
                continue
            if faces:  # skip the queries whose best is nearer than this face's plane
                n_, d_ = face_plane(faces[0])
                h = (points[rows] @ n_ + d_) / np.linalg.norm(n_)
                rows = rows[h * h < best_d2[rows]]
                if not len(rows):
                    continue
            p = points[rows]
            d2 = ((p[:, None, :] - cand[None]) ** 2).sum(-1)
            k = min(_QUADRIC_STARTS, len(cand))
            nearest = np.argpartition(d2, k - 1, axis=1)[:, :k]
            for j in range(k):
                x0 = cand[nearest[:, j]]
                offer(rows, x0, np.ones(len(x0), bool))  # the sample itself
                x, ok = _refine_on_quadric(A, b, c, [face_plane(f) for f in faces], x0, p)
                offer(rows, x, ok)
    return best_p, best_d2
