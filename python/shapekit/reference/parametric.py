"""Plain-numpy references for shapekit.curves and shapekit.surfaces, written from the textbook
definitions and kept independent of the C++ algorithms: de Casteljau's repeated linear
interpolation, the Bernstein sum, the basis-matrix product U·M·G, the Cox-de Boor recursion
for B-spline basis functions (as full (n_params, n_ctrl) matrices), NURBS as the projection of
a homogeneous B-spline, derivatives by differencing control points (the hodograph) and the
quotient rule, and tensor-product surfaces. Slow on purpose: checked mode and tests only."""

from __future__ import annotations

from math import comb
from typing import Dict, List, Optional, Set, Tuple

import numpy as np

__all__ = [
    "de_casteljau",
    "bernstein",
    "cubic_basis",
    "cox_de_boor",
    "bspline_curve",
    "bspline_curve_derivatives",
    "bezier_derivatives",
    "bspline_surface",
    "basis_patches",
    "bezier_split",
    "bezier_elevate",
    "insert_knot",
]


def de_casteljau(control: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Points (n, dim) of the Bezier curve with control (p + 1, dim) at t (n,) by repeated lerps."""
    points = np.repeat(np.asarray(control, float)[None], len(np.atleast_1d(t)), axis=0)
    t = np.asarray(t, float).reshape(-1, 1, 1)
    while points.shape[1] > 1:
        points = (1 - t) * points[:, :-1] + t * points[:, 1:]
    return points[:, 0]


def bernstein(control: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The Bernstein sum sum_i C(p, i) t^i (1 - t)^(p - i) P_i, points (n, dim)."""
    control = np.asarray(control, float)
    p = len(control) - 1
    t = np.asarray(t, float)[:, None]
    i = np.arange(p + 1)[None]
    weights = np.array([comb(p, k) for k in range(p + 1)], float)[None] * t**i * (1 - t) ** (p - i)
    return np.asarray(weights @ control)


def bezier_derivatives(control: np.ndarray, t: np.ndarray, order: int) -> np.ndarray:
    """(n, order + 1, dim): the curve and its derivatives through the hodographs p ΔP."""
    current = np.asarray(control, float)
    out = []
    for _ in range(order + 1):
        out.append(de_casteljau(current, t) if len(current) else np.zeros((len(t), np.shape(control)[1])))
        current = (len(current) - 1) * np.diff(current, axis=0) if len(current) > 1 else current[:0]
    return np.stack(out, axis=1)


def cubic_basis(basis: np.ndarray, geometry: np.ndarray, u: np.ndarray, derivative: int = 0) -> np.ndarray:
    """U·M·G over segments: geometry (n_segments, 4, dim), global u in [0, n_segments]."""
    geometry = np.asarray(geometry, float)
    u = np.asarray(u, float)
    seg = np.minimum(np.floor(u).astype(int), len(geometry) - 1)
    s = u - seg
    rows = [
        np.stack([s**3, s**2, s, np.ones_like(s)], 1),
        np.stack([3 * s**2, 2 * s, np.ones_like(s), 0 * s], 1),
        np.stack([6 * s, 2 + 0 * s, 0 * s, 0 * s], 1),
        np.stack([6 + 0 * s, 0 * s, 0 * s, 0 * s], 1),
    ]
    U = rows[derivative] if derivative < 4 else np.zeros((len(u), 4))
    return np.asarray(np.einsum("nk,kc,ncd->nd", U, np.asarray(basis, float), geometry[seg]))


def cox_de_boor(knots: np.ndarray, degree: int, t: np.ndarray) -> np.ndarray:
    """B-spline basis matrix (n_params, n_ctrl) by the Cox-de Boor recursion (0/0 = 0). The
    degree-0 functions are the half-open span indicators, except that t at the domain's upper
    end belongs to the last non-empty span."""
    knots = np.asarray(knots, float)
    t = np.asarray(t, float)[:, None]
    n_ctrl = len(knots) - degree - 1
    upper = knots[n_ctrl]
    left, right = knots[:-1][None], knots[1:][None]
    N = ((left <= t) & (t < right)).astype(float)
    last = np.flatnonzero((knots[:-1] < knots[1:]) & (knots[1:] <= upper))[-1]
    N[t[:, 0] >= upper] = 0
    N[t[:, 0] >= upper, last] = 1
    for p in range(1, degree + 1):
        m = N.shape[1] - 1
        a_den = knots[p : p + m] - knots[:m]
        b_den = knots[p + 1 : p + 1 + m] - knots[1 : 1 + m]
        with np.errstate(divide="ignore", invalid="ignore"):
            a = np.where(a_den > 0, (t - knots[:m]) / a_den, 0.0)
            b = np.where(b_den > 0, (knots[p + 1 : p + 1 + m] - t) / b_den, 0.0)
        N = a * N[:, :m] + b * N[:, 1 : m + 1]
    return N[:, :n_ctrl]


def _homogeneous(control: np.ndarray, weights: Optional[np.ndarray]) -> np.ndarray:
    control = np.asarray(control, float)
    w = np.ones(control.shape[:-1]) if weights is None else np.asarray(weights, float)
    return np.concatenate([control * w[..., None], w[..., None]], axis=-1)


def bspline_curve(
    degree: int, knots: np.ndarray, control: np.ndarray, weights: Optional[np.ndarray], t: np.ndarray
) -> np.ndarray:
    """Points (n, dim) of a B-spline (weights None) or NURBS curve."""
    h = cox_de_boor(knots, degree, t) @ _homogeneous(control, weights)
    return np.asarray(h[:, :-1] / h[:, -1:])


def bspline_curve_derivatives(
    degree: int, knots: np.ndarray, control: np.ndarray, weights: Optional[np.ndarray], t: np.ndarray, order: int
) -> np.ndarray:
    """(n, order + 1, dim): derivatives of the homogeneous curve by differencing its control
    points (Q_i = p (P_{i+1} - P_i) / (u_{i+p+1} - u_{i+1}) on the knots without their ends), then
    the quotient rule C_k = (A_k - sum_j C(k, j) w_j C_{k-j}) / w_0."""
    knots = np.asarray(knots, float)
    h = _homogeneous(control, weights)
    homs = []
    p, kn = degree, knots
    for _ in range(order + 1):
        homs.append(
            cox_de_boor(kn, p, t) @ h if p >= 0 and len(h) else np.zeros((len(t), h.shape[1] if h.ndim == 2 else 1))
        )
        if p == 0:
            h = h[:0]
            p = -1
            continue
        if p < 0:
            continue
        den = kn[p + 1 : p + len(h)] - kn[1 : len(h)]
        with np.errstate(divide="ignore", invalid="ignore"):
            h = np.where(den[:, None] > 0, p * np.diff(h, axis=0) / den[:, None], 0.0)
        kn, p = kn[1:-1], p - 1
    if p < 0:
        homs = [x if x.shape[1] == homs[0].shape[1] else np.zeros_like(homs[0]) for x in homs]
    dim = homs[0].shape[1] - 1
    out: List[np.ndarray] = []
    for k in range(order + 1):
        ck = homs[k][:, :dim].copy()
        for j in range(1, k + 1):
            ck -= comb(k, j) * homs[j][:, dim:] * out[k - j]
        out.append(ck / homs[0][:, dim:])
    return np.stack(out, axis=1)


def bspline_surface(
    degree_u: int,
    degree_v: int,
    knots_u: np.ndarray,
    knots_v: np.ndarray,
    control: np.ndarray,
    weights: Optional[np.ndarray],
    u: np.ndarray,
    v: np.ndarray,
) -> np.ndarray:
    """Points (n, dim) of a tensor-product B-spline / NURBS surface at (u[k], v[k])."""
    Nu = cox_de_boor(knots_u, degree_u, u)
    Nv = cox_de_boor(knots_v, degree_v, v)
    h = np.einsum("ni,nj,ijd->nd", Nu, Nv, _homogeneous(control, weights))
    return np.asarray(h[:, :-1] / h[:, -1:])


def basis_patches(
    basis_u: np.ndarray, basis_v: np.ndarray, patches: np.ndarray, patch_id: np.ndarray, u: np.ndarray, v: np.ndarray
) -> np.ndarray:
    """Points (n, dim) of bicubic patches S = U·Mu·P·Mvᵀ·Vᵀ."""
    u, v = np.asarray(u, float), np.asarray(v, float)
    U = np.stack([u**3, u**2, u, np.ones_like(u)], 1) @ np.asarray(basis_u, float)
    V = np.stack([v**3, v**2, v, np.ones_like(v)], 1) @ np.asarray(basis_v, float)
    return np.asarray(np.einsum("ni,nj,nijd->nd", U, V, np.asarray(patches, float)[np.asarray(patch_id)]))


def bezier_split(control: np.ndarray, t: float) -> Tuple[np.ndarray, np.ndarray]:
    """(left, right) control points of the halves [0, t] and [t, 1]: the de Casteljau triangle's edges."""
    pts = np.asarray(control, float)
    left, right = [pts[0]], [pts[-1]]
    while len(pts) > 1:
        pts = (1 - t) * pts[:-1] + t * pts[1:]
        left.append(pts[0])
        right.append(pts[-1])
    return np.array(left), np.array(right[::-1])


def bezier_elevate(control: np.ndarray, times: int) -> np.ndarray:
    """Control points at degree p + times (Q_i = i/(p+1) P_{i-1} + (1 - i/(p+1)) P_i, repeated)."""
    pts = np.asarray(control, float)
    for _ in range(times):
        n = len(pts)
        a = (np.arange(n + 1) / n)[:, None]
        pts = a * np.vstack([pts[:1], pts]) + (1 - a) * np.vstack([pts, pts[-1:]])
    return pts


def insert_knot(
    degree: int, knots: np.ndarray, control: np.ndarray, weights: Optional[np.ndarray], t: float, times: int
) -> Tuple[np.ndarray, np.ndarray, Optional[np.ndarray]]:
    """(knots, control, weights) after inserting t ``times`` times, by Boehm's rule on (w P, w)."""
    p = degree
    knots = np.asarray(knots, float).copy()
    h = _homogeneous(control, weights)
    for _ in range(times):
        k = int(np.searchsorted(knots, t, side="right")) - 1
        new = np.empty((len(h) + 1, h.shape[1]))
        new[: k - p + 1] = h[: k - p + 1]
        new[k + 1 :] = h[k:]
        i = np.arange(k - p + 1, k + 1)
        a = ((t - knots[i]) / (knots[i + p] - knots[i]))[:, None]
        new[i] = a * h[i] + (1 - a) * h[i - 1]
        h = new
        knots = np.insert(knots, k + 1, t)
    return knots, h[:, :-1] / h[:, -1:], (None if weights is None else h[:, -1])


def marching_squares(
    values: np.ndarray, x0: float, y0: float, dx: float, dy: float, level: float
) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Marching squares with the C++ conventions (inside: value >= level; saddles joined when the
    cell mean is >= level; open lines first, each from its smallest edge id; then closed loops).
    Returns (points (n, 2), offsets, closed)."""
    v = np.asarray(values, dtype=float)
    rows, cols = v.shape
    n_h = rows * (cols - 1)
    inside = v >= level
    links: Dict[int, List[int]] = {}

    def join(a: int, b: int) -> None:
        links.setdefault(a, []).append(b)
        links.setdefault(b, []).append(a)

    for r in range(rows - 1):
        for c in range(cols - 1):
            side = [r * (cols - 1) + c, n_h + r * cols + c + 1, (r + 1) * (cols - 1) + c, n_h + r * cols + c]
            corner = [inside[r, c], inside[r, c + 1], inside[r + 1, c + 1], inside[r + 1, c]]
            crossings = [side[k] for k in range(4) if corner[k] != corner[(k + 1) % 4]]
            if len(crossings) == 2:
                join(*crossings)
            elif len(crossings) == 4:
                joined = v[r : r + 2, c : c + 2].sum() * 0.25 >= level
                if corner[0] == joined:  # the corners cut off are 1 and 3
                    join(side[0], side[1])
                    join(side[2], side[3])
                else:  # the corners cut off are 0 and 2
                    join(side[3], side[0])
                    join(side[1], side[2])

    def point(e: int) -> List[float]:
        if e < n_h:
            r, c, r2, c2 = e // (cols - 1), e % (cols - 1), e // (cols - 1), e % (cols - 1) + 1
        else:
            r, c = divmod(e - n_h, cols)
            r2, c2 = r + 1, c
        a, b = v[r, c], v[r2, c2]
        t = (level - a) / (b - a)
        return [x0 + dx * (c + t * (c2 - c)), y0 + dy * (r + t * (r2 - r))]

    used: Set[int] = set()
    points: List[List[float]] = []
    offsets, closed = [0], []

    def walk(start: int, is_closed: bool) -> None:
        previous: Optional[int] = None
        current: Optional[int] = start
        while current is not None and current not in used:
            used.add(current)
            points.append(point(current))
            options = [e for e in links[current] if e != previous and e not in used]
            previous, current = current, (options[0] if options else None)
        offsets.append(len(points))
        closed.append(is_closed)

    for e in sorted(links):
        if e not in used and len(links[e]) == 1:
            walk(e, False)
    for e in sorted(links):
        if e not in used:
            walk(e, True)
    return (
        np.array(points, dtype=float).reshape(-1, 2),
        np.array(offsets, dtype=np.int64),
        np.array(closed, dtype=np.uint8),
    )
