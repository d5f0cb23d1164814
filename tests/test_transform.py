"""Tests for shapekit.transform against independent references.

References used: scipy.spatial.transform.Rotation, the published OpenGL /
GLU matrix definitions (glFrustum, glOrtho, gluPerspective, gluLookAt)
written out below, hand-computed known values, and trimesh.transformations
when trimesh is installed.
"""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from shapekit import transform as tf

RNG_SEED = 20240521


def hom(points: np.ndarray) -> np.ndarray:
    """(n, 3) -> (n, 4) with w = 1."""
    points = np.asarray(points, dtype=float)
    return np.c_[points, np.ones(len(points))]


def random_unit_vectors(n: int, seed: int = RNG_SEED) -> np.ndarray:
    v = np.random.default_rng(seed).normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1)[:, None]


# ---------------------------------------------------------------------------
# published OpenGL / GLU definitions (from the man pages), written out here
# independently of the implementation
# ---------------------------------------------------------------------------


def gl_frustum(l, r, b, t, n, f):
    A = (r + l) / (r - l)
    B = (t + b) / (t - b)
    C = -(f + n) / (f - n)
    D = -(2 * f * n) / (f - n)
    return np.array(
        [
            [2 * n / (r - l), 0, A, 0],
            [0, 2 * n / (t - b), B, 0],
            [0, 0, C, D],
            [0, 0, -1, 0],
        ],
        dtype=float,
    )


def glu_perspective(fovy_degrees, aspect, z_near, z_far):
    f = 1.0 / math.tan(math.radians(fovy_degrees) / 2.0)  # cotangent(fovy/2)
    return np.array(
        [
            [f / aspect, 0, 0, 0],
            [0, f, 0, 0],
            [0, 0, (z_far + z_near) / (z_near - z_far), 2 * z_far * z_near / (z_near - z_far)],
            [0, 0, -1, 0],
        ],
        dtype=float,
    )


def gl_ortho(l, r, b, t, n, f):
    tx = -(r + l) / (r - l)
    ty = -(t + b) / (t - b)
    tz = -(f + n) / (f - n)
    return np.array(
        [
            [2 / (r - l), 0, 0, tx],
            [0, 2 / (t - b), 0, ty],
            [0, 0, -2 / (f - n), tz],
            [0, 0, 0, 1],
        ],
        dtype=float,
    )


def glu_look_at(eye, center, up):
    eye, center, up = (np.asarray(v, dtype=float) for v in (eye, center, up))
    F = center - eye
    f = F / np.linalg.norm(F)
    up_n = up / np.linalg.norm(up)
    s = np.cross(f, up_n)
    s = s / np.linalg.norm(s)
    u = np.cross(s, f)
    M = np.array(
        [
            [s[0], s[1], s[2], 0],
            [u[0], u[1], u[2], 0],
            [-f[0], -f[1], -f[2], 0],
            [0, 0, 0, 1],
        ]
    )
    T = np.eye(4)
    T[:3, 3] = -eye  # glTranslated(-eyex, -eyey, -eyez)
    return M @ T


# ---------------------------------------------------------------------------
# known values
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "func, src, dst",
    [
        (tf.rotation_z, [1, 0, 0], [0, 1, 0]),
        (tf.rotation_z, [0, 1, 0], [-1, 0, 0]),
        (tf.rotation_x, [0, 1, 0], [0, 0, 1]),
        (tf.rotation_x, [0, 0, 1], [0, -1, 0]),
        (tf.rotation_y, [0, 0, 1], [1, 0, 0]),
        (tf.rotation_y, [1, 0, 0], [0, 0, -1]),
    ],
)
def test_quarter_turns_known_values(func, src, dst):
    out = tf.apply(func(math.pi / 2), [src])
    np.testing.assert_allclose(out, [dst], atol=1e-15)


def test_rotation_z_counter_clockwise_small_angle():
    # looking down +z toward the origin, a small positive turn moves +x toward +y
    out = tf.apply(tf.rotation_z(0.1), [[1.0, 0.0, 0.0]])[0]
    assert out[1] > 0 and out[0] < 1
    np.testing.assert_allclose(out, [math.cos(0.1), math.sin(0.1), 0.0])


def test_translation_and_scaling_known_values():
    np.testing.assert_array_equal(tf.apply(tf.translation([1, -2, 3]), [[1, 1, 1]]), [[2, -1, 4]])
    np.testing.assert_array_equal(tf.apply(tf.scaling(2), [[1, 2, 3]]), [[2, 4, 6]])
    np.testing.assert_array_equal(tf.apply(tf.scaling([1, 2, 3]), [[1, 1, 1]]), [[1, 2, 3]])
    S = tf.scaling(2.0, center=[1, 1, 1])
    np.testing.assert_array_equal(tf.apply(S, [[1, 1, 1], [2, 1, 0]]), [[1, 1, 1], [3, 1, -1]])


