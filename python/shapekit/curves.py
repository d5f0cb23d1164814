"""Parametric curves: cubic segments from basis matrices, Bezier curves of any degree, B-splines
and NURBS.

Every curve evaluates whole numpy arrays of parameters in C++ (TBB threads, GIL released):
``curve(t)`` or ``curve.evaluate(t)`` gives points (n, dim) and ``curve.derivatives(t, k)`` gives
(n, k + 1, dim) with the curve and its first k derivatives. Control points have any dimension
(2-D and 3-D are typical). Parameters outside the curve's ``domain`` raise ``ValueError``.

* :class:`CubicCurve`: P(u) = U·M·G with U = [u³, u², u, 1], any 4x4 basis matrix M
  (:data:`BASIS`: Hermite, Bezier, uniform B-spline, Catmull-Rom, the interpolating cubic through
  four points at u = 0, 1/3, 2/3, 1; :func:`cardinal_matrix` for any tension) and one geometry
  vector G (4, dim) per segment; :meth:`CubicCurve.spline` slides the window along a point list.
* :class:`BezierCurve`: de Casteljau or Bernstein evaluation, hodograph derivatives,
  :meth:`~BezierCurve.split` at t, :meth:`~BezierCurve.elevate` the degree.
* :class:`BSplineCurve`: Cox-de Boor, uniform / open-uniform / any non-decreasing knots
  (:func:`knot_vector`), rational with weights (NURBS), :meth:`~BSplineCurve.insert_knot`.

* :class:`FunctionCurve`: any function P(t) (:func:`parametric_curve`) and explicit curves
  y = f(x) (:func:`explicit_curve`).

All curves share :meth:`~Curve.arc_length` (Gauss-Legendre), :meth:`~Curve.closest_point`
(sampling, then Newton), :meth:`~Curve.curvature` and :func:`adaptive_polyline` (split until
flat within a tolerance). Implicit plane curves f(x, y) = 0 are contoured by marching squares in
C++ (:func:`implicit_curve`, :func:`contour_grid`). Checked mode compares each evaluation with
:mod:`shapekit.reference.parametric`.
"""

from __future__ import annotations

import os
from typing import Any, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from . import _checks, _core
from ._args import require_finite

__all__ = [
    "BASIS",
    "cardinal_matrix",
    "basis_matrix",
    "knot_vector",
    "Curve",
    "CubicCurve",
    "BezierCurve",
    "BSplineCurve",
    "ClosestPoints",
    "nurbs_circle",
    "FunctionCurve",
    "parametric_curve",
    "explicit_curve",
    "Polyline",
    "adaptive_polyline",
    "Contours",
    "contour_grid",
    "implicit_curve",
]


def cardinal_matrix(tension: float = 0.0) -> np.ndarray:
    """The cardinal-spline basis matrix with tension ``tension`` (0: Catmull-Rom, 1: straight
    lines); segments run from G[1] to G[2] with tangents s (G[2] - G[0]), s = (1 - tension) / 2."""
    s = (1.0 - float(tension)) / 2.0
    return np.array([[-s, 2 - s, s - 2, s], [2 * s, s - 3, 3 - 2 * s, -s], [-s, 0, s, 0], [0, 1, 0, 0]], float)


def _interpolating_matrix() -> np.ndarray:
    # The cubic through G0..G3 at u = 0, 1/3, 2/3, 1: M is the inverse of the rows U(u_k).
    rows = np.array([[u**3, u**2, u, 1.0] for u in (0.0, 1 / 3, 2 / 3, 1.0)])
    return np.linalg.inv(rows)


#: 4x4 basis matrices M of P(u) = [u³ u² u 1]·M·G. Geometry vectors G: hermite (P0, P1, T0, T1),
#: bezier (four control points), bspline (uniform cubic B-spline window), catmull-rom (window,
#: the segment from G1 to G2), interpolating (four points passed at u = 0, 1/3, 2/3, 1).
BASIS = {
    "hermite": np.array([[2, -2, 1, 1], [-3, 3, -2, -1], [0, 0, 1, 0], [1, 0, 0, 0]], float),
    "bezier": np.array([[-1, 3, -3, 1], [3, -6, 3, 0], [-3, 3, 0, 0], [1, 0, 0, 0]], float),
    "bspline": np.array([[-1, 3, -3, 1], [3, -6, 3, 0], [-3, 0, 3, 0], [1, 4, 1, 0]], float) / 6.0,
    "catmull-rom": cardinal_matrix(0.0),
    "interpolating": _interpolating_matrix(),
}
for _m in BASIS.values():
    _m.setflags(write=False)


