"""Plain-numpy reference implementations of shapekit.fractals (the C++ results are checked
against these): Koch curves, Sierpinski triangle and tetrahedron, pyramid subdivision, the
counter-based Gaussians, midpoint displacement, diamond-square, box counting."""

from __future__ import annotations

from typing import Any, Tuple

import numpy as np

_U = np.uint64


def koch(base: np.ndarray, closed: bool, depth: int) -> np.ndarray:
    """Each segment replaced depth times by four, with the bump on the left."""
    pts = np.asarray(base, dtype=float)
    if closed:
        pts = np.vstack([pts, pts[:1]])
    c, s = 0.5, np.sqrt(3.0) / 2
    for _ in range(depth):
        p, q = pts[:-1], pts[1:]
        d = (q - p) / 3
        a = p + d
        apex = a + np.stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]], axis=1)
        b = p + 2 * d
        pts = np.vstack([np.stack([p, a, apex, b], axis=1).reshape(-1, 2), pts[-1:]])
    return pts[:-1] if closed else pts


def sierpinski_triangle(corners: np.ndarray, depth: int) -> Tuple[np.ndarray, np.ndarray]:
    tris = np.asarray(corners, dtype=float)[None]  # (n, 3 corners, 3)
    for _ in range(depth):
        a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
        ab, bc, ca = 0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a)
        tris = np.stack([np.stack([a, ab, ca], 1), np.stack([ab, b, bc], 1), np.stack([ca, bc, c], 1)], 1).reshape(
            -1, 3, 3
        )
    return tris.reshape(-1, 3), np.arange(3 * len(tris), dtype=np.int32).reshape(-1, 3)


def sierpinski_tetrahedron(corners: np.ndarray, depth: int) -> Tuple[np.ndarray, np.ndarray]:
    tets = np.asarray(corners, dtype=float)[None]  # (n, 4, 3)
    for _ in range(depth):
        tets = (0.5 * (tets[:, :, None, :] + tets[:, None, :, :])).reshape(-1, 4, 3)
    faces = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]], dtype=np.int32)
    tri = (np.arange(len(tets), dtype=np.int32)[:, None, None] * 4 + faces[None]).reshape(-1, 3)
    return tets.reshape(-1, 3), tri


def pyramid_subdivision(
    points: np.ndarray, triangles: np.ndarray, depth: int, height: float
) -> Tuple[np.ndarray, np.ndarray]:
    pts, tri = np.asarray(points, dtype=float), np.asarray(triangles, dtype=np.int64)
    for _ in range(depth):
        nv, nf = len(pts), len(tri)
        ends = np.stack([tri, np.roll(tri, -1, axis=1)], axis=2).reshape(-1, 2)
        keys = np.sort(ends, axis=1)
        edges, inverse = np.unique(keys, axis=0, return_inverse=True)
        mid_id = nv + inverse.reshape(nf, 3)
        mids = 0.5 * (pts[edges[:, 0]] + pts[edges[:, 1]])
        p0, p1, p2 = mids[mid_id[:, 0] - nv], mids[mid_id[:, 1] - nv], mids[mid_id[:, 2] - nv]
        n = np.cross(p1 - p0, p2 - p0)
        length = np.linalg.norm(n, axis=1)
        edge_mean = (
            np.linalg.norm(p0 - p1, axis=1) + np.linalg.norm(p1 - p2, axis=1) + np.linalg.norm(p2 - p0, axis=1)
        ) / 3
        lift = np.where(length > 0, height * np.sqrt(2 / 3) * edge_mean / np.where(length > 0, length, 1), 0.0)
        apex = (p0 + p1 + p2) / 3 + lift[:, None] * n
        apex_id = nv + len(edges) + np.arange(nf)
        a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
        m0, m1, m2 = mid_id[:, 0], mid_id[:, 1], mid_id[:, 2]
        tri = np.stack([a, m0, m2, m0, b, m1, m2, m1, c, m0, m1, apex_id, m1, m2, apex_id, m2, m0, apex_id], 1).reshape(
            -1, 3
        )
        pts = np.vstack([pts, mids, apex])
    return pts, tri.astype(np.int32)