@pytest.mark.parametrize(
    "kwargs, expected",
    [
        ({"xy": 2.0}, [1 + 2 * 2, 2, 3]),
        ({"xz": 2.0}, [1 + 2 * 3, 2, 3]),
        ({"yx": 2.0}, [1, 2 + 2 * 1, 3]),
        ({"yz": 2.0}, [1, 2 + 2 * 3, 3]),
        ({"zx": 2.0}, [1, 2, 3 + 2 * 1]),
        ({"zy": 2.0}, [1, 2, 3 + 2 * 2]),
    ],
)
def test_shear_offsets_first_coordinate_by_second(kwargs, expected):
    np.testing.assert_array_equal(tf.apply(tf.shear(**kwargs), [[1, 2, 3]]), [expected])


def test_reflection_plane_properties():
    normal, point = np.array([1.0, 2.0, 2.0]), np.array([0.5, -1.0, 3.0])
    R = tf.reflection(normal, point)
    n = normal / np.linalg.norm(normal)
    on_plane = point + np.cross(n, [0.0, 0.0, 1.0])
    np.testing.assert_allclose(tf.apply(R, [on_plane]), [on_plane], atol=1e-14)
    off = point + 1.5 * n
    np.testing.assert_allclose(tf.apply(R, [off]), [point - 1.5 * n], atol=1e-14)
    np.testing.assert_allclose(R @ R, np.eye(4), atol=1e-14)
    assert np.linalg.det(R[:3, :3]) == pytest.approx(-1.0)
    # the simple case: mirror in the xy-plane negates z
    np.testing.assert_array_equal(tf.apply(tf.reflection([0, 0, 5]), [[1, 2, 3]]), [[1, 2, -3]])


# ---------------------------------------------------------------------------
# scipy Rotation as reference
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("axis, func", [("x", tf.rotation_x), ("y", tf.rotation_y), ("z", tf.rotation_z)])
@pytest.mark.parametrize("angle", [-2.5, -0.3, 0.0, 0.7, math.pi / 3, 3.0, 7.0])
def test_axis_rotations_match_scipy(axis, func, angle):
    expected = Rotation.from_euler(axis, angle).as_matrix()
    M = func(angle)
    np.testing.assert_allclose(M[:3, :3], expected, atol=1e-14)
    np.testing.assert_array_equal(M[3], [0, 0, 0, 1])
    np.testing.assert_array_equal(M[:3, 3], [0, 0, 0])
    # the general Rodrigues form agrees with the specialised one
    unit = {"x": [1, 0, 0], "y": [0, 1, 0], "z": [0, 0, 1]}[axis]
    np.testing.assert_allclose(tf.rotation(unit, angle), M, atol=1e-14)


def test_axis_angle_matches_scipy_rotvec():
    rng = np.random.default_rng(RNG_SEED)
    axes = random_unit_vectors(25)
    angles = rng.uniform(-2 * math.pi, 2 * math.pi, size=25)
    scales = rng.uniform(0.1, 10.0, size=25)  # axis length must not matter
    pts = rng.normal(size=(7, 3))
    for axis, angle, scale in zip(axes, angles, scales):
        ref = Rotation.from_rotvec(axis * angle)
        M = tf.rotation(axis * scale, angle)
        np.testing.assert_allclose(M[:3, :3], ref.as_matrix(), atol=1e-13)
        np.testing.assert_allclose(tf.apply(M, pts), ref.apply(pts), atol=1e-13)


def test_rotation_about_center_matches_scipy():
    rng = np.random.default_rng(RNG_SEED + 1)
    axis, center = rng.normal(size=3), rng.normal(size=3) * 5
    angle = 1.234
    M = tf.rotation(axis, angle, center=center)
    ref = Rotation.from_rotvec(axis / np.linalg.norm(axis) * angle)
    pts = rng.normal(size=(10, 3))
    np.testing.assert_allclose(tf.apply(M, pts), ref.apply(pts - center) + center, atol=1e-12)
    # every point on the axis line is fixed
    on_axis = center + np.outer([-2.0, 0.0, 3.0], axis)
    np.testing.assert_allclose(tf.apply(M, on_axis), on_axis, atol=1e-12)
    assert tf.is_rigid(M)


# ---------------------------------------------------------------------------
# composition, inverse, row form
# ---------------------------------------------------------------------------