def basis_matrix(basis: Any, tension: Optional[float] = None) -> np.ndarray:
    """A 4x4 float64 basis matrix from a :data:`BASIS` name, ``"cardinal"`` (with ``tension``) or
    an array; anything else raises ValueError."""
    if isinstance(basis, str):
        if basis == "cardinal":
            return cardinal_matrix(0.0 if tension is None else tension)
        if basis not in BASIS:
            raise ValueError(f"unknown basis {basis!r}; use one of {sorted(BASIS) + ['cardinal']} or a 4x4 matrix")
        return np.asarray(BASIS[basis])
    m = np.asarray(basis, dtype=float)
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise ValueError(f"a basis matrix must be a finite 4x4 array, got shape {m.shape}")
    return m


def knot_vector(kind: str, n_ctrl: int, degree: int) -> np.ndarray:
    """Knots (n_ctrl + degree + 1,) of kind ``"uniform"`` (0, 1, 2, ...: domain [p, n_ctrl]) or
    ``"open-uniform"`` (clamped: p + 1 zeros, equal interior steps, p + 1 ones; the curve
    interpolates its end points; domain [0, 1])."""
    n_ctrl, degree = int(n_ctrl), int(degree)
    if degree < 1 or n_ctrl < degree + 1:
        raise ValueError(f"degree {degree} needs degree >= 1 and at least {degree + 1} control points, got {n_ctrl}")
    if kind == "uniform":
        return np.arange(n_ctrl + degree + 1, dtype=float)
    if kind == "open-uniform":
        inner = np.linspace(0.0, 1.0, n_ctrl - degree + 1)
        return np.concatenate([np.zeros(degree), inner, np.ones(degree)])
    raise ValueError(f"knot kind must be 'uniform' or 'open-uniform', got {kind!r}")


def _memory_budget() -> int:
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") * 0.5)
    except (ValueError, OSError, AttributeError):
        return 8 << 30


def check_output_size(n_values: int, what: str) -> None:
    """Raise ValueError when n_values float64 results would not fit in half the memory."""
    need = int(n_values) * 8
    if need > _memory_budget():
        raise ValueError(
            f"{what}: the result needs {need / 2**30:.1f} GiB, more than half the machine's memory "
            f"({_memory_budget() / 2**30:.1f} GiB); evaluate fewer samples or in chunks"
        )


def _params(t: Any, name: str = "t") -> np.ndarray:
    arr = np.asarray(t, dtype=float)
    if arr.ndim > 1:
        raise ValueError(f"{name} must be a scalar or a 1-D array, got shape {arr.shape}")
    return np.ascontiguousarray(arr.reshape(-1))


def _control(points: Any, what: str = "control points", min_rows: int = 1) -> np.ndarray:
    arr = np.ascontiguousarray(np.asarray(points, dtype=float))
    if arr.ndim != 2 or arr.shape[1] < 1 or arr.shape[0] < min_rows:
        raise ValueError(f"{what} must have shape (n, dim) with n >= {min_rows}, got {arr.shape}")
    require_finite(arr, what)
    return arr


class ClosestPoints(NamedTuple):
    """Closest points on a curve: ``t`` (m,) parameters, ``points`` (m, dim), ``distance`` (m,)."""

    t: np.ndarray
    points: np.ndarray
    distance: np.ndarray


