"""shapekit.surfaces against the numpy reference, geomdl, closed forms and fine tessellations."""

import math

import numpy as np
import pytest

import shapekit
from shapekit import curves, surfaces
from shapekit.curves import BASIS
from shapekit.reference import parametric as ref
from shapekit.surfaces import BicubicPatches, BSplineSurface

rng = np.random.default_rng(11)
TERMS = [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)]


def finite_difference_check(surface, u, v, patch=None, h=1e-6, tol=1e-6):
    d = surface.derivatives(u, v, 2, patch)

    def s(a, b):
        return surface.derivatives(a, b, 1, patch)

    du_plus, du_minus, dv_plus, dv_minus = s(u + h, v), s(u - h, v), s(u, v + h), s(u, v - h)
    scale = max(1.0, np.abs(d).max())
    np.testing.assert_allclose((du_plus[:, 0] - du_minus[:, 0]) / (2 * h), d[:, 1], atol=tol * scale)
    np.testing.assert_allclose((dv_plus[:, 0] - dv_minus[:, 0]) / (2 * h), d[:, 2], atol=tol * scale)
    np.testing.assert_allclose((du_plus[:, 1] - du_minus[:, 1]) / (2 * h), d[:, 3], atol=tol * scale)
    np.testing.assert_allclose((dv_plus[:, 1] - dv_minus[:, 1]) / (2 * h), d[:, 4], atol=tol * scale)
    np.testing.assert_allclose((dv_plus[:, 2] - dv_minus[:, 2]) / (2 * h), d[:, 5], atol=tol * scale)


@pytest.mark.parametrize("name", sorted(BASIS))
def test_bicubic_basis_patches_equal_the_reference(name):
    patches = rng.normal(size=(3, 4, 4, 3))
    surface = BicubicPatches(patches, name, basis_v="bezier")
    u, v, pid = rng.uniform(0, 1, 200), rng.uniform(0, 1, 200), rng.integers(0, 3, 200)
    np.testing.assert_allclose(
        surface.evaluate(u, v, pid), ref.basis_patches(surface.basis_u, surface.basis_v, patches, pid, u, v), atol=1e-12
    )
    inner = rng.uniform(0.1, 0.9, (2, 50))
    finite_difference_check(surface, inner[0], inner[1], pid[:50])


def test_bezier_patch_two_ways_and_the_bezier_surface_of_any_degree():
    net = rng.normal(size=(4, 4, 3))
    u, v = rng.uniform(0, 1, (2, 100))
    a = BicubicPatches(net, "bezier").derivatives(u, v, 2)
    b = surfaces.bezier_surface(net).derivatives(u, v, 2)
    np.testing.assert_allclose(a, b, atol=1e-12)
    high = rng.normal(size=(6, 3, 3))
    s = surfaces.bezier_surface(high)
    rows = np.stack([ref.de_casteljau(high[:, j], u) for j in range(3)], 1)  # tensor product by de Casteljau
    expected = np.stack([ref.de_casteljau(rows[k], v[k : k + 1])[0] for k in range(len(u))])
    np.testing.assert_allclose(s.evaluate(u, v), expected, atol=1e-12)
    corners = s.evaluate([0, 1, 0, 1], [0, 0, 1, 1])
    np.testing.assert_allclose(corners, high[[0, -1, 0, -1], [0, 0, -1, -1]], atol=1e-15)


def test_bspline_basis_patches_are_the_uniform_bspline_surface_and_weld_crack_free():
    grid = rng.normal(size=(7, 6, 3))
    patches = BicubicPatches.spline(grid, "bspline")
    assert patches.n_patches == 4 * 3
    surface = BSplineSurface(grid, 3, "uniform", "uniform")  # domain [3, 7] x [3, 6]
    i, j = 2, 1
    u, v = rng.uniform(0, 1, (2, 40))
    np.testing.assert_allclose(
        patches.evaluate(u, v, np.full(40, i * 3 + j)), surface.evaluate(3 + i + u, 3 + j + v), atol=1e-12
    )
    topo = patches.tessellate(5).mesh.topology()
    assert topo.n_components == 1 and topo.n_boundary_loops == 1 and topo.euler_characteristic == 1  # one disk