def test_compose_applies_last_matrix_first():
    T, R = tf.translation([1, 0, 0]), tf.rotation_z(math.pi / 2)
    p = [[1.0, 0.0, 0.0]]
    # rotate first, then translate: (1,0,0) -> (0,1,0) -> (1,1,0)
    np.testing.assert_allclose(tf.apply(tf.compose(T, R), p), [[1, 1, 0]], atol=1e-15)
    # translate first, then rotate: (1,0,0) -> (2,0,0) -> (0,2,0)
    np.testing.assert_allclose(tf.apply(tf.compose(R, T), p), [[0, 2, 0]], atol=1e-15)
    S = tf.scaling([1, 2, 3])
    np.testing.assert_allclose(tf.compose(T, R, S), T @ R @ S)
    np.testing.assert_allclose(tf.apply(tf.compose(T, R, S), p), tf.apply(T, tf.apply(R, tf.apply(S, p))))


def test_compose_edge_cases():
    np.testing.assert_array_equal(tf.compose(), np.eye(4))
    R = tf.rotation_x(0.3)
    np.testing.assert_array_equal(tf.compose(R), R)
    assert tf.compose(R.tolist()).dtype == np.float64
    with pytest.raises(ValueError, match=r"matrices\[1\].*\(4, 4\).*\(3, 3\)"):
        tf.compose(R, np.eye(3))


@pytest.mark.parametrize(
    "M",
    [
        tf.compose(tf.translation([1, 2, 3]), tf.rotation([1, 1, 0], 0.8)),  # rigid
        tf.compose(tf.reflection([0, 1, 1], [1, 0, 0]), tf.rotation_y(2.0)),  # mirrored rigid
        tf.compose(tf.shear(xy=0.5, zx=-1.0), tf.scaling([2, 0.5, 3], center=[1, 1, 1])),  # affine
        tf.compose(tf.perspective(1.0, 1.5, 0.1, 100), tf.look_at([1, 2, 3], [0, 0, 0], [0, 1, 0])),
        tf.orthographic(-2, 3, -1, 4, 0.5, 20),
        tf.viewport(640, 480),
    ],
)
def test_inverse_round_trip(M):
    inv = tf.inverse(M)
    np.testing.assert_allclose(inv @ M, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(M @ inv, np.eye(4), atol=1e-9)
    np.testing.assert_allclose(inv, np.linalg.inv(M), rtol=1e-10, atol=1e-12)
    pts = np.random.default_rng(RNG_SEED).normal(size=(5, 3)) + [0, 0, -5]
    np.testing.assert_allclose(tf.apply(inv, tf.apply(M, pts)), pts, atol=1e-9)


def test_inverse_rigid_fast_path_is_transpose():
    M = tf.compose(tf.translation([4, -1, 2]), tf.rotation([0.2, -1, 0.4], 2.2))
    inv = tf.inverse(M)
    np.testing.assert_array_equal(inv[:3, :3], M[:3, :3].T)
    np.testing.assert_allclose(inv[:3, 3], -M[:3, :3].T @ M[:3, 3])


def test_inverse_singular_raises():
    with pytest.raises(ValueError, match="singular"):
        tf.inverse(tf.scaling([1, 0, 1]))
    with pytest.raises(ValueError, match="singular"):
        tf.inverse(np.zeros((4, 4)))


def test_is_rigid_and_is_affine():
    R = tf.compose(tf.translation([1, 2, 3]), tf.rotation([1, 2, 3], 0.4))
    assert tf.is_rigid(R) and tf.is_affine(R)
    assert tf.is_rigid(tf.look_at([3, 3, 3], [0, 0, 0], [0, 0, 1]))
    assert not tf.is_rigid(tf.reflection([1, 0, 0]))  # det = -1
    assert not tf.is_rigid(tf.scaling(1.01))
    assert not tf.is_rigid(tf.shear(xy=0.1))
    assert tf.is_affine(tf.shear(xy=0.1)) and tf.is_affine(tf.orthographic(-1, 1, -1, 1, 1, 2))
    assert not tf.is_affine(tf.perspective(1.0, 1.0, 1.0, 10.0))
    near_rigid = R.copy()
    near_rigid[0, 0] += 1e-6
    assert not tf.is_rigid(near_rigid)
    assert tf.is_rigid(near_rigid, tol=1e-5)


def test_row_form_equivalence():
    M = tf.compose(tf.translation([1, -2, 0.5]), tf.rotation([1, 2, 3], 0.7), tf.scaling([2, 1, 0.5]))
    P = hom(np.random.default_rng(RNG_SEED).normal(size=(6, 3)))
    T = tf.to_row_form(M)
    np.testing.assert_allclose(P @ T, (M @ P.T).T)
    np.testing.assert_array_equal(T, M.T)
    np.testing.assert_array_equal(tf.from_row_form(T), M)
    # composition order reverses in row form: P·T_C·T_B·T_A == compose(A, B, C)
    A, B, C = tf.translation([1, 0, 0]), tf.rotation_z(0.5), tf.scaling(3)
    row = P @ tf.to_row_form(C) @ tf.to_row_form(B) @ tf.to_row_form(A)
    np.testing.assert_allclose(row, (tf.compose(A, B, C) @ P.T).T)
    np.testing.assert_allclose(row[:, :3], tf.apply(tf.compose(A, B, C), P[:, :3]))
    # returns a copy, not a view
    T[0, 0] = 99
    assert M[0, 0] != 99


def test_module_docstring_example():
    result = doctest.testmod(tf, verbose=False)
    assert result.attempted >= 3
    assert result.failed == 0


# ---------------------------------------------------------------------------
# camera / projection against GL definitions
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "eye, target, up",
    [
        ([0, 0, 5], [0, 0, 0], [0, 1, 0]),
        ([1, 2, 3], [-1, 0.5, 2], [0, 1, 0]),
        ([10, -4, 2], [0, 0, 0], [0, 0, 1]),
        ([0, 3, 0.001], [0, 0, 0], [0, 1, 0]),  # nearly (but not) degenerate
    ],
)
def test_look_at_matches_glu(eye, target, up):
    V = tf.look_at(eye, target, up)
    np.testing.assert_allclose(V, glu_look_at(eye, target, up), atol=1e-12)
    np.testing.assert_allclose(tf.apply(V, [eye]), [[0, 0, 0]], atol=1e-12)
    d = np.linalg.norm(np.subtract(target, eye))
    np.testing.assert_allclose(tf.apply(V, [target]), [[0, 0, -d]], atol=1e-12)
    assert tf.is_rigid(V)