class Curve:
    """Base class: a curve of dimension ``dim`` on the parameter interval ``domain``."""

    dim: int
    domain: Tuple[float, float]

    def derivatives(self, t: Any, order: int = 1) -> np.ndarray:
        """(n, order + 1, dim): the curve and its first ``order`` derivatives at t (n,)."""
        raise NotImplementedError

    def _breaks(self) -> np.ndarray:
        """Parameters where the curve may lose smoothness (span ends), sorted, with the domain ends."""
        return np.array(self.domain, float)

    def evaluate(self, t: Any) -> np.ndarray:
        """Points (n, dim) at the parameters t (n,)."""
        return self.derivatives(t, 0)[:, 0]

    __call__ = evaluate

    def sample(self, n: int = 100) -> np.ndarray:
        """n points (n, dim) at equally spaced parameters over the domain."""
        return self.evaluate(np.linspace(*self.domain, int(n)))

    def tangent(self, t: Any) -> np.ndarray:
        """Unit tangents (n, dim) (NaN where the derivative vanishes)."""
        d = self.derivatives(t, 1)[:, 1]
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.asarray(d / np.linalg.norm(d, axis=1, keepdims=True))

    def curvature(self, t: Any) -> np.ndarray:
        """Curvature κ (n,) in 1/length units: |C'|² |C''|² - (C'·C'')², square-rooted, over |C'|³
        (|C' × C''| / |C'|³ in 3-D; the unsigned value in 2-D); NaN where C' = 0."""
        d = self.derivatives(t, 2)
        d1, d2 = d[:, 1], d[:, 2]
        s = np.einsum("ij,ij->i", d1, d1)
        cross2 = np.maximum(s * np.einsum("ij,ij->i", d2, d2) - np.einsum("ij,ij->i", d1, d2) ** 2, 0.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.asarray(np.sqrt(cross2) / s**1.5)

    def arc_length(self, t0: Optional[float] = None, t1: Optional[float] = None, *, pieces: int = 16) -> float:
        """Length of the curve between t0 and t1 (defaults: the domain), by 10-point
        Gauss-Legendre on ``pieces`` subintervals of every smooth span (spans between knots);
        the error falls as (1 / pieces)^20 for smooth spans, ~1e-14 relative at the default."""
        lo, hi = self.domain
        t0 = lo if t0 is None else float(t0)
        t1 = hi if t1 is None else float(t1)
        sign = 1.0
        if t1 < t0:
            t0, t1, sign = t1, t0, -1.0
        if t0 == t1:
            return 0.0
        breaks = self._breaks()
        cuts = np.unique(np.concatenate([[t0, t1], breaks[(breaks > t0) & (breaks < t1)]]))
        edges = np.concatenate([np.linspace(a, b, pieces + 1)[:-1] for a, b in zip(cuts[:-1], cuts[1:])] + [[t1]])
        x, w = np.polynomial.legendre.leggauss(10)
        a, b = edges[:-1, None], edges[1:, None]
        nodes = ((b - a) / 2 * x + (a + b) / 2).ravel()
        speed = np.linalg.norm(self.derivatives(np.clip(nodes, lo, hi), 1)[:, 1], axis=1)
        return sign * float(np.sum(speed.reshape(a.shape[0], -1) * w * (b - a) / 2))

    def closest_point(self, points: Any, *, samples: int = 64, iterations: int = 30) -> ClosestPoints:
        """Closest points on the curve to points (m, dim): the nearest of ``samples`` parameters
        per span, then Newton on (C(t) - q)·C'(t) = 0 clamped to the domain (a local minimum; the
        sampling finds the global one unless two branches come closer than the sample spacing)."""
        q = _control(points, "points")
        if q.shape[1] != self.dim:
            raise ValueError(f"points must have dimension {self.dim}, got {q.shape[1]}")
        lo, hi = self.domain
        breaks = self._breaks()
        grid = np.unique(np.concatenate([np.linspace(a, b, samples + 1) for a, b in zip(breaks[:-1], breaks[1:])]))
        pts = self.evaluate(grid)
        best = np.empty(len(q), dtype=np.int64)
        chunk = max(1, int(2e7 // max(len(grid), 1)))
        for s in range(0, len(q), chunk):  # bounded memory: chunks of queries x samples
            d2 = ((q[s : s + chunk, None, :] - pts[None]) ** 2).sum(-1)
            best[s : s + chunk] = np.argmin(d2, axis=1)
        t = grid[best]
        for _ in range(iterations):
            d = self.derivatives(t, 2)
            r = d[:, 0] - q
            f = np.einsum("ij,ij->i", r, d[:, 1])
            fp = np.einsum("ij,ij->i", r, d[:, 2]) + np.einsum("ij,ij->i", d[:, 1], d[:, 1])
            with np.errstate(invalid="ignore", divide="ignore"):
                step = np.where(fp > 0, f / fp, 0.0)
            t_new = np.clip(t - step, lo, hi)
            if np.all(np.abs(t_new - t) <= 1e-15 * max(1.0, hi - lo)):
                t = t_new
                break
            t = t_new
        p = self.evaluate(t)
        return ClosestPoints(t, p, np.linalg.norm(p - q, axis=1))


class CubicCurve(Curve):
    """Cubic segments P(u) = U·M·G: geometry (n_segments, 4, dim) or (4, dim), basis a 4x4 matrix or
    a :data:`BASIS` name (``"cardinal"`` takes ``tension``). The parameter runs over
    [0, n_segments]: segment k covers [k, k + 1]."""

    def __init__(self, geometry: Any, basis: Any = "bezier", tension: Optional[float] = None) -> None:
        g = np.asarray(geometry, dtype=float)
        if g.ndim == 2:
            g = g[None]
        if g.ndim != 3 or g.shape[1] != 4 or g.shape[2] < 1:
            raise ValueError(
                f"cubic geometry must have shape (4, dim) or (n_segments, 4, dim), got {np.shape(geometry)}"
            )
        self.geometry = np.ascontiguousarray(g)
        self.basis = basis_matrix(basis, tension)
        self.dim = g.shape[2]
        self.domain = (0.0, float(len(g)))

    @classmethod
    def spline(cls, points: Any, basis: Any = "catmull-rom", tension: Optional[float] = None) -> "CubicCurve":
        """The piecewise cubic of a sliding window over points (n, dim), n >= 4: segment k uses
        points k..k+3 (B-spline, Catmull-Rom and cardinal bases; n - 3 segments)."""
        p = _control(points, "points", min_rows=4)
        windows = np.stack([p[k : k + 4] for k in range(len(p) - 3)])
        return cls(windows, basis, tension)

    def _breaks(self) -> np.ndarray:
        return np.arange(len(self.geometry) + 1, dtype=float)

    def derivatives(self, t: Any, order: int = 1) -> np.ndarray:
        u = _params(t, "u")
        check_output_size(len(u) * (order + 1) * self.dim, "cubic curve")
        out = _core.curves.cubic_basis(self.basis, self.geometry, u, int(order))
        return _checks.curves.cubic_derivatives(out, self, u, order)


class BezierCurve(Curve):
    """A Bezier curve of degree n - 1 with control points (n, dim), on t in [0, 1]. ``method`` is
    ``"de-casteljau"`` (repeated linear interpolation, O(p²) per point, stable at any degree) or
    ``"bernstein"`` (the Bernstein sum, O(p) per point, up to degree 1000)."""

    def __init__(self, control: Any, method: str = "de-casteljau") -> None:
        self.control = _control(control, "Bezier control points")
        if method not in ("de-casteljau", "bernstein"):
            raise ValueError(f"method must be 'de-casteljau' or 'bernstein', got {method!r}")
        self.method = method
        self.dim = self.control.shape[1]
        self.domain = (0.0, 1.0)

    @property
    def degree(self) -> int:
        return len(self.control) - 1

    def derivatives(self, t: Any, order: int = 1, method: Optional[str] = None) -> np.ndarray:
        u = _params(t)
        check_output_size(len(u) * (order + 1) * self.dim, "Bezier curve")
        out = _core.curves.bezier(self.control, u, int(order), method or self.method)
        return _checks.curves.bezier_derivatives(out, self, u, order)

    def evaluate(self, t: Any, method: Optional[str] = None) -> np.ndarray:
        """Points (n, dim) at t (n,) in [0, 1], by ``method`` (default: the curve's)."""
        return self.derivatives(t, 0, method)[:, 0]

    __call__ = evaluate

    def split(self, t: float = 0.5) -> Tuple["BezierCurve", "BezierCurve"]:
        """The two Bezier curves of the same degree covering [0, t] and [t, 1] (the edges of the
        de Casteljau triangle, in C++); their union is the curve."""
        t = float(t)
        if not 0.0 <= t <= 1.0:
            raise ValueError(f"split parameter must be in [0, 1], got {t}")
        halves = _checks.curves.bezier_split(_core.curves.bezier_split(self.control, t), self, t)
        return BezierCurve(halves[0], self.method), BezierCurve(halves[1], self.method)

    def elevate(self, times: int = 1) -> "BezierCurve":
        """The same curve at degree p + times: Q_i = i/(p+1) P_{i-1} + (1 - i/(p+1)) P_i, repeated (C++)."""
        if int(times) < 0:
            raise ValueError(f"times must be >= 0, got {times}")
        pts = _checks.curves.bezier_elevate(_core.curves.bezier_elevate(self.control, int(times)), self, int(times))
        return BezierCurve(pts, self.method)


class BSplineCurve(Curve):
    """A B-spline curve of ``degree`` p with control points (n, dim) and ``knots``: an array of
    n + p + 1 non-decreasing values, or ``"open-uniform"`` (default: clamped, domain [0, 1]) or
    ``"uniform"`` (domain [p, n]). With ``weights`` (n,) > 0 it is a NURBS curve. The domain is
    [knots[p], knots[n]]."""

    def __init__(self, control: Any, degree: int = 3, knots: Any = "open-uniform", weights: Any = None) -> None:
        self.control = _control(control, "B-spline control points")
        self.degree = int(degree)
        n = len(self.control)
        if self.degree < 1 or n < self.degree + 1:
            raise ValueError(
                f"a degree-{self.degree} B-spline needs degree >= 1 and at least {self.degree + 1} "
                f"control points, got {n}"
            )
        self.knots = (
            knot_vector(knots, n, self.degree) if isinstance(knots, str) else np.ascontiguousarray(knots, float)
        )
        if self.knots.shape != (n + self.degree + 1,):
            raise ValueError(
                f"a degree-{self.degree} B-spline with {n} control points needs {n + self.degree + 1} "
                f"knots, got shape {self.knots.shape}"
            )
        bad = np.flatnonzero(np.diff(self.knots) < 0)
        if len(bad):
            i = int(bad[0]) + 1
            raise ValueError(
                f"knots must be non-decreasing: knot {i} = {self.knots[i]} < knot {i - 1} = {self.knots[i - 1]}"
            )
        self.weights = None
        if weights is not None:
            w = np.ascontiguousarray(weights, float)
            if w.shape != (n,):
                raise ValueError(f"weights must have shape ({n},), got {w.shape}")
            badw = np.flatnonzero(~(np.isfinite(w) & (w > 0)))
            if len(badw):
                raise ValueError(f"weight {badw[0]} is {w[badw[0]]}; NURBS weights must be finite and > 0")
            self.weights = w
        self.dim = self.control.shape[1]
        self.domain = (float(self.knots[self.degree]), float(self.knots[n]))
        if not self.domain[1] > self.domain[0]:
            raise ValueError(f"the parameter domain [knots[{self.degree}], knots[{n}]] = {self.domain} is empty")
        # The C++ side checks interior multiplicities; fail at construction, not first use.
        _core.curves.bspline(self.degree, self.knots, self.control, self.weights, np.zeros(0), 0)

    @property
    def is_rational(self) -> bool:
        return self.weights is not None

    def _breaks(self) -> np.ndarray:
        k = self.knots[self.degree : len(self.control) + 1]
        return np.unique(k)

    def derivatives(self, t: Any, order: int = 1) -> np.ndarray:
        u = _params(t)
        check_output_size(len(u) * (order + 1) * self.dim, "B-spline curve")
        out = _core.curves.bspline(self.degree, self.knots, self.control, self.weights, u, int(order))
        return _checks.curves.bspline_derivatives(out, self, u, order)

    def insert_knot(self, t: float, times: int = 1) -> "BSplineCurve":
        """The same curve with knot t (strictly inside the domain) inserted ``times`` times (Boehm's
        algorithm on the homogeneous control points, in C++: each insertion replaces p control
        points by p + 1 affine combinations); the multiplicity may not exceed the degree."""
        t = float(t)
        knots, control, weights = _core.curves.insert_knot(
            self.degree, self.knots, self.control, self.weights, t, int(times)
        )
        knots, control, weights = _checks.curves.insert_knot((knots, control, weights), self, t, int(times))
        return BSplineCurve(control, self.degree, knots, weights)


def nurbs_circle(radius: float = 1.0, center: Sequence[float] = (0.0, 0.0)) -> BSplineCurve:
    """The exact circle as a degree-2 NURBS curve (9 control points, weights 1 and √2/2, domain
    [0, 1] in four quarter arcs), in the plane of ``center``'s two coordinates."""
    c = np.asarray(center, float)
    s = np.sqrt(0.5)
    square = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]], float)
    weights = np.array([1, s, 1, s, 1, s, 1, s, 1], float)
    knots = np.array([0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1], float)
    return BSplineCurve(c + float(radius) * square, 2, knots, weights)