def test_nurbs_surface_against_the_reference_and_geomdl():
    control = rng.normal(size=(6, 5, 3))
    weights = rng.uniform(0.3, 3, (6, 5))
    ku = np.r_[0, 0, 0, 0, 0.3, 0.6, 1, 1, 1, 1]
    kv = np.r_[0, 0, 0, 0.2, 0.2, 1, 1, 1]
    s = BSplineSurface(control, (3, 2), ku, kv, weights)
    u, v = rng.uniform(0, 1, (2, 60))
    np.testing.assert_allclose(s.evaluate(u, v), ref.bspline_surface(3, 2, ku, kv, control, weights, u, v), atol=1e-12)
    grid = s.evaluate_grid(u[:7], v[:9], 2)
    np.testing.assert_allclose(
        grid.reshape(-1, 6, 3), s.derivatives(np.repeat(u[:7], 9), np.tile(v[:9], 7), 2), atol=1e-12
    )
    pytest.importorskip("geomdl")
    from geomdl import NURBS

    peer = NURBS.Surface()
    peer.degree_u, peer.degree_v = 3, 2
    peer.ctrlpts_size_u, peer.ctrlpts_size_v = 6, 5
    peer.ctrlptsw = np.concatenate([control * weights[..., None], weights[..., None]], -1).reshape(-1, 4).tolist()
    peer.knotvector_u, peer.knotvector_v = ku.tolist(), kv.tolist()
    ours = s.derivatives(u, v, 2)
    for i in range(len(u)):
        skl = peer.derivatives(u[i], v[i], order=2)
        expected = np.array([skl[k][l] for k, l in TERMS])
        np.testing.assert_allclose(ours[i], expected, rtol=0, atol=1e-12 * max(1, np.abs(expected).max()))


def test_convex_hull_of_a_nurbs_surface():
    control = rng.normal(size=(4, 4, 3))
    s = BSplineSurface(control, 3, weights=rng.uniform(0.5, 2, (4, 4)))
    pts = s.evaluate(*rng.uniform(0, 1, (2, 30)))
    from scipy.spatial import Delaunay

    assert (Delaunay(control.reshape(-1, 3)).find_simplex(pts, tol=1e-12) >= 0).all()


ANALYTIC = {
    "sphere": surfaces.sphere(1.5, (1, 2, 3)),
    "torus": surfaces.torus(2, 0.5),
    "ellipsoid": surfaces.ellipsoid(1, 2, 3),
    "cylinder": surfaces.cylinder(1, 2),
    "cone": surfaces.cone(1, 2),
    "paraboloid": surfaces.elliptic_paraboloid(1, 2, 1),
    "hyperboloid1": surfaces.hyperboloid(1, 1, 2, 1),
    "hyperboloid2": surfaces.hyperboloid(1, 2, 1, 2),
    "saddle": surfaces.hyperbolic_paraboloid(1, 2),
    "revolution": surfaces.revolution(curves.BSplineCurve([[1, 0], [2, 1], [0.5, 2], [1, 3]], 3)),
    "sweep": surfaces.sweep(
        curves.BezierCurve([[0, 0, 0], [1, 1, 0], [2, 0, 0]]),
        curves.BezierCurve([[0, 0, 0], [0, 1, 1], [0, 0, 2], [1, 0, 3]]),
    ),
}


@pytest.mark.parametrize("name", sorted(ANALYTIC))
def test_analytic_derivatives(name):
    s = ANALYTIC[name]
    u0, u1, v0, v1 = s.domain
    u = rng.uniform(u0 + 0.01 * (u1 - u0), u1 - 0.01 * (u1 - u0), 40)
    v = rng.uniform(v0 + 0.01 * (v1 - v0), v1 - 0.01 * (v1 - v0), 40)
    finite_difference_check(s, u, v, tol=1e-5)


def test_quadrics_satisfy_their_equations():
    u, v = rng.uniform(0, 1, (2, 100))
    x, y, z = ANALYTIC["ellipsoid"].evaluate(u * 2 * np.pi, v * np.pi).T
    np.testing.assert_allclose(x**2 + (y / 2) ** 2 + (z / 3) ** 2, 1, atol=1e-13)
    x, y, z = ANALYTIC["hyperboloid1"].evaluate(u * 2 * np.pi, 2 * v - 1).T
    np.testing.assert_allclose(x**2 + y**2 - (z / 2) ** 2, 1, atol=1e-12)
    x, y, z = ANALYTIC["hyperboloid2"].evaluate(u * 2 * np.pi, v).T
    np.testing.assert_allclose(x**2 + (y / 2) ** 2 - z**2, -1, atol=1e-12)
    x, y, z = ANALYTIC["saddle"].evaluate(2 * u - 1, 2 * v - 1).T
    np.testing.assert_allclose(z, x**2 - (y / 2) ** 2, atol=1e-14)
    x, y, z = ANALYTIC["paraboloid"].evaluate(u * 2 * np.pi, v).T
    np.testing.assert_allclose(z, x**2 + (y / 2) ** 2, atol=1e-14)