def _splitmix64(z: np.ndarray) -> np.ndarray:
    with np.errstate(over="ignore"):
        z = z + _U(0x9E3779B97F4A7C15)
        z = (z ^ (z >> _U(30))) * _U(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> _U(27))) * _U(0x94D049BB133111EB)
        return np.asarray(z ^ (z >> _U(31)))


def gaussian(seed: int, index: np.ndarray) -> np.ndarray:
    """Box-Muller on two splitmix64 hashes of (seed, index): the same numbers as the C++."""
    key = _splitmix64(np.array([seed], dtype=_U))[0]
    i = np.asarray(index, dtype=_U)
    with np.errstate(over="ignore"):
        h1 = _splitmix64(key + _U(2) * i)
        h2 = _splitmix64(key + _U(2) * i + _U(1))
    u1 = ((h1 >> _U(11)) + _U(1)).astype(float) * 2.0**-53
    u2 = (h2 >> _U(11)).astype(float) * 2.0**-53
    return np.asarray(np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * np.pi * u2))


def midpoint_displacement_1d(depth: int, hurst: float, sigma: float, seed: int) -> np.ndarray:
    n = 1 << depth
    x = np.zeros(n + 1)
    x[n] = sigma * gaussian(seed, np.array([n]))[0]
    scale = sigma * np.sqrt((1 - 2.0 ** (2 * hurst - 2)) / 2)
    for k in range(1, depth + 1):
        step = n >> (k - 1)
        half = step // 2
        i = np.arange(half, n, step)
        x[i] = 0.5 * (x[i - half] + x[i + half]) + scale * 2.0 ** (-k * hurst) * gaussian(seed, i)
    return x