# ------------------------------------------------------------------ curves from any function
def _as_points(values: Any, n: int, what: str) -> np.ndarray:
    """A function's output as (n, dim): an (n, dim) array, or one array (or number) per coordinate."""
    if isinstance(values, (tuple, list)):
        values = np.stack([np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in values], axis=1)
    out = np.asarray(values, dtype=float)
    if out.ndim == 1 and n != 1 and out.shape == (n,):
        raise ValueError(f"{what} returned ({n},) values: return (n, dim) points or one array per coordinate")
    if out.ndim != 2 or out.shape[0] != n:
        raise ValueError(f"{what} must return ({n}, dim) points or one array per coordinate, got shape {out.shape}")
    bad = np.flatnonzero(~np.isfinite(out).all(axis=1))
    if len(bad):
        raise ValueError(f"{what} is not finite at parameter index {bad[0]}")
    return out


class FunctionCurve(Curve):
    """A curve P(t) given by any function on ``domain`` = (t0, t1): ``function(t)`` takes a
    (n,) float64 array and returns (n, dim) points or one array per coordinate (x(t), y(t), ...).
    ``derivative`` and ``second_derivative``, when given, return P'(t) and P''(t) the same way;
    otherwise they are five-point differences of step h = 1e-3 * (t1 - t0) (central; one-sided
    near the ends, so the function is never called outside the domain), accurate to ~1e-10
    relative for smooth functions."""

    def __init__(
        self,
        function: Any,
        domain: Sequence[float] = (0.0, 1.0),
        *,
        derivative: Any = None,
        second_derivative: Any = None,
    ) -> None:
        if not callable(function):
            raise ValueError("function must be callable")
        lo, hi = (float(x) for x in domain)
        if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
            raise ValueError(f"domain must be finite (t0, t1) with t1 > t0, got {tuple(domain)}")
        self.function, self.domain = function, (lo, hi)
        self._d1, self._d2 = derivative, second_derivative
        self.dim = self._call(self.function, np.array([lo]), "function").shape[1]

    def _call(self, fn: Any, t: np.ndarray, what: str) -> np.ndarray:
        return _as_points(fn(t), len(t), what)

    def derivatives(self, t: Any, order: int = 1) -> np.ndarray:
        t = _params(t)
        if order not in (0, 1, 2):
            raise ValueError(f"curve derivative order must be 0, 1 or 2, got {order}")
        lo, hi = self.domain
        bad = np.flatnonzero((t < lo) | (t > hi))
        if len(bad):
            raise ValueError(f"t[{bad[0]}] = {t[bad[0]]} lies outside the domain {self.domain}")
        check_output_size(len(t) * (order + 1) * self.dim, "function curve")
        p = self._call(self.function, t, "function")
        terms = [p]
        if order >= 1:
            h = 1e-3 * (hi - lo)
            need = (self._d1 is None) or (order == 2 and self._d2 is None)
            if need:
                d1, d2 = self._differences(t, h)
            terms.append(self._call(self._d1, t, "derivative") if self._d1 is not None else d1)
            if order == 2:
                terms.append(self._call(self._d2, t, "second_derivative") if self._d2 is not None else d2)
        return np.stack(terms, axis=1)

    def _differences(self, t: np.ndarray, h: float) -> Tuple[np.ndarray, np.ndarray]:
        """P' and P'' by five-point differences: central (error ~h^4) where t +- 2h lies in the
        domain, one-sided (~h^4 and ~h^3) near its ends."""
        lo, hi = self.domain

        def f(x: np.ndarray) -> np.ndarray:
            return self._call(self.function, np.clip(x, lo, hi), "function")

        d1, d2 = np.empty((len(t), self.dim)), np.empty((len(t), self.dim))
        left = t - 2 * h < lo
        right = (t + 2 * h > hi) & ~left
        inner = ~(left | right)
        if inner.any():
            m2, m1, p1, p2 = (f(t[inner] + k * h) for k in (-2, -1, 1, 2))
            f0 = f(t[inner])
            d1[inner] = (m2 - 8 * m1 + 8 * p1 - p2) / (12 * h)
            d2[inner] = (-m2 + 16 * m1 - 30 * f0 + 16 * p1 - p2) / (12 * h * h)
        for mask, sign in ((left, 1.0), (right, -1.0)):
            if mask.any():
                g = [f(t[mask] + sign * k * h) for k in range(5)]
                d1[mask] = sign * (-25 * g[0] + 48 * g[1] - 36 * g[2] + 16 * g[3] - 3 * g[4]) / (12 * h)
                d2[mask] = (35 * g[0] - 104 * g[1] + 114 * g[2] - 56 * g[3] + 11 * g[4]) / (12 * h * h)
        return d1, d2