def test_sphere_and_torus_normals_and_curvatures():
    s = surfaces.sphere(1.5, (1, 2, 3))
    u, v = rng.uniform(0, 2 * np.pi, 100), rng.uniform(0.05, np.pi - 0.05, 100)
    np.testing.assert_allclose(s.normals(u, v), (s.evaluate(u, v) - [1, 2, 3]) / 1.5, atol=1e-13)
    c = s.curvatures(u, v)
    np.testing.assert_allclose(c.gaussian, 1 / 1.5**2, atol=1e-12)
    np.testing.assert_allclose(c.mean, -1 / 1.5, atol=1e-12)
    t = surfaces.torus(2, 0.5)
    c = t.curvatures(u, u)
    np.testing.assert_allclose(c.gaussian, np.cos(u) / (0.5 * (2 + 0.5 * np.cos(u))), atol=1e-12)
    np.testing.assert_allclose(
        sorted([c.k1[0], c.k2[0]]), sorted([-1 / 0.5, -np.cos(u[0]) / (2 + 0.5 * np.cos(u[0]))]), atol=1e-12
    )
    saddle = surfaces.hyperbolic_paraboloid(1, 1)
    assert saddle.curvatures([0.0], [0.0]).gaussian[0] == pytest.approx(-4.0)  # z = x² - y² at the origin


def test_revolution_of_a_nurbs_half_circle_is_a_sphere():
    circle = curves.nurbs_circle(1.0)
    half = curves.BSplineCurve(
        circle.control[[6, 7, 0, 1, 2]] * [1, 1], 2, [0, 0, 0, 0.5, 0.5, 1, 1, 1], circle.weights[[6, 7, 0, 1, 2]]
    )
    s = surfaces.revolution(half)
    u, v = rng.uniform(0, 2 * np.pi, 50), rng.uniform(0, 1, 50)
    np.testing.assert_allclose(np.linalg.norm(s.evaluate(u, v), axis=1), 1.0, atol=1e-14)


def test_tessellations_are_closed_where_the_surface_is():
    topo = surfaces.sphere(2.0).tessellate(16).mesh.topology()
    assert topo.is_closed and topo.genus == 0 and topo.is_consistently_oriented and topo.signed_volume > 0
    topo = surfaces.torus(2, 0.5).tessellate((24, 12)).mesh.topology()
    assert topo.is_closed and topo.genus == 1 and topo.signed_volume > 0


def _teapot_report(tess):
    topo = tess.mesh.topology()
    loops = sorted(len(loop) for loop in topo.boundary_loops)
    return topo, loops


def test_teapot_topology():
    pot = surfaces.teapot()
    assert pot.n_patches == 32
    tess = pot.tessellate(8)
    topo, loops = _teapot_report(tess)
    # Welded: body + rim + bottom + handle (touching the body at one published control point,
    # a pinch), the lid and the spout are 3 components; open boundaries: the rim's inner edge and
    # the lid's edge (32 edges each) and both ends of the handle and of the spout (16 each).
    assert topo.n_components == 3
    assert loops == [16, 16, 16, 16, 32, 32]
    assert topo.nonmanifold_edges.size == 0 and len(topo.nonmanifold_vertices) == 1
    assert topo.is_consistently_oriented
    # The poles (lid apex, bottom centre) are single vertices with triangles around them.
    apex = np.flatnonzero(np.all(np.isclose(tess.mesh.vertices, [0, 0, 3.15]), axis=1))
    bottom = np.flatnonzero(np.all(np.isclose(tess.mesh.vertices, [0, 0, 0]), axis=1))
    assert len(apex) == 1 and len(bottom) == 1
    assert np.count_nonzero(tess.mesh.face_sizes == 3) == 8 * 8  # 4 lid + 4 bottom patches x 8 pole quads
    assert topo.bbox[0].tolist() == pytest.approx([-3.0, -2.0, 0.0])


def test_teapot_normals_point_outward():
    pot = surfaces.teapot()
    body = np.arange(4, 12)  # the body patches: compare with the axis's radial direction
    u, v = rng.uniform(0.1, 0.9, (2, len(body)))
    n = pot.normals(u, v, body)
    p = pot.evaluate(u, v, body)
    radial = p * [1, 1, 0]
    assert (np.einsum("ij,ij->i", n, radial) > 0).all()
    lid_top = pot.normals([0.5], [0.05], [20])  # near the knob's apex: up
    assert lid_top[0, 2] > 0.9