def test_look_at_up_maps_into_upper_half():
    V = tf.look_at([0, 0, 5], [0, 0, 0], [0, 1, 0])
    np.testing.assert_allclose(V, tf.translation([0, 0, -5]), atol=1e-15)
    V = tf.look_at([5, 0, 0], [0, 0, 0], [0, 0, 1])
    # facing -x with +z up, the right-hand side (camera +x) is world +y
    np.testing.assert_allclose(tf.apply(V, [[0, 0, 1], [0, 1, 0]]), [[0, 1, -5], [1, 0, -5]], atol=1e-14)


@pytest.mark.parametrize("fovy_deg, aspect, near, far", [(60, 16 / 9, 0.1, 100), (90, 1, 1, 2), (30, 0.5, 3, 1000)])
def test_perspective_matches_glu(fovy_deg, aspect, near, far):
    P = tf.perspective(math.radians(fovy_deg), aspect, near, far)
    np.testing.assert_allclose(P, glu_perspective(fovy_deg, aspect, near, far), rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("bounds", [(-1, 1, -1, 1, 1, 10), (-0.3, 0.7, -0.2, 0.4, 0.5, 50), (1, 3, 2, 5, 2, 3)])
def test_frustum_and_ortho_match_gl(bounds):
    np.testing.assert_allclose(tf.frustum(*bounds), gl_frustum(*bounds), rtol=1e-14)
    np.testing.assert_allclose(tf.orthographic(*bounds), gl_ortho(*bounds), rtol=1e-14)


def test_ortho_allows_negative_near():
    np.testing.assert_allclose(tf.orthographic(-1, 1, -1, 1, -5, 5), gl_ortho(-1, 1, -1, 1, -5, 5))


def test_perspective_divide_near_far_planes():
    near, far = 0.5, 40.0
    P = tf.perspective(math.radians(70), 1.3, near, far)
    rng = np.random.default_rng(RNG_SEED)
    xy = rng.uniform(-0.2, 0.2, size=(5, 2))
    on_near = np.c_[xy * near, np.full(5, -near)]
    on_far = np.c_[xy * far, np.full(5, -far)]
    np.testing.assert_allclose(tf.project(on_near, P)[:, 2], -1.0, atol=1e-12)
    np.testing.assert_allclose(tf.project(on_far, P)[:, 2], 1.0, atol=1e-12)
    # apply() divides too, because the last row is not [0, 0, 0, 1]
    np.testing.assert_allclose(tf.apply(P, on_far), tf.project(on_far, P))
    # depth is monotonic between the planes
    z = tf.project([[0, 0, -d] for d in np.linspace(near, far, 9)], P)[:, 2]
    assert np.all(np.diff(z) > 0)


def test_frustum_corners_map_to_ndc_cube():
    l, r, b, t, n, f = -0.4, 0.6, -0.3, 0.2, 1.0, 8.0
    Fm = tf.frustum(l, r, b, t, n, f)
    near_corners = [[l, b, -n], [r, t, -n]]
    far_corners = [[l * f / n, b * f / n, -f], [r * f / n, t * f / n, -f]]
    np.testing.assert_allclose(tf.project(near_corners, Fm), [[-1, -1, -1], [1, 1, -1]], atol=1e-12)
    np.testing.assert_allclose(tf.project(far_corners, Fm), [[-1, -1, 1], [1, 1, 1]], atol=1e-12)
    O = tf.orthographic(l, r, b, t, n, f)
    np.testing.assert_allclose(tf.apply(O, [[l, b, -n], [r, t, -f]]), [[-1, -1, -1], [1, 1, 1]], atol=1e-12)


def test_viewport_maps_ndc_to_pixels_y_down():
    w, h = 640, 480
    V = tf.viewport(w, h)
    ndc = [[-1, 1, -1], [1, -1, 1], [0, 0, 0]]
    np.testing.assert_allclose(tf.apply(V, ndc), [[0, 0, 0], [w, h, 1], [w / 2, h / 2, 0.5]])
    # the NDC position of the centre of pixel (i, j) lands on (i + 0.5, j + 0.5)
    i, j = 17, 300
    ndc_center = [[-1 + (2 * i + 1) / w, 1 - (2 * j + 1) / h, 0]]
    np.testing.assert_allclose(tf.apply(V, ndc_center)[0, :2], [i + 0.5, j + 0.5])
    np.testing.assert_array_equal(np.floor(tf.apply(V, ndc_center)[0, :2]), [i, j])


def test_full_camera_pipeline():
    eye, target = np.array([3.0, 2.0, 6.0]), np.array([0.0, 0.5, 0.0])
    view = tf.look_at(eye, target, [0, 1, 0])
    proj = tf.perspective(math.radians(50), 800 / 600, 0.1, 100)
    M = tf.compose(tf.viewport(800, 600), proj, view)
    pix = tf.project([target], M)
    np.testing.assert_allclose(pix[0, :2], [400, 300], atol=1e-9)
    # a point above the target in camera-up direction lands above centre (smaller row)
    above = target + view[1, :3] * 0.5
    assert tf.project([above], M)[0, 1] < 300


def test_project_w_zero_raises():
    P = tf.perspective(1.0, 1.0, 1.0, 10.0)
    with pytest.raises(ValueError, match=r"points\[1\].*w = 0"):
        tf.project([[0, 0, -2], [1, 1, 0]], P)


# ---------------------------------------------------------------------------
# apply / normals / meshes
# ---------------------------------------------------------------------------


def test_apply_dtype_shape_and_no_mutation():
    pts = np.array([[1, 2, 3], [4, 5, 6]], dtype=np.int32)
    out = tf.apply(tf.scaling(0.5), pts)
    assert out.dtype == np.float64 and out.shape == (2, 3)
    np.testing.assert_array_equal(out, pts / 2)
    np.testing.assert_array_equal(pts, [[1, 2, 3], [4, 5, 6]])
    f32 = pts.astype(np.float32)
    assert tf.apply(np.eye(4), f32).dtype == np.float64
    empty = tf.apply(tf.rotation_x(1.0), np.zeros((0, 3)))
    assert empty.shape == (0, 3) and empty.dtype == np.float64
    src = np.array([[1.0, 2.0, 3.0]])
    tf.apply(tf.translation([1, 1, 1]), src)
    np.testing.assert_array_equal(src, [[1.0, 2.0, 3.0]])


def test_normals_stay_perpendicular_under_nonuniform_scale():
    rng = np.random.default_rng(RNG_SEED)
    M = tf.compose(
        tf.translation([5, -3, 2]), tf.rotation([1, 1, 1], 0.6), tf.scaling([3.0, 0.2, 1.5]), tf.shear(xy=0.4)
    )
    normals = random_unit_vectors(50, seed=RNG_SEED + 3)
    # two tangents per normal, perpendicular to it
    t1 = np.cross(normals, rng.normal(size=(50, 3)))
    t2 = np.cross(normals, t1)
    new_n = tf.apply_to_normals(M, normals)
    A = M[:3, :3]
    for tangent in (t1, t2):
        new_t = tangent @ A.T  # tangents are differences of points: no translation
        np.testing.assert_allclose(np.einsum("ij,ij->i", new_n, new_t), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(new_n, axis=1), 1.0)
    # naive transformation would NOT stay perpendicular (sanity check of the test)
    naive = normals @ A.T
    assert np.max(np.abs(np.einsum("ij,ij->i", naive, t1 @ A.T))) > 1e-3


def test_normals_known_values_and_translation_ignored():
    # plane x + y = 0 squashed in x: normal (1,1,0) -> (2,1,0)/|.| under scale(0.5, 1, 1)
    out = tf.apply_to_normals(tf.compose(tf.translation([9, 9, 9]), tf.scaling([0.5, 1, 1])), [[1, 1, 0]])
    np.testing.assert_allclose(out, [np.array([2, 1, 0]) / math.sqrt(5)])
    R = tf.rotation_z(math.pi / 2)
    np.testing.assert_allclose(tf.apply_to_normals(R, [[3, 0, 0]]), [[0, 1, 0]], atol=1e-15)


def test_normals_errors():
    with pytest.raises(ValueError, match=r"normals\[1\] is a zero vector"):
        tf.apply_to_normals(np.eye(4), [[0, 0, 1], [0, 0, 0]])
    with pytest.raises(ValueError, match="affine"):
        tf.apply_to_normals(tf.perspective(1, 1, 1, 2), [[0, 0, 1]])
    with pytest.raises(ValueError, match="singular"):
        tf.apply_to_normals(tf.scaling([1, 1, 0]), [[0, 0, 1]])
    with pytest.raises(ValueError, match=r"normals must have shape \(n, 3\), got shape \(3,\)"):
        tf.apply_to_normals(np.eye(4), [0, 0, 1])


class DuckMesh:
    """Minimal mesh: a vertices array, faces, and a deep copy()."""

    def __init__(self, vertices, faces):
        self.vertices = np.array(vertices)
        self.faces = np.array(faces)

    def copy(self):
        return DuckMesh(self.vertices.copy(), self.faces.copy())


class ShallowMesh(DuckMesh):
    def copy(self):
        new = ShallowMesh.__new__(ShallowMesh)
        new.vertices, new.faces = self.vertices, self.faces
        return new


def test_apply_to_mesh_duck_typed():
    verts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float32)
    mesh = DuckMesh(verts, [[0, 1, 2]])
    M = tf.compose(tf.translation([1, 2, 3]), tf.rotation_z(math.pi / 2))
    new = tf.apply_to_mesh(M, mesh)
    assert isinstance(new, DuckMesh) and new is not mesh
    np.testing.assert_allclose(new.vertices, tf.apply(M, verts), atol=1e-6)
    assert new.vertices.dtype == np.float32  # written in place into the copy
    np.testing.assert_array_equal(mesh.vertices, verts)  # input untouched
    np.testing.assert_array_equal(new.faces, mesh.faces)