def parametric_curve(function: Any, domain: Sequence[float] = (0.0, 1.0), **kwargs: Any) -> FunctionCurve:
    """The parametric curve P(t) = (x(t), y(t)[, z(t)]) of any vectorized ``function`` for t in
    ``domain`` (see :class:`FunctionCurve`; ``derivative=`` and ``second_derivative=`` give exact
    derivatives). It has every :class:`Curve` method: ``sample``, ``arc_length``, ``curvature``,
    ``closest_point`` and :func:`adaptive_polyline`."""
    return FunctionCurve(function, domain, **kwargs)


def explicit_curve(
    f: Any, x_range: Sequence[float] = (0.0, 1.0), *, derivative: Any = None, second_derivative: Any = None
) -> FunctionCurve:
    """The explicit curve y = f(x) for x in ``x_range``, as the plane curve P(x) = (x, f(x)):
    ``f`` takes and returns (n,) arrays (single-valued, so no vertical tangents). ``derivative``
    and ``second_derivative`` give f' and f'' (default: differences)."""

    def function(x: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        return x, np.broadcast_to(np.asarray(f(x), dtype=float), x.shape)

    def lift(g: Any, k: float) -> Any:
        # (x, g(x))' has the constant first component k: 1 for f', 0 for f''.
        return None if g is None else (lambda x: (np.full_like(x, k), np.asarray(g(x), dtype=float)))

    return FunctionCurve(
        function, x_range, derivative=lift(derivative, 1.0), second_derivative=lift(second_derivative, 0.0)
    )


class Polyline(NamedTuple):
    """A polygonal approximation of a curve: parameters ``t`` (n,), ``points`` (n, dim) and the
    largest measured distance ``max_error`` of the probed curve points from their chords."""

    t: np.ndarray
    points: np.ndarray
    max_error: float


def adaptive_polyline(curve: Curve, tolerance: float, *, initial: int = 8, max_depth: int = 30) -> Polyline:
    """A polyline through points of ``curve`` with few vertices where it is flat and many where
    it bends: every parameter interval (``initial`` per smooth span to start) is probed at 1/4,
    1/2 and 3/4, and split at its middle while a probe lies farther than ``tolerance`` (length
    units) from the chord; all intervals of a round are evaluated in one call. The result's
    ``max_error`` is the largest probe distance of its final chords (<= tolerance unless
    ``max_depth`` halvings were not enough)."""
    tolerance = float(tolerance)
    if not tolerance > 0:
        raise ValueError(f"tolerance must be > 0, got {tolerance!r}")
    if int(initial) < 1:
        raise ValueError(f"initial must be >= 1, got {initial!r}")
    breaks = curve._breaks()
    t = np.unique(np.concatenate([np.linspace(a, b, int(initial) + 1) for a, b in zip(breaks[:-1], breaks[1:])]))
    done = np.zeros(len(t) - 1, dtype=bool)
    fractions = np.array([0.25, 0.5, 0.75])
    worst = 0.0
    for depth in range(int(max_depth) + 1):
        a, b = t[:-1], t[1:]
        todo = np.flatnonzero(~done)
        if len(todo) == 0:
            break
        ta, tb = a[todo], b[todo]
        probes = (ta[:, None] + (tb - ta)[:, None] * fractions[None, :]).ravel()
        ends = curve.evaluate(np.concatenate([ta, tb]))
        pa, pb = ends[: len(todo)], ends[len(todo) :]
        q = curve.evaluate(probes).reshape(len(todo), 3, -1)
        d = (pb - pa)[:, None, :]
        length2 = np.einsum("kij,kij->ki", d, d)
        with np.errstate(invalid="ignore", divide="ignore"):
            s = np.clip(np.where(length2 > 0, np.einsum("kij,kij->ki", q - pa[:, None], d) / length2, 0.0), 0, 1)
        error = np.linalg.norm(q - (pa[:, None] + s[..., None] * d), axis=2).max(axis=1)
        split = error > tolerance
        if depth == max_depth:
            split[:] = False
        finished = todo[~split]
        worst = max(worst, float(error[~split].max())) if len(finished) else worst
        done[finished] = True
        mids = 0.5 * (ta[split] + tb[split])
        keep_done = np.insert(done, todo[split] + 1, False)  # both halves of a split interval stay open
        t = np.insert(t, todo[split] + 1, mids)
        done = keep_done
    return Polyline(t, curve.evaluate(t), worst)


# ------------------------------------------------------------------ implicit plane curves
class Contours(NamedTuple):
    """The level set of an implicit plane curve: ``lines`` is a list of (k, 2) polylines (x, y),
    ``closed`` says for each whether it closes on itself (its first point is not repeated);
    open lines end on the sampling window's border."""

    lines: List[np.ndarray]
    closed: List[bool]


def contour_grid(values: Any, bounds: Sequence[float] = (0.0, 1.0, 0.0, 1.0), level: float = 0.0) -> Contours:
    """Marching squares (C++) on a sampled (rows, cols) grid of values over ``bounds`` = (x0, x1,
    y0, y1): row r at y = y0 + r (y1 - y0) / (rows - 1), column c at x likewise. Grid points with
    value >= ``level`` count as inside; crossings are linearly interpolated on the grid edges and
    a saddle cell joins its inside corners when its mean value is >= level."""
    v = np.ascontiguousarray(np.asarray(values, dtype=float))
    if v.ndim != 2 or v.shape[0] < 2 or v.shape[1] < 2:
        raise ValueError(f"values must be a 2-D grid of at least 2 x 2, got shape {v.shape}")
    x0, x1, y0, y1 = (float(b) for b in bounds)
    dx, dy = (x1 - x0) / (v.shape[1] - 1), (y1 - y0) / (v.shape[0] - 1)
    points, offsets, closed = _core.curves.marching_squares(v, x0, y0, dx, dy, float(level))
    points, offsets, closed = _checks.curves.contour_grid((points, offsets, closed), v, x0, y0, dx, dy, float(level))
    lines = [points[offsets[i] : offsets[i + 1]] for i in range(len(offsets) - 1)]
    return Contours(lines, [bool(c) for c in closed])


def implicit_curve(
    f: Any, bounds: Sequence[float] = (-1.0, 1.0, -1.0, 1.0), resolution: Any = 200, *, level: float = 0.0
) -> Contours:
    """The implicit curve f(x, y) = ``level`` inside ``bounds`` = (x0, x1, y0, y1): ``f`` is
    evaluated once on a grid of ``resolution`` (one number, or (nx, ny)) points per axis with
    numpy arrays (x and y of shape (ny, nx)), then contoured by :func:`contour_grid`. The points
    lie on the grid's edges, where linear interpolation puts the zero; the error is O(h²) in the
    spacing h for a smooth f."""
    nx, ny = (
        (int(resolution), int(resolution)) if np.ndim(resolution) == 0 else (int(resolution[0]), int(resolution[1]))
    )
    if nx < 2 or ny < 2:
        raise ValueError(f"resolution must be at least 2 per axis, got {resolution!r}")
    x0, x1, y0, y1 = (float(b) for b in bounds)
    if not (x1 > x0 and y1 > y0):
        raise ValueError(f"bounds must be (x0, x1, y0, y1) with x1 > x0 and y1 > y0, got {tuple(bounds)}")
    check_output_size(nx * ny, "implicit curve grid")
    y, x = np.meshgrid(np.linspace(y0, y1, ny), np.linspace(x0, x1, nx), indexing="ij")
    values = np.broadcast_to(np.asarray(f(x, y), dtype=float), x.shape)
    bad = np.argwhere(~np.isfinite(values))
    if len(bad):
        r, c = bad[0]
        raise ValueError(f"f is not finite at (x, y) = ({x[r, c]}, {y[r, c]})")
    return contour_grid(values, (x0, x1, y0, y1), level)
