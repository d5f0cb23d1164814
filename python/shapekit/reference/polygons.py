"""Plain-numpy brute-force reference of shapekit.polygons: every pair of edges, every
vertex against every edge, every pair of triangles; and the bilinear coordinates of points on
quads by vectorised Newton steps."""

from typing import List, Tuple

import numpy as np


def _orient(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    return np.asarray(
        np.sign((b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0]))
    )


def _on_segment(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    return np.asarray(
        (np.minimum(a[..., 0], b[..., 0]) <= c[..., 0])
        & (c[..., 0] <= np.maximum(a[..., 0], b[..., 0]))
        & (np.minimum(a[..., 1], b[..., 1]) <= c[..., 1])
        & (c[..., 1] <= np.maximum(a[..., 1], b[..., 1]))
    )


def self_intersections(xy: np.ndarray) -> np.ndarray:
    p = np.asarray(xy, dtype=float)
    n = len(p)
    i, j = np.triu_indices(n, 1)
    a, b, c, d = p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]
    o1, o2, o3, o4 = _orient(a, b, c), _orient(a, b, d), _orient(c, d, a), _orient(c, d, b)
    meet = (
        ((o1 * o2 < 0) & (o3 * o4 < 0))
        | ((o1 == 0) & _on_segment(a, b, c))
        | ((o2 == 0) & _on_segment(a, b, d))
        | ((o3 == 0) & _on_segment(c, d, a))
        | ((o4 == 0) & _on_segment(c, d, b))
    )
    adjacent = (j == i + 1) | ((i == 0) & (j == n - 1))
    # consecutive edges: shared corner s, far ends p_ and q_
    wrap = (i == 0) & (j == n - 1) & ~(j == i + 1)
    s = np.where(wrap[:, None], p[0], p[j % n])
    far_p = np.where(wrap[:, None], p[n - 1], p[i])
    far_q = np.where(wrap[:, None], p[1 % n], p[(j + 1) % n])
    point_edge = (far_p == s).all(axis=1) | (far_q == s).all(axis=1)
    fold = (_orient(far_p, s, far_q) == 0) & (((far_q - s) * (far_p - s)).sum(axis=1) > 0)
    bad = np.where(adjacent, point_edge | fold, meet)
    return np.stack([i[bad], j[bad]], 1).astype(np.int32).reshape(-1, 2)


def t_vertices(points: np.ndarray, edges: np.ndarray, tolerance: float) -> np.ndarray:
    p, e = np.asarray(points, dtype=float), np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    rows = []
    for u, w in e:
        a, d = p[u], p[w] - p[u]
        length = np.linalg.norm(d)
        if length * length <= 4 * tolerance * tolerance:
            continue
        r = p - a
        s = r @ d / length
        c = np.cross(r, d)
        hit = (s > tolerance) & (s < length - tolerance) & ((c * c).sum(axis=1) <= tolerance**2 * length * length)
        hit[[u, w]] = False
        rows += [(v, min(u, w), max(u, w)) for v in np.flatnonzero(hit)]
    return np.array(sorted(set(rows)), dtype=np.int32).reshape(-1, 3)


def _triangles(
    points: np.ndarray, offsets: np.ndarray, indices: np.ndarray
) -> Tuple[List[Tuple[np.ndarray, np.ndarray]], List[int]]:
    tris: List[Tuple[np.ndarray, np.ndarray]] = []
    owner: List[int] = []
    for f in range(len(offsets) - 1):
        c = indices[offsets[f] : offsets[f + 1]]
        for k in range(1, len(c) - 1):
            t = points[[c[0], c[k], c[k + 1]]]
            n = np.cross(t[1] - t[0], t[2] - t[0])
            if np.linalg.norm(n) > 0:
                tris.append((t, n / np.linalg.norm(n)))
                owner.append(f)
    return tris, owner


def overlapping_faces(points: np.ndarray, offsets: np.ndarray, indices: np.ndarray, tolerance: float) -> np.ndarray:
    tris, owner = _triangles(np.asarray(points, dtype=float), np.asarray(offsets), np.asarray(indices))
    pairs = set()
    for x in range(len(tris)):
        for y in range(x + 1, len(tris)):
            if owner[x] == owner[y]:
                continue
            (s, ns), (t, nt) = tris[x], tris[y]
            if (np.abs((t - s[0]) @ ns) > tolerance).any() or (np.abs((s - t[0]) @ nt) > tolerance).any():
                continue
            separated = False
            for tri, n in ((s, ns), (t, nt)):
                for e in range(3):
                    axis = np.cross(n, tri[(e + 1) % 3] - tri[e])
                    axis /= np.linalg.norm(axis)
                    a, b = s @ axis, t @ axis
                    if min(a.max(), b.max()) - max(a.min(), b.min()) <= tolerance:
                        separated = True
            if not separated:
                pairs.add((min(owner[x], owner[y]), max(owner[x], owner[y])))
    return np.array(sorted(pairs), dtype=np.int32).reshape(-1, 2)


def bilinear_coordinates(q: np.ndarray, p: np.ndarray, iterations: int) -> np.ndarray:
    """(n, 2) (u, v) of points p (n, dim) on quads q (n, 4, dim): Newton steps on the normal
    equations of p(u, v) = a + u e + v f + u v g = p from (1/2, 1/2), vectorised over quads."""
    a, b, c, d = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    e, f, g = b - a, d - a, a - b + c - d
    uv = np.full((len(q), 2), 0.5)
    for _ in range(iterations):
        u, v = uv[:, :1], uv[:, 1:]
        residual = a + u * e + v * f + u * v * g - p
        du, dv = e + v * g, f + u * g  # the Jacobian's columns
        j11, j12, j22 = (du * du).sum(1), (du * dv).sum(1), (dv * dv).sum(1)
        r1, r2 = (du * residual).sum(1), (dv * residual).sum(1)
        det = j11 * j22 - j12 * j12
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.stack([(j22 * r1 - j12 * r2) / det, (j11 * r2 - j12 * r1) / det], axis=1)
        uv = uv - step
    return uv