def test_apply_to_mesh_rejects_bad_inputs():
    with pytest.raises(TypeError, match="vertices"):
        tf.apply_to_mesh(np.eye(4), object())
    with pytest.raises(ValueError, match="share memory"):
        tf.apply_to_mesh(np.eye(4), ShallowMesh([[0, 0, 0]], [[0, 0, 0]]))
    with pytest.raises(ValueError, match=r"mesh.vertices must have shape \(n, 3\), got shape \(2, 2\)"):
        tf.apply_to_mesh(np.eye(4), DuckMesh([[0, 0], [1, 1]], []))


# ---------------------------------------------------------------------------
# validation and error messages
# ---------------------------------------------------------------------------


def test_shape_errors_name_expected_and_actual():
    with pytest.raises(ValueError, match=r"M must have shape \(4, 4\), got shape \(3, 4\)"):
        tf.apply(np.eye(4)[:3], [[0, 0, 0]])
    with pytest.raises(ValueError, match=r"points must have shape \(n, 3\), got shape \(4, 2\)"):
        tf.apply(np.eye(4), np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"points must have shape \(n, 3\), got shape \(3,\)"):
        tf.apply(np.eye(4), [1, 2, 3])
    with pytest.raises(ValueError, match=r"t must have shape \(3,\), got shape \(2,\)"):
        tf.translation([1, 2])
    with pytest.raises(ValueError, match=r"axis must have shape \(3,\), got shape \(4,\)"):
        tf.rotation([1, 0, 0, 0], 1.0)
    with pytest.raises(ValueError, match=r"s must be a scalar or have shape \(3,\), got shape \(2,\)"):
        tf.scaling([1, 2])
    with pytest.raises(ValueError, match=r"center must have shape \(3,\), got shape \(2,\)"):
        tf.scaling(2, center=[0, 0])
    with pytest.raises(ValueError, match=r"T must have shape \(4, 4\), got shape \(16,\)"):
        tf.from_row_form(np.zeros(16))