def terrain(depth: int, hurst: float, sigma: float, seed: int, diamond_square: bool) -> np.ndarray:
    n = 1 << depth
    side = n + 1
    z = np.zeros((side, side))

    def noise(rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        return gaussian(seed, (rows * side + cols).astype(np.uint64))

    for r, c in ((0, 0), (0, n), (n, 0), (n, n)):
        z[r, c] = sigma * noise(np.array([r]), np.array([c]))[0]
    shrink, delta, cell = 0.5 ** (0.5 * hurst), sigma, n
    while cell > 1:
        half = cell // 2
        delta *= shrink
        rows, cols = np.meshgrid(np.arange(half, n, cell), np.arange(half, n, cell), indexing="ij")
        mean = 0.25 * (
            z[rows - half, cols - half]
            + z[rows - half, cols + half]
            + z[rows + half, cols - half]
            + z[rows + half, cols + half]
        )
        z[rows, cols] = mean + delta * noise(rows, cols)
        delta *= shrink
        new = z.copy()
        for horizontal in (True, False):
            r0, c0 = (0, half) if horizontal else (half, 0)
            rows, cols = np.meshgrid(np.arange(r0, n + 1, cell), np.arange(c0, n + 1, cell), indexing="ij")
            if horizontal:
                total, count = z[rows, cols - half] + z[rows, cols + half], np.full(rows.shape, 2.0)
                extra = [(rows - half, cols), (rows + half, cols)]
            else:
                total, count = z[rows - half, cols] + z[rows + half, cols], np.full(rows.shape, 2.0)
                extra = [(rows, cols - half), (rows, cols + half)]
            if diamond_square:
                for rr, cc in extra:
                    ok = (rr >= 0) & (rr <= n) & (cc >= 0) & (cc <= n)
                    total = total + np.where(ok, z[np.clip(rr, 0, n), np.clip(cc, 0, n)], 0.0)
                    count = count + ok
            new[rows, cols] = total / count + delta * noise(rows, cols)
        z = new
        cell = half
    return z


def box_count_points(points: np.ndarray, origin: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    return np.array(
        [len(np.unique(np.floor((points - origin) / s).astype(np.int64), axis=0)) for s in sizes], dtype=np.int64
    )


def box_count_polyline(points: np.ndarray, closed: bool, origin: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """Cells crossed over a positive length: per segment, the grid-line crossings of every axis
    (integers strictly between the end coordinates), sorted; each gap's midpoint names a cell."""
    pts = np.asarray(points, dtype=float)
    counts = []
    for size in sizes:
        if len(pts) == 1:
            counts.append(1)
            continue
        u = (pts - origin) / size
        ua, ub = (u, np.roll(u, -1, axis=0)) if closed else (u[:-1], u[1:])
        seg_t = [np.arange(len(ua)), np.arange(len(ua))]
        t_values = [np.zeros(len(ua)), np.ones(len(ua))]
        for a in range(u.shape[1]):
            lo, hi = np.minimum(ua[:, a], ub[:, a]), np.maximum(ua[:, a], ub[:, a])
            first = np.floor(lo).astype(np.int64) + 1
            last = np.ceil(hi).astype(np.int64) - 1
            n = np.maximum(last - first + 1, 0)
            seg = np.repeat(np.arange(len(ua)), n)
            start = np.repeat(np.cumsum(n) - n, n)
            g = np.repeat(first, n) + (np.arange(n.sum()) - start)
            t = (g - ua[seg, a]) / (ub[seg, a] - ua[seg, a])
            seg_t.append(seg)
            t_values.append(t)
        seg, t = np.concatenate(seg_t), np.concatenate(t_values)
        order = np.lexsort((t, seg))
        seg, t = seg[order], t[order]
        same = seg[1:] == seg[:-1]
        positive = same & (t[1:] > t[:-1])
        s, tm = seg[1:][positive], 0.5 * (t[1:][positive] + t[:-1][positive])
        cells = np.floor(ua[s] + tm[:, None] * (ub[s] - ua[s])).astype(np.int64)
        still = np.all(ua == ub, axis=1)
        cells = np.vstack([cells, np.floor(ua[still]).astype(np.int64)])
        counts.append(len(np.unique(cells, axis=0)))
    return np.array(counts, dtype=np.int64)


def pyramid_fractal(
    points: np.ndarray, triangles: np.ndarray, depth: int, height: float, roughness: float, position: float, seed: int
) -> Tuple[np.ndarray, np.ndarray]:
    """One point per triangle per step over a weighted position, lifted along the normal."""
    pts, tri = np.asarray(points, dtype=float), np.asarray(triangles, dtype=np.int64)
    base = 0
    for level in range(depth):
        nv, nf = len(pts), len(tri)
        counters = 4 * (base + np.arange(nf, dtype=np.uint64))
        p = pts[tri]  # (nf, 3 corners, 3)
        if position == 0:
            w = np.ones((nf, 3))
        else:
            w = np.exp(position * np.stack([gaussian(seed + level, counters + _U(k)) for k in range(3)], 1))
        g = gaussian(seed + level, counters + _U(3)) if roughness != 0 else np.zeros(nf)
        n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        length = np.linalg.norm(n, axis=1)
        edges = np.linalg.norm(p - np.roll(p, -1, axis=1), axis=2).sum(axis=1)
        rise = np.sqrt(2 / 3) * edges / 3 * (height + roughness * g)
        lift = np.where(length > 0, rise / np.where(length > 0, length, 1), 0.0)
        apex = (w[:, :, None] * p).sum(axis=1) / w.sum(axis=1, keepdims=True) + lift[:, None] * n
        a = nv + np.arange(nf)
        tri = np.stack([tri[:, 0], tri[:, 1], a, tri[:, 1], tri[:, 2], a, tri[:, 2], tri[:, 0], a], 1).reshape(-1, 3)
        pts = np.vstack([pts, apex])
        base += nf
    return pts, tri.astype(np.int32)


def ifs_points(points: np.ndarray, maps: np.ndarray, depth: int) -> np.ndarray:
    """Every point replaced by its images under all maps, depth times (map-major order)."""
    pts, m = np.asarray(points, dtype=float), np.asarray(maps, dtype=float)
    dim = m.shape[1]
    for _ in range(depth):
        pts = (np.einsum("kij,nj->kni", m[:, :, :dim], pts) + m[:, None, :, dim]).reshape(-1, dim)
    return pts


def uniform(seed: int, index: np.ndarray) -> np.ndarray:
    """The counter-based uniforms in [0, 1) of the C++ chaos game."""
    key = _splitmix64(np.array([seed], dtype=_U))[0]
    with np.errstate(over="ignore"):
        h = _splitmix64(key + np.asarray(index, dtype=_U))
    return np.asarray((h >> _U(11)).astype(float) * 2.0**-53)


def chaos_game(
    maps: np.ndarray, probabilities: np.ndarray, start: np.ndarray, n_points: int, skip: int, seed: int
) -> np.ndarray:
    m, p = np.asarray(maps, dtype=float), np.asarray(probabilities, dtype=float)
    dim = m.shape[1]
    cumulative = np.cumsum(p)
    choice = np.minimum(
        np.searchsorted(cumulative, uniform(seed, np.arange(skip + n_points)) * cumulative[-1], side="right"),
        len(m) - 1,
    )
    x = np.array(start, dtype=float)
    out = np.empty((n_points, dim))
    for i, j in enumerate(choice):
        x = m[j, :, :dim] @ x + m[j, :, dim]
        if i >= skip:
            out[i - skip] = x
    return out


def generator_curve(initiator: np.ndarray, closed: bool, generator: np.ndarray, depth: int) -> np.ndarray:
    pts, g = np.asarray(initiator, dtype=float), np.asarray(generator, dtype=float)[:-1]
    if closed:
        pts = np.vstack([pts, pts[:1]])
    for _ in range(depth):
        p, d = pts[:-1], pts[1:] - pts[:-1]
        x = p[:, None, 0] + g[None, :, 0] * d[:, None, 0] - g[None, :, 1] * d[:, None, 1]
        y = p[:, None, 1] + g[None, :, 0] * d[:, None, 1] + g[None, :, 1] * d[:, None, 0]
        pts = np.vstack([np.stack([x, y], axis=2).reshape(-1, 2), pts[-1:]])
    return pts[:-1] if closed else pts


def escape_time(
    x0: float,
    x1: float,
    y0: float,
    y1: float,
    rows: int,
    cols: int,
    max_iter: int,
    radius: float,
    c: Any = None,
) -> np.ndarray:
    """Escape counts of z -> z^2 + c in real arithmetic, operation for operation as the C++ (numpy's
    complex product may use fused multiply-adds, whose roundings chaotic orbits amplify)."""
    x = x0 + (np.arange(cols) + 0.5) * ((x1 - x0) / cols)
    y = y1 - (np.arange(rows) + 0.5) * ((y1 - y0) / rows)
    gx, gy = np.broadcast_to(x[None, :], (rows, cols)).copy(), np.broadcast_to(y[:, None], (rows, cols)).copy()
    if c is None:
        zr, zi, ar, ai = np.zeros_like(gx), np.zeros_like(gy), gx, gy
    else:
        c = complex(c)
        zr, zi, ar, ai = gx, gy, np.full_like(gx, c.real), np.full_like(gy, c.imag)
    counts = np.zeros((rows, cols), dtype=np.int32)
    r2 = radius * radius
    alive = zr * zr + zi * zi <= r2
    for _ in range(max_iter):
        if not alive.any():
            break
        a, b = zr[alive], zi[alive]
        zr[alive], zi[alive] = a * a - b * b + ar[alive], 2 * a * b + ai[alive]
        counts[alive] += 1
        alive &= zr * zr + zi * zi <= r2
    return counts
