"""shapekit.curves against the numpy reference, geomdl (NURBS-Python) and known values."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import shapekit
from shapekit import curves
from shapekit.curves import BASIS, BezierCurve, BSplineCurve, CubicCurve
from shapekit.reference import parametric as ref

rng = np.random.default_rng(7)
T = np.linspace(0, 1, 33)


@pytest.mark.parametrize("name", sorted(BASIS) + ["cardinal"])
def test_every_basis_matrix_form_equals_the_reference(name):
    geometry = rng.normal(size=(3, 4, 3))
    curve = CubicCurve(geometry, name, tension=0.3)
    u = np.linspace(0, 3, 61)
    got = curve.derivatives(u, 3)
    for k in range(4):
        np.testing.assert_allclose(got[:, k], ref.cubic_basis(curve.basis, geometry, u, k), atol=1e-12)


def test_basis_matrices_mean_what_they_say():
    g = rng.normal(size=(4, 3))
    # Bezier basis = the degree-3 Bezier curve; B-spline basis = a uniform cubic B-spline span.
    np.testing.assert_allclose(CubicCurve(g, "bezier")(T), BezierCurve(g)(T), atol=1e-14)
    spline = BSplineCurve(g, 3, "uniform")
    np.testing.assert_allclose(CubicCurve(g, "bspline")(T), spline(3 + T), atol=1e-14)
    # Hermite: end points and end tangents.
    h = CubicCurve(g, "hermite").derivatives([0.0, 1.0], 1)
    np.testing.assert_allclose(h[:, 0], g[:2], atol=1e-14)
    np.testing.assert_allclose(h[:, 1], g[2:], atol=1e-14)
    # Catmull-Rom and cardinal: through G1, G2 with tangents (1 - tension)/2 (G2 - G0), (G3 - G1).
    for tension in (0.0, 0.5):
        c = CubicCurve(g, "cardinal", tension=tension).derivatives([0.0, 1.0], 1)
        s = (1 - tension) / 2
        np.testing.assert_allclose(c[:, 0], g[1:3], atol=1e-14)
        np.testing.assert_allclose(c[:, 1], [s * (g[2] - g[0]), s * (g[3] - g[1])], atol=1e-14)
    np.testing.assert_array_equal(BASIS["catmull-rom"], curves.cardinal_matrix(0.0))


@given(st.lists(st.floats(-100, 100), min_size=12, max_size=12))
@settings(max_examples=50, deadline=None)
def test_interpolating_cubic_passes_through_its_four_points(values):
    points = np.array(values).reshape(4, 3)
    got = CubicCurve(points, "interpolating")([0, 1 / 3, 2 / 3, 1])
    np.testing.assert_allclose(got, points, atol=1e-11 * max(1, np.abs(points).max()))


def test_interpolating_matrix_is_the_seeds_matrix():
    expected = np.array([[-4.5, 13.5, -13.5, 4.5], [9, -22.5, 18, -4.5], [-5.5, 9, -4.5, 1], [1, 0, 0, 0]])
    np.testing.assert_allclose(BASIS["interpolating"], expected, atol=1e-12)


def test_spline_windows_join_smoothly():
    points = rng.normal(size=(8, 2))
    c = CubicCurve.spline(points, "catmull-rom")
    assert c.domain == (0.0, 5.0)
    np.testing.assert_allclose(c(np.arange(6.0)), points[1:7], atol=1e-13)  # Catmull-Rom interpolates
    left = c.derivatives([2.0 - 1e-9], 1)[0, 1]
    right = c.derivatives([2.0], 1)[0, 1]
    np.testing.assert_allclose(left, right, atol=1e-6)  # C1 at the joins


@given(st.integers(1, 15), st.integers(1, 3), st.integers(0, 2**31))
@settings(max_examples=40, deadline=None)
def test_de_casteljau_equals_bernstein_and_the_reference(degree, dim, seed):
    control = np.random.default_rng(seed).normal(size=(degree + 1, dim))
    curve = BezierCurve(control)
    a = curve.derivatives(T, 3, method="de-casteljau")
    b = curve.derivatives(T, 3, method="bernstein")
    scale = max(1.0, np.abs(a).max())
    np.testing.assert_allclose(a, b, atol=1e-11 * scale)
    np.testing.assert_allclose(a, ref.bezier_derivatives(control, T, 3), atol=1e-11 * scale)
    np.testing.assert_allclose(a[:, 0], ref.bernstein(control, T), atol=1e-12 * scale)


def test_bezier_properties():
    control = rng.normal(size=(6, 3))
    curve = BezierCurve(control)
    np.testing.assert_allclose(curve([0, 1]), control[[0, -1]], atol=1e-15)  # endpoint interpolation
    m = np.array([[0.3, -1, 2], [0.5, 0.2, 0], [1, 1, 1.5]])
    shift = np.array([1.0, -2.0, 0.5])
    moved = BezierCurve(control @ m.T + shift)  # affine invariance
    np.testing.assert_allclose(moved(T), curve(T) @ m.T + shift, atol=1e-12)
    left, right = curve.split(0.3)
    np.testing.assert_allclose(left(T), curve(0.3 * T), atol=1e-13)
    np.testing.assert_allclose(right(T), curve(0.3 + 0.7 * T), atol=1e-13)
    high = curve.elevate(4)
    assert high.degree == 9
    np.testing.assert_allclose(high.derivatives(T, 2), curve.derivatives(T, 2), atol=1e-10)


def test_variation_diminishing_in_the_plane():
    # A line crosses the curve no more often than it crosses the control polygon.
    control = rng.normal(size=(8, 2))
    pts = BezierCurve(control)(np.linspace(0, 1, 4001))
    for angle in np.linspace(0, np.pi, 7):
        n = np.array([np.cos(angle), np.sin(angle)])

        def crossings(p, n=n):
            return int(np.count_nonzero(np.diff(np.sign(p @ n - 0.1)) != 0))

        assert crossings(pts) <= crossings(control)


def _random_knots(draw_seed, n_ctrl, degree):
    g = np.random.default_rng(draw_seed)
    inner = np.sort(g.choice(np.linspace(0.05, 0.95, 19), n_ctrl - degree - 1, replace=True))
    # no interior knot more than degree times
    values, counts = np.unique(inner, return_counts=True)
    inner = np.repeat(values, np.minimum(counts, degree))
    n_ctrl = len(inner) + degree + 1
    return np.r_[np.zeros(degree + 1), inner, np.ones(degree + 1)], n_ctrl


@given(st.integers(1, 5), st.integers(0, 8), st.integers(0, 2**31))
@settings(max_examples=40, deadline=None)
def test_partition_of_unity_and_convex_hull(degree, extra, seed):
    knots, n_ctrl = _random_knots(seed, degree + 1 + extra, degree)
    t = np.random.default_rng(seed).uniform(0, 1, 200)
    basis = BSplineCurve(np.eye(n_ctrl), degree, knots)(t)  # identity control: the basis functions
    assert basis.min() >= -1e-14
    np.testing.assert_allclose(basis.sum(axis=1), 1.0, atol=1e-13)
    np.testing.assert_allclose(basis, ref.cox_de_boor(knots, degree, t), atol=1e-13)
    # Strong convex hull: C(t) in the hull of the p + 1 control points of its span.
    control = np.random.default_rng(seed + 1).normal(size=(n_ctrl, 2))
    w = np.random.default_rng(seed + 2).uniform(0.2, 3, n_ctrl)
    for weights in (None, w):
        curve = BSplineCurve(control, degree, knots, weights)
        pts = curve(t)
        from scipy.optimize import linprog

        for k in range(0, len(t), 40):
            active = np.flatnonzero(basis[k] > 0)
            hull = control[active]
            res = linprog(
                np.zeros(len(active)),
                A_eq=np.vstack([hull.T, np.ones(len(active))]),
                b_eq=np.r_[pts[k], 1.0],
                bounds=[(0, None)] * len(active),
            )
            assert res.status == 0, (k, pts[k])


def test_bspline_matches_the_reference_with_uniform_open_and_nonuniform_knots():
    control = rng.normal(size=(9, 3))
    for knots in ("uniform", "open-uniform", np.r_[0, 0, 0, 0, 0.1, 0.1, 0.4, 0.7, 0.9, 1, 1, 1, 1]):
        c = BSplineCurve(control, 3, knots, rng.uniform(0.5, 2, 9))
        t = np.linspace(*c.domain, 101)
        np.testing.assert_allclose(
            c.derivatives(t, 3),
            ref.bspline_curve_derivatives(3, c.knots, control, c.weights, t, 3),
            rtol=1e-10,
            atol=1e-10,
        )
    np.testing.assert_allclose(BSplineCurve(control, 3)([0, 1]), control[[0, -1]], atol=1e-15)  # clamped ends


def test_local_control():
    control = rng.normal(size=(10, 2))
    c = BSplineCurve(control, 3, "open-uniform")
    moved = control.copy()
    moved[5] += 1.0
    c2 = BSplineCurve(moved, 3, "open-uniform")
    lo, hi = c.knots[5], c.knots[5 + 4]  # N_5 is supported on [u_5, u_9)
    t = np.linspace(0, 1, 500)
    outside = (t < lo) | (t > hi)
    np.testing.assert_array_equal(c(t)[outside], c2(t)[outside])
    assert np.abs(c(t)[~outside] - c2(t)[~outside]).max() > 0.1


def test_knot_insertion_keeps_the_curve():
    control = rng.normal(size=(7, 3))
    for weights in (None, rng.uniform(0.3, 2, 7)):
        c = BSplineCurve(control, 3, np.r_[0, 0, 0, 0, 0.3, 0.5, 0.8, 1, 1, 1, 1], weights)
        for t0, times in ((0.4, 1), (0.5, 2), (0.3, 2)):
            d = c.insert_knot(t0, times)
            assert len(d.control) == len(control) + times
            np.testing.assert_allclose(d.derivatives(T, 2), c.derivatives(T, 2), atol=1e-10)
    with pytest.raises(ValueError, match="maximum multiplicity"):
        c.insert_knot(0.5, 3)
    with pytest.raises(ValueError, match="inside the domain"):
        c.insert_knot(1.0)
    knots, control2, _ = ref.insert_knot(3, c.knots, control, None, 0.45, 2)
    d = BSplineCurve(control, 3, c.knots).insert_knot(0.45, 2)
    np.testing.assert_allclose(d.knots, knots)
    np.testing.assert_allclose(d.control, control2, atol=1e-13)


def test_against_geomdl():
    pytest.importorskip("geomdl")
    from geomdl import NURBS, BSpline

    control = rng.normal(size=(8, 3))
    weights = rng.uniform(0.3, 3, 8)
    knots = np.r_[0, 0, 0, 0, 0.15, 0.4, 0.4, 0.75, 1, 1, 1, 1]
    t = np.linspace(0, 1, 57)
    plain = BSpline.Curve()
    plain.degree, plain.ctrlpts, plain.knotvector = 3, control.tolist(), knots.tolist()
    rational = NURBS.Curve()
    rational.degree = 3
    rational.ctrlptsw = np.hstack([control * weights[:, None], weights[:, None]]).tolist()
    rational.knotvector = knots.tolist()
    for peer, w in ((plain, None), (rational, weights)):
        ours = BSplineCurve(control, 3, knots, w)
        expected = np.array([peer.derivatives(x, order=2) for x in t])
        np.testing.assert_allclose(ours.derivatives(t, 2), expected, rtol=0, atol=1e-12 * np.abs(expected).max())


def test_circle_arc_length_curvature_closest_point():
    circle = curves.nurbs_circle(2.0, (1.0, -1.0))
    t = np.linspace(0, 1, 41)
    np.testing.assert_allclose(np.linalg.norm(circle(t) - [1, -1], axis=1), 2.0, atol=1e-14)
    assert math.isclose(circle.arc_length(), 4 * math.pi, rel_tol=1e-13)
    assert math.isclose(circle.arc_length(0, 0.25), math.pi, rel_tol=1e-13)
    np.testing.assert_allclose(circle.curvature(t), 0.5, atol=1e-12)
    q = np.array([[5.0, -1.0], [1.0, 3.0], [-3.0, -5.0], [1.2, -1.1]])
    near = circle.closest_point(q)
    direction = (q - [1, -1]) / np.linalg.norm(q - [1, -1], axis=1, keepdims=True)
    np.testing.assert_allclose(near.points, [1, -1] + 2 * direction, atol=1e-10)
    np.testing.assert_allclose(near.distance, np.abs(np.linalg.norm(q - [1, -1], axis=1) - 2), atol=1e-10)
    # A helix written as a cubic spline is only approximate; a straight Bezier has length |P3 - P0|.
    line = BezierCurve([[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 3]])
    assert math.isclose(line.arc_length(), 3 * math.sqrt(3), rel_tol=1e-14)
    np.testing.assert_allclose(line.curvature(T), 0.0, atol=1e-12)


def test_bad_input_is_a_clear_value_error():
    with pytest.raises(ValueError, match=r"shape \(4, dim\)"):
        CubicCurve(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="4x4"):
        CubicCurve(np.zeros((4, 2)), np.eye(3))
    with pytest.raises(ValueError, match="unknown basis"):
        CubicCurve(np.zeros((4, 2)), "hermit")
    with pytest.raises(ValueError, match=r"knot 5 = 0.2 < knot 4 = 0.5"):
        BSplineCurve(np.zeros((6, 2)), 3, [0, 0, 0, 0, 0.5, 0.2, 1, 1, 1, 1])
    with pytest.raises(ValueError, match="needs 10 knots"):
        BSplineCurve(np.zeros((6, 2)), 3, [0, 0, 0, 0, 1, 1, 1, 1])
    with pytest.raises(ValueError, match="repeats more than degree"):
        BSplineCurve(np.zeros((8, 2)), 3, [0, 0, 0, 0, 0.5, 0.5, 0.5, 0.5, 1, 1, 1, 1])
    with pytest.raises(ValueError, match=r"weight 2 is 0.0"):
        BSplineCurve(np.zeros((4, 2)), 3, "open-uniform", [1, 1, 0, 1])
    with pytest.raises(ValueError, match=r"weight 1 is -1.0"):
        BSplineCurve(np.zeros((4, 2)), 3, "open-uniform", [1, -1, 1, 1])
    with pytest.raises(ValueError, match="at least 4 control points"):
        BSplineCurve(np.zeros((3, 2)), 3)
    with pytest.raises(ValueError, match="point 1 has a non-finite"):
        BezierCurve([[0, 0], [np.nan, 1]])
    with pytest.raises(ValueError, match=r"t\[1\] = 1.5.* outside"):
        BezierCurve(np.zeros((3, 2)))([0.5, 1.5])
    with pytest.raises(ValueError, match="knot kind"):
        curves.knot_vector("periodic", 5, 3)


def test_too_many_samples_is_refused(monkeypatch):
    monkeypatch.setattr(curves, "_memory_budget", lambda: 1 << 20)
    with pytest.raises(ValueError, match="more than half the machine's memory"):
        BSplineCurve(rng.normal(size=(5, 3)), 3).evaluate(np.zeros(1_000_000))


def test_checked_mode_catches_a_wrong_result(monkeypatch):
    c = BSplineCurve(rng.normal(size=(6, 3)), 3)
    with shapekit.checked():
        c.derivatives(T, 2)  # agrees with the reference
        monkeypatch.setattr(ref, "bspline_curve_derivatives", lambda *a: np.zeros((len(T), 3, 3)))
        with pytest.raises(shapekit.CheckError, match=r"BSplineCurve.derivatives"):
            c.derivatives(T, 2)


# ------------------------------------------------------------ explicit, parametric, adaptive
def test_explicit_curve_y_equals_f_of_x():
    sine = curves.explicit_curve(np.sin, (0, math.pi))
    x = np.linspace(0, math.pi, 7)
    np.testing.assert_array_equal(sine(x), np.stack([x, np.sin(x)], 1))
    # the arc length of sin on [0, pi] is sqrt(2) * 2 E(1/2) = 3.820197789027712
    assert sine.arc_length() == pytest.approx(3.820197789027712, rel=1e-8)
    assert sine.curvature([math.pi / 2])[0] == pytest.approx(1.0, rel=1e-6)  # |f''| / (1 + f'^2)^1.5
    exact = curves.explicit_curve(np.sin, (0, math.pi), derivative=np.cos, second_derivative=lambda x: -np.sin(x))
    np.testing.assert_allclose(exact.derivatives(x, 2)[:, 1], np.stack([np.ones(7), np.cos(x)], 1), rtol=0, atol=1e-15)
    np.testing.assert_allclose(sine.derivatives(x, 2), exact.derivatives(x, 2), atol=2e-7)  # differences, ends included


def test_parametric_curve_from_any_function():
    helix = curves.parametric_curve(lambda t: (np.cos(t), np.sin(t), 0.5 * t), (0, 4 * math.pi))
    assert helix.dim == 3
    assert helix.arc_length() == pytest.approx(4 * math.pi * math.sqrt(1.25), rel=1e-8)
    assert helix.curvature([1.0, 5.0]) == pytest.approx([1 / 1.25] * 2, rel=1e-6)  # r / (r^2 + c^2)
    flat = curves.parametric_curve(lambda t: np.stack([t, t**2], 1), (-1, 1))
    hit = flat.closest_point([[0.0, 1.0]])
    assert hit.distance[0] == pytest.approx(math.sqrt(3) / 2, rel=1e-9)  # t^2 = 1/2
    with pytest.raises(ValueError, match="outside the domain"):
        helix([13.0])
    with pytest.raises(ValueError, match="not finite at parameter index 0"):
        curves.parametric_curve(lambda t: (np.where(t > 0, t, np.inf), t), (0, 1))


@pytest.mark.parametrize("tolerance", [1e-2, 1e-3, 1e-4])
def test_adaptive_polyline_is_within_the_tolerance(tolerance):
    circle = curves.nurbs_circle(1.0)
    line = curves.adaptive_polyline(circle, tolerance)
    assert line.max_error <= tolerance
    # the chord sagitta of a unit circle is 1 - cos(half angle): measured on the polyline itself
    radius_gap = 1 - np.linalg.norm(0.5 * (line.points[1:] + line.points[:-1]), axis=1)
    assert radius_gap.max() <= tolerance
    assert radius_gap.max() > tolerance / 8  # not wastefully fine: halving cuts the error by 4
    assert len(line.t) < 1.5 * 2 * math.pi / math.sqrt(2 * tolerance) * 2 + 9


def test_adaptive_polyline_puts_its_vertices_where_the_curve_bends():
    bend = curves.explicit_curve(lambda x: np.sqrt(x * x + 1e-3), (-1, 1))  # curvature ~ 30 at 0, ~0 at the ends
    line = curves.adaptive_polyline(bend, 1e-4)
    steps = np.diff(line.t)
    assert steps[np.abs(line.t[:-1]) < 0.05].max() < steps[np.abs(line.t[:-1]) > 0.5].min() / 8
    # a uniform polyline needs many more vertices for the same error
    x = np.linspace(-1, 1, len(line.t))
    y = np.sqrt(x * x + 1e-3)
    mid = np.sqrt((0.5 * (x[1:] + x[:-1])) ** 2 + 1e-3)
    assert (0.5 * (y[1:] + y[:-1]) - mid).max() > 4e-4


# ------------------------------------------------------------------- implicit plane curves
def test_implicit_circle_by_marching_squares():
    result = curves.implicit_curve(lambda x, y: x**2 + y**2 - 0.7**2, (-1, 1, -1, 1), 100)
    assert len(result.lines) == 1 and result.closed == [True]
    radius = np.linalg.norm(result.lines[0], axis=1)
    assert np.abs(radius - 0.7).max() < 2e-4  # O(h^2), h = 2/99
    x, y = result.lines[0].T  # counter-clockwise or not:
    area = 0.5 * abs(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    assert area == pytest.approx(math.pi * 0.49, rel=2e-3)


def test_marching_squares_matches_scikit_image_and_the_reference():
    measure = pytest.importorskip("skimage.measure")
    rng = np.random.default_rng(3)
    values = rng.normal(size=(40, 50))
    ours = curves.contour_grid(values, (0, 49, 0, 39), 0.1)  # x = column, y = row
    mine = np.unique(np.round(np.vstack(ours.lines), 9), axis=0)
    theirs = np.unique(np.round(np.vstack(measure.find_contours(values, 0.1))[:, ::-1], 9), axis=0)
    np.testing.assert_array_equal(mine, theirs)  # the same edge crossings
    points, offsets, closed = ref.marching_squares(values, 0.0, 0.0, 1.0, 1.0, 0.1)
    np.testing.assert_array_equal(np.vstack(ours.lines), points)
    np.testing.assert_array_equal([len(line) for line in ours.lines], np.diff(offsets))
    assert ours.closed == closed.astype(bool).tolist()
    for line, is_closed in zip(ours.lines, ours.closed):  # open lines end on the border
        if not is_closed:
            for end in line[[0, -1]]:
                assert end[0] in (0, 49) or end[1] in (0, 39)


def test_marching_squares_saddles_follow_the_cell_mean():
    saddle = np.array([[1.0, -1.0], [-1.0, 1.0]])  # inside corners on a diagonal
    joined = curves.contour_grid(saddle + 0.5, level=0.0)  # mean 0.5 >= 0: one band
    apart = curves.contour_grid(saddle - 0.5, level=0.0)  # mean -0.5 < 0: two corners cut off
    for result in (joined, apart):
        assert len(result.lines) == 2 and result.closed == [False, False]
    # joined: the lines cut off the outside corners (1, 0) and (0, 1)
    assert sorted(tuple(np.round(line.mean(axis=0), 6)) for line in joined.lines) == [(0.125, 0.875), (0.875, 0.125)]
    assert sorted(tuple(np.round(line.mean(axis=0), 6)) for line in apart.lines) == [(0.125, 0.125), (0.875, 0.875)]


def test_implicit_curve_bad_input():
    with pytest.raises(ValueError, match=r"f is not finite at \(x, y\)"):
        curves.implicit_curve(lambda x, y: np.where(x < 0, np.nan, x), (-1, 1, -1, 1), 5)
    with pytest.raises(ValueError, match="bounds"):
        curves.implicit_curve(lambda x, y: x, (1, -1, -1, 1))
    with pytest.raises(ValueError, match="at least 2"):
        curves.contour_grid(np.zeros((1, 5)))
    with pytest.raises(ValueError, match="row 1, column 2"):
        curves.contour_grid(np.array([[0, 0, 0], [0, 0, np.nan]]))
    with shapekit.checked():
        curves.implicit_curve(lambda x, y: np.sin(3 * x) * np.cos(2 * y) - 0.2, resolution=60)