def test_non_finite_errors_name_index():
    M = np.eye(4)
    M[1, 2] = np.nan
    with pytest.raises(ValueError, match=r"M contains a non-finite value nan at index \(1, 2\)"):
        tf.inverse(M)
    pts = np.zeros((5, 3))
    pts[3, 1] = np.inf
    with pytest.raises(ValueError, match=r"points contains a non-finite value inf at index \(3, 1\)"):
        tf.apply(np.eye(4), pts)
    with pytest.raises(ValueError, match=r"t contains a non-finite value -inf at index 2"):
        tf.translation([0, 0, -np.inf])
    with pytest.raises(ValueError, match="angle must be finite"):
        tf.rotation_z(float("nan"))
    with pytest.raises(ValueError, match="xz must be finite"):
        tf.shear(xz=float("inf"))


def test_degenerate_geometry_errors():
    with pytest.raises(ValueError, match="axis must be a non-zero vector"):
        tf.rotation([0, 0, 0], 1.0)
    with pytest.raises(ValueError, match="normal must be a non-zero vector"):
        tf.reflection([0, 0, 0])
    with pytest.raises(ValueError, match="up is parallel to the view direction"):
        tf.look_at([0, 5, 0], [0, 0, 0], [0, 1, 0])
    with pytest.raises(ValueError, match="up is parallel to the view direction"):
        tf.look_at([0, 0, 0], [0, -2, 0], [0, 3, 0])
    with pytest.raises(ValueError, match="eye and target coincide"):
        tf.look_at([1, 1, 1], [1, 1, 1], [0, 1, 0])
    with pytest.raises(ValueError, match="up must be a non-zero vector"):
        tf.look_at([0, 0, 1], [0, 0, 0], [0, 0, 0])


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: tf.perspective(0.0, 1.0, 0.1, 10), "fov_y must be in"),
        (lambda: tf.perspective(math.pi, 1.0, 0.1, 10), "fov_y must be in"),
        (lambda: tf.perspective(1.0, 0.0, 0.1, 10), "aspect must be positive"),
        (lambda: tf.perspective(1.0, 1.0, 0.0, 10), "0 < near < far"),
        (lambda: tf.perspective(1.0, 1.0, 5.0, 1.0), "0 < near < far"),
        (lambda: tf.frustum(1, 1, -1, 1, 1, 2), "must differ"),
        (lambda: tf.frustum(-1, 1, -1, 1, -1, 2), "0 < near < far"),
        (lambda: tf.orthographic(-1, 1, -1, 1, 2, 2), "must each differ"),
        (lambda: tf.viewport(0, 480), "must be positive"),
        (lambda: tf.rotation_x("a lot"), "angle must be a real number"),
    ],
)
def test_projection_parameter_errors(call, message):
    with pytest.raises(ValueError, match=message):
        call()


