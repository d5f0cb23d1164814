"""Benchmark cases of parametric curves and surfaces: 1M parameters on a degree-3 NURBS curve
(40 control points, non-uniform knots) and a 1000x1000 grid on a bicubic NURBS surface
(12 x 12 control points); quick: 20k parameters and a 100x100 grid. Peers: geomdl (NURBS-Python,
pure Python: timed once on a 20k / 100x100 subset and scaled linearly to the full size; shown as
such) and a plain numpy evaluation (vectorized Cox-de Boor on the spans, then sums; for the grid,
basis matrices and BLAS products)."""

from __future__ import annotations

import time
from functools import partial

import numpy as np

import shapekit
from run import Suite, optional
from shapekit.curves import BSplineCurve
from shapekit.surfaces import BSplineSurface


def _numpy_basis(knots, p, t):
    """Spans (n,) and the p + 1 non-zero basis values (n, p + 1) by the triangular Cox-de Boor."""
    n_ctrl = len(knots) - p - 1
    span = np.clip(np.searchsorted(knots, t, side="right") - 1, p, n_ctrl - 1)
    N = np.zeros((len(t), p + 1))
    N[:, 0] = 1
    left = [None] + [t - knots[span + 1 - j] for j in range(1, p + 1)]
    right = [None] + [knots[span + j] - t for j in range(1, p + 1)]
    for j in range(1, p + 1):
        saved = np.zeros(len(t))
        for r in range(j):
            temp = N[:, r] / (right[r + 1] + left[j - r])
            N[:, r] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        N[:, j] = saved
    return span, N


def _numpy_curve(knots, p, control, weights, t):
    span, N = _numpy_basis(knots, p, t)
    hom = np.hstack([control * weights[:, None], weights[:, None]])
    out = np.zeros((len(t), 4))
    for j in range(p + 1):
        out += N[:, j, None] * hom[span - p + j]
    return out[:, :3] / out[:, 3:]


def _numpy_grid(knots_u, knots_v, p, q, control, weights, u, v):
    def dense(knots, deg, t, n):
        span, N = _numpy_basis(knots, deg, t)
        B = np.zeros((len(t), n))
        for j in range(deg + 1):
            B[np.arange(len(t)), span - deg + j] = N[:, j]
        return B

    Bu, Bv = dense(knots_u, p, u, control.shape[0]), dense(knots_v, q, v, control.shape[1])
    hom = np.concatenate([control * weights[..., None], weights[..., None]], -1)
    grid = np.stack([Bu @ hom[..., k] @ Bv.T for k in range(4)], -1)
    return grid[..., :3] / grid[..., 3:]


def _scaled_peer(suite: Suite, name: str, ours_s: float, fn, scale: float, label: str) -> None:
    """Times fn once (a subset) and records it scaled to the full size."""
    row = suite.rows[-1]
    if fn is None:
        row["peers"][label] = None
    else:
        start = time.perf_counter()
        fn()
        seconds = (time.perf_counter() - start) * scale
        row["peers"][label] = {"seconds": seconds, "ratio": seconds / ours_s}
    print(
        f"{'':<40} "
        + (
            f"{label}: not installed"
            if fn is None
            else f"{label} {row['peers'][label]['seconds']:.1f} s = x{row['peers'][label]['ratio']:.0f}"
        ),
        flush=True,
    )


def run(suite, quick: bool) -> None:
    geomdl = optional("geomdl")
    rng = np.random.default_rng(3)
    p = 3
    control = rng.normal(size=(40, 3))
    weights = rng.uniform(0.5, 2.0, 40)
    inner = np.sort(rng.uniform(0.02, 0.98, 40 - p - 1))
    knots = np.r_[np.zeros(p + 1), inner, np.ones(p + 1)]
    curve = BSplineCurve(control, p, knots, weights)
    n = 20_000 if quick else 1_000_000
    t = rng.uniform(0, 1, n)
    subset = t[:2_000] if quick else t[:20_000]
    with shapekit.checked(False):
        suite.case(
            f"NURBS curve p=3, {n // 1000}k parameters",
            lambda: curve.evaluate(t),
            {"numpy (span Cox-de Boor)": lambda: _numpy_curve(knots, p, control, weights, t)},
        )
        ours_s = suite.rows[-1]["shapekit_s"]
        peer = None
        if geomdl is not None:
            from geomdl import NURBS

            g = NURBS.Curve()
            g.degree = p
            g.ctrlptsw = np.hstack([control * weights[:, None], weights[:, None]]).tolist()
            g.knotvector = knots.tolist()
            params = subset.tolist()
            peer = partial(g.evaluate_list, params)
        _scaled_peer(suite, "curve", ours_s, peer, n / len(subset), f"geomdl ({len(subset) // 1000}k, scaled)")

        m = 100 if quick else 1000
        q = 3
        net = rng.normal(size=(12, 12, 3))
        w2 = rng.uniform(0.5, 2.0, (12, 12))
        ku = np.r_[np.zeros(4), np.sort(rng.uniform(0.05, 0.95, 8)), np.ones(4)]
        kv = np.r_[np.zeros(4), np.sort(rng.uniform(0.05, 0.95, 8)), np.ones(4)]
        surface = BSplineSurface(net, (p, q), ku, kv, w2)
        u = np.linspace(0, 1, m)
        suite.case(
            f"NURBS surface bicubic, {m}x{m} grid",
            lambda: surface.evaluate_grid(u, u),
            {"numpy (basis matrices, BLAS)": lambda: _numpy_grid(ku, kv, p, q, net, w2, u, u)},
        )
        ours_s = suite.rows[-1]["shapekit_s"]
        peer = None
        if geomdl is not None:
            from geomdl import NURBS

            gs = NURBS.Surface()
            gs.degree_u, gs.degree_v = p, q
            gs.ctrlpts_size_u, gs.ctrlpts_size_v = 12, 12
            gs.ctrlptsw = np.concatenate([net * w2[..., None], w2[..., None]], -1).reshape(-1, 4).tolist()
            gs.knotvector_u, gs.knotvector_v = ku.tolist(), kv.tolist()
            small = np.linspace(0, 1, 30 if quick else 100)
            pairs = [(a, b) for a in small for b in small]
            peer = partial(gs.evaluate_list, pairs)
        _scaled_peer(
            suite,
            "surface",
            ours_s,
            peer,
            (m * m) / (30 if quick else 100) ** 2,
            "geomdl (30x30, scaled)" if quick else "geomdl (100x100, scaled)",
        )
        # The point-wise path and tessellation of the teapot, for scale.
        uu, vv = np.meshgrid(u, u, indexing="ij")
        suite.case(
            f"NURBS surface bicubic, {m * m // 1000}k scattered (u, v)",
            lambda: surface.evaluate(uu.ravel(), vv.ravel()),
            {},
        )
        pot = shapekit.surfaces.teapot()
        res = 16 if quick else 64
        suite.case(f"teapot tessellation {res}x{res} per patch", lambda: pot.tessellate(res), {})