def test_tessellation_error_falls_as_h_squared():
    pot = surfaces.teapot()
    steps, errors = [], []
    for n in (4, 8, 16, 32):
        tess = pot.tessellate(n)
        steps.append(1.0 / n)
        errors.append(float(pot._patch_errors(tess).max()))
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert 1.8 < slope < 2.2, (errors, slope)
    ball = surfaces.sphere(1)
    sphere_errors = [ball._patch_errors(ball.tessellate(n)).max() for n in (8, 16, 32, 64)]
    assert 1.9 < np.polyfit(np.log([1 / 8, 1 / 16, 1 / 32, 1 / 64]), np.log(sphere_errors), 1)[0] < 2.1


def test_adaptive_tessellation_meets_the_bound_and_stays_crack_free():
    pot = surfaces.teapot()
    tol = 2e-3
    tess = pot.tessellate(tolerance=tol)
    assert tess.max_error <= tol
    # Measured again independently: the distance from dense surface samples to the mesh.
    from shapekit import RayScene

    uu, vv = np.meshgrid(np.linspace(0, 1, 23), np.linspace(0, 1, 23), indexing="ij")
    pid = np.repeat(np.arange(32), uu.size)
    dense = pot.evaluate(np.tile(uu.ravel(), 32), np.tile(vv.ravel(), 32), pid)
    assert RayScene(tess.mesh).closest_point(dense).distance.max() <= tol * 1.01
    assert len(np.unique(tess.resolution)) > 2  # resolutions differ per edge class
    # A uniform grid with as many faces misses the bound: the adaptive one spends them better.
    same_budget = pot.tessellate(int(math.sqrt(tess.mesh.n_faces / 32)))
    assert pot._patch_errors(same_budget).max() > 1.3 * tol
    _, loops = _teapot_report(tess)
    assert len(loops) == 6  # no cracks between patches


def test_ray_newton_hits_match_the_fine_tessellation():
    pot = surfaces.teapot()
    ys, zs = np.meshgrid(np.linspace(-1.9, 1.9, 25), np.linspace(0.2, 3.0, 25))
    origins = np.stack([np.full(ys.size, 10.0), ys.ravel(), zs.ravel()], 1)
    directions = np.tile([-1.0, 0.0, 0.0], (len(origins), 1))
    hits = pot.intersect_rays(origins, directions, coarse=6)
    assert hits.hit.sum() > 300 and hits.converged[hits.hit].mean() > 0.95
    ok = hits.converged
    on_surface = pot.evaluate(hits.u[ok], hits.v[ok], hits.patch[ok])
    np.testing.assert_allclose(on_surface, hits.point[ok], atol=1e-9)  # Newton lands on S(u, v)
    fine = shapekit.RayScene(pot.tessellate(96).mesh).intersect(origins, directions)
    both = ok & fine.hit
    # The fine mesh is within its chordal error (~1e-4 here) of the surface; grazing rays aside.
    diff = np.abs(hits.t[both] - fine.t[both])
    assert np.median(diff) < 1e-4 and np.quantile(diff, 0.95) < 2e-3
    sphere = surfaces.sphere(1.0)
    o = np.c_[rng.uniform(-0.7, 0.7, (50, 2)), np.full(50, 5.0)]
    h = sphere.intersect_rays(o, np.tile([0, 0, -1.0], (50, 1)))
    np.testing.assert_allclose(h.t, 5 - np.sqrt(1 - (o[:, :2] ** 2).sum(1)), atol=1e-12)
    np.testing.assert_allclose(h.normal, h.point, atol=1e-9)