# ---------------------------------------------------------------------------
# property test: inverse and compose
# ---------------------------------------------------------------------------

finite = st.floats(-3.0, 3.0, allow_nan=False, allow_infinity=False)
vec3 = st.tuples(finite, finite, finite)
axes = vec3.filter(lambda v: math.hypot(*v) > 0.1)
factors = st.tuples(*[st.floats(0.25, 4.0) | st.floats(-4.0, -0.25)] * 3)

elementary = st.one_of(
    st.builds(tf.translation, vec3),
    st.builds(tf.rotation, axes, st.floats(-7.0, 7.0), st.none() | vec3),
    st.builds(tf.scaling, factors, st.none() | vec3),
    st.builds(lambda a, b: tf.shear(xy=a, zx=b), st.floats(-1.5, 1.5), st.floats(-1.5, 1.5)),
    st.builds(tf.reflection, axes, vec3),
)


@settings(max_examples=50, deadline=None)
@given(st.lists(elementary, min_size=1, max_size=4), st.lists(elementary, min_size=1, max_size=3))
def test_property_inverse_of_composition(first, second):
    A, B = tf.compose(*first), tf.compose(*second)
    AB = tf.compose(A, B)
    inv_AB = tf.inverse(AB)
    scale = max(1.0, float(np.abs(AB).max()) * float(np.abs(inv_AB).max()))
    np.testing.assert_allclose(inv_AB @ AB, np.eye(4), atol=1e-11 * scale)
    np.testing.assert_allclose(inv_AB, tf.compose(tf.inverse(B), tf.inverse(A)), atol=1e-11 * scale)
    # inverse of a composition of elementaries == reversed composition of inverses
    np.testing.assert_allclose(tf.inverse(A), tf.compose(*[tf.inverse(m) for m in reversed(first)]), atol=1e-11 * scale)
    assert tf.is_affine(inv_AB)
    assert tf.is_rigid(AB) == tf.is_rigid(inv_AB)


# ---------------------------------------------------------------------------
# trimesh.transformations as a second reference (skipped when absent)
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def ttf():
    return pytest.importorskip("trimesh.transformations")


def test_trimesh_rotation_translation_scale(ttf):
    rng = np.random.default_rng(RNG_SEED + 2)
    for axis, angle, point in zip(rng.normal(size=(10, 3)), rng.uniform(-6, 6, 10), rng.normal(size=(10, 3))):
        np.testing.assert_allclose(tf.rotation(axis, angle, point), ttf.rotation_matrix(angle, axis, point), atol=1e-12)
        np.testing.assert_allclose(tf.rotation(axis, angle), ttf.rotation_matrix(angle, axis), atol=1e-12)
    t = [1.5, -2.0, 0.25]
    np.testing.assert_allclose(tf.translation(t), ttf.translation_matrix(t))
    np.testing.assert_allclose(tf.scaling(1.7), ttf.scale_matrix(1.7))
    np.testing.assert_allclose(tf.scaling(-0.6, center=[1, 2, 3]), ttf.scale_matrix(-0.6, [1, 2, 3]), atol=1e-14)
    # trimesh's directional scale (factor along one direction) == per-axis scale along x
    np.testing.assert_allclose(tf.scaling([2.5, 1, 1]), ttf.scale_matrix(2.5, None, [1, 0, 0]), atol=1e-14)


def test_trimesh_shear_reflection(ttf):
    angle = 0.4
    # trimesh: shift along `direction` proportional to the distance from the plane with `normal`
    np.testing.assert_allclose(
        tf.shear(xz=math.tan(angle)), ttf.shear_matrix(angle, [1, 0, 0], [0, 0, 0], [0, 0, 1]), atol=1e-14
    )
    np.testing.assert_allclose(
        tf.shear(zy=math.tan(angle)), ttf.shear_matrix(angle, [0, 0, 1], [0, 0, 0], [0, 1, 0]), atol=1e-14
    )
    normal, point = [1.0, -2.0, 0.5], [0.3, 0.1, -4.0]
    np.testing.assert_allclose(tf.reflection(normal, point), ttf.reflection_matrix(point, normal), atol=1e-13)


def test_trimesh_compose_inverse(ttf):
    A, B, C = tf.rotation_x(0.3), tf.translation([1, 2, 3]), tf.scaling([1, 2, 3])
    np.testing.assert_allclose(tf.compose(A, B, C), ttf.concatenate_matrices(A, B, C))
    for M in (tf.compose(A, B, C), tf.compose(tf.perspective(1, 1, 1, 9), A)):
        np.testing.assert_allclose(tf.inverse(M), ttf.inverse_matrix(M), atol=1e-12)
    assert tf.is_rigid(ttf.rotation_matrix(1.1, [1, 2, 3], [4, 5, 6]))
    assert not tf.is_rigid(ttf.reflection_matrix([0, 0, 0], [1, 2, 3]))


def test_trimesh_clip_matrix_after_z_flip(ttf):
    # trimesh's clip_matrix looks down +z; OpenGL looks down -z.  Mirroring z
    # gives the same NDC for every point.
    bounds = (-0.4, 0.6, -0.3, 0.2, 1.0, 8.0)
    flip = tf.scaling([1, 1, -1])
    pts = np.random.default_rng(RNG_SEED).uniform([-1, -1, -8], [1, 1, -1], size=(20, 3))
    np.testing.assert_allclose(tf.orthographic(*bounds), ttf.clip_matrix(*bounds, perspective=False) @ flip, atol=1e-14)
    np.testing.assert_allclose(
        tf.project(pts, tf.frustum(*bounds)),
        tf.project(pts, ttf.clip_matrix(*bounds, perspective=True) @ flip),
        atol=1e-12,
    )


def test_trimesh_mesh_apply(ttf):
    trimesh = pytest.importorskip("trimesh")
    mesh = trimesh.creation.box()
    M = tf.compose(tf.translation([1, 2, 3]), tf.rotation([1, 1, 0], 0.7), tf.scaling([1, 2, 3]))
    new = tf.apply_to_mesh(M, mesh)
    assert isinstance(new, trimesh.Trimesh)
    np.testing.assert_allclose(new.vertices, mesh.copy().apply_transform(M).vertices, atol=1e-12)
    np.testing.assert_allclose(new.bounds, mesh.copy().apply_transform(M).bounds, atol=1e-12)
    np.testing.assert_allclose(mesh.vertices, trimesh.creation.box().vertices)