def test_bad_input_is_a_clear_value_error(monkeypatch):
    with pytest.raises(ValueError, match=r"\(n_patches, 4, 4, 3\)"):
        BicubicPatches(np.zeros((2, 3, 4, 3)))
    with pytest.raises(ValueError, match=r"\(n_u, n_v, 3\)"):
        BSplineSurface(np.zeros((4, 4)))
    with pytest.raises(ValueError, match=r"weight \(1, 2\) is 0.0"):
        w = np.ones((4, 4))
        w[1, 2] = 0
        BSplineSurface(np.zeros((4, 4, 3)), 3, weights=w)
    with pytest.raises(ValueError, match="non-decreasing"):
        BSplineSurface(np.zeros((4, 4, 3)), 3, knots_u=[0, 0, 0, 1, 0.5, 1, 1, 1])
    pot = surfaces.teapot()
    with pytest.raises(ValueError, match=r"patch\[1\] = 32 but the surface has 32 patches"):
        pot.evaluate([0.5, 0.5], [0.5, 0.5], [0, 32])
    with pytest.raises(ValueError, match=r"v\[0\] = 1.5.* outside"):
        pot.evaluate([0.5], [1.5])
    with pytest.raises(ValueError, match="outside the domain"):
        surfaces.sphere().evaluate([0.0], [4.0])
    with pytest.raises(ValueError, match="tolerance must be a positive length"):
        pot.tessellate(tolerance=0)
    monkeypatch.setattr(curves, "_memory_budget", lambda: 1 << 20)
    with pytest.raises(ValueError, match="more than half the machine's memory"):
        pot.tessellate(1000)


def test_checked_mode_catches_a_wrong_result(monkeypatch):
    pot = surfaces.teapot()
    with shapekit.checked():
        pot.evaluate([0.2], [0.3], [5])
        monkeypatch.setattr(ref, "basis_patches", lambda *a: np.zeros((1, 3)))
        with pytest.raises(shapekit.CheckError, match=r"BicubicPatches.derivatives"):
            pot.evaluate([0.2], [0.3], [5])


# --------------------------------------------------------------------------- coordinate curves
def test_coordinate_curves_of_the_sphere_are_meridians_and_parallels():
    sphere = surfaces.sphere(2.0)
    u0, u1, _, _ = sphere.domain
    meridian = sphere.u_curve(1.0)  # u fixed: a half great circle over v
    assert meridian.arc_length() == pytest.approx(2 * math.pi, rel=1e-12)
    assert meridian.curvature([0.7])[0] == pytest.approx(0.5, rel=1e-9)
    v = 0.4
    parallel = sphere.v_curve(v)  # v fixed: a circle of radius 2 sin v (polar angle)
    ring = np.linalg.norm(parallel.sample(32)[:, :2], axis=1)
    assert parallel.arc_length() == pytest.approx(2 * math.pi * ring[0], rel=1e-12)
    np.testing.assert_allclose(ring, ring[0], rtol=1e-12)
    np.testing.assert_allclose(parallel.derivatives([0.3], 1)[0, 1], sphere.derivatives([0.3], [v], 1)[0, 1])
    u_lines, v_lines = sphere.coordinate_curves(5, 4, samples=20)
    assert u_lines.shape == (5, 20, 3) and v_lines.shape == (4, 20, 3)
    np.testing.assert_allclose(np.linalg.norm(u_lines, axis=2), 2.0, rtol=1e-12)
    np.testing.assert_allclose(u_lines[1], sphere.u_curve(np.linspace(u0, u1, 5)[1]).sample(20), rtol=1e-12)


def test_coordinate_curves_of_a_bezier_patch_are_its_boundary_curves():
    control = rng.normal(size=(4, 4, 3))
    patch = surfaces.bezier_surface(control)
    edge = patch.u_curve(0.0)  # u = 0: the Bezier curve of the first control row
    t = np.linspace(0, 1, 9)
    np.testing.assert_allclose(edge(t), curves.BezierCurve(control[0])(t), rtol=1e-12, atol=1e-12)
    polyline = curves.adaptive_polyline(patch.v_curve(0.5), 1e-4)
    assert polyline.max_error <= 1e-4
    with pytest.raises(ValueError, match="outside the domain"):
        patch.u_curve(1.5)


def test_non_finite_control_points_are_named_by_their_index():
    grid = np.zeros((4, 4, 3))
    grid[..., 0], grid[..., 1] = np.meshgrid(np.arange(4.0), np.arange(4.0), indexing="ij")
    bad = np.stack([grid, grid])
    bad[1, 2, 3, 1] = np.nan
    with pytest.raises(
        ValueError, match=r"bicubic patches \(patch, row, column\): point \(1, 2, 3\) has a non-finite coordinate nan"
    ):
        shapekit.surfaces.BicubicPatches(bad)
    control = grid.copy()
    control[0, 2, 2] = np.inf
    with pytest.raises(ValueError, match=r"surface control points: point \(0, 2\) has a non-finite coordinate inf"):
        shapekit.surfaces.BSplineSurface(control, 3)
    with pytest.raises(ValueError, match=r"control points: point 1 has a non-finite coordinate nan"):
        shapekit.curves.BSplineCurve([[0, 0], [1, np.nan], [2, 0], [3, 1]], 3)
