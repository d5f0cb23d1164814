"""Animation: keyframe splines against their closed forms, quaternions against scipy, morphing
against analytic shapes."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

import shapekit
from shapekit import animate
from shapekit.primitives import icosphere

RNG = np.random.default_rng(7)

# The Catmull-Rom basis matrix (uniform parameter, tension 1/2), P(u) = [1 u u^2 u^3] M [p0 p1 p2 p3]^T.
CATMULL_ROM = 0.5 * np.array([[0, 2, 0, 0], [-1, 0, 1, 0], [2, -5, 4, -1], [-1, 3, -3, 1]], dtype=float)


def wxyz(scipy_rotation):
    x, y, z, w = np.moveaxis(scipy_rotation.as_quat(), -1, 0)
    return np.stack([w, x, y, z], axis=-1)


@pytest.mark.parametrize("interpolation", ["linear", "catmull-rom", "kochanek-bartels"])
@pytest.mark.parametrize("easing", sorted(animate.EASINGS))
def test_keyframes_pass_through_every_key(interpolation, easing):
    times = np.cumsum(RNG.uniform(0.2, 2.0, 7))
    values = RNG.normal(size=(7, 3))
    keys = animate.Keyframes(
        times, values, interpolation, tension=0.3 if interpolation == "kochanek-bartels" else 0, easing=easing
    )
    np.testing.assert_allclose(keys(times), values, atol=1e-12)


def test_linear_keyframes_interpolate_on_the_chords():
    keys = animate.Keyframes([0.0, 1.0, 3.0], [[0.0], [2.0], [6.0]], "linear")
    np.testing.assert_allclose(keys([0.5, 2.0, 2.5]), [[1.0], [4.0], [5.0]])
    # clamped outside the keys
    np.testing.assert_allclose(keys([-1.0, 9.0]), [[0.0], [6.0]])
    np.testing.assert_allclose(keys.velocity([0.5, 2.0]), [[2.0], [2.0]])


def test_catmull_rom_equals_the_basis_matrix_form_on_uniform_keys():
    values = RNG.normal(size=(6, 2))
    keys = animate.Keyframes(np.arange(6.0), values, "catmull-rom")
    u = np.linspace(0, 1, 11)
    U = np.stack([np.ones_like(u), u, u * u, u**3], axis=1)
    for i in range(1, 4):  # interior segments, where all four neighbours exist
        expected = U @ CATMULL_ROM @ values[i - 1 : i + 3]
        np.testing.assert_allclose(keys(i + u), expected, atol=1e-12)


def test_kochanek_bartels_at_zero_parameters_is_catmull_rom_and_full_tension_has_flat_keys():
    times, values = np.array([0.0, 1.0, 2.5, 3.0, 5.0]), RNG.normal(size=(5, 3))
    t = np.linspace(0, 5, 101)
    cr = animate.Keyframes(times, values, "catmull-rom")
    kb = animate.Keyframes(times, values, "kochanek-bartels")
    np.testing.assert_allclose(kb(t), cr(t), atol=1e-14)
    flat = animate.Keyframes(times, values, "kochanek-bartels", tension=1.0)
    np.testing.assert_allclose(flat.velocity(times), 0.0, atol=1e-12)


def test_uneven_key_spacing_keeps_the_speed_continuous_across_keys():
    times = np.array([0.0, 0.5, 3.0, 3.5])
    keys = animate.Keyframes(times, RNG.normal(size=(4, 3)), "catmull-rom")
    eps = 1e-7
    for k in (1, 2):
        np.testing.assert_allclose(keys.velocity(times[k] - eps), keys.velocity(times[k] + eps), atol=1e-5)


def test_continuity_and_bias_change_the_tangents_as_defined():
    p = np.array([[0.0], [1.0], [3.0]])
    kb = animate.Keyframes([0.0, 1.0, 2.0], p, "kochanek-bartels", bias=1.0)
    # bias +1: the tangent at key 1 is the whole incoming chord p1 - p0
    np.testing.assert_allclose(kb.velocity(1.0 + 1e-9), [1.0], atol=1e-6)
    kb = animate.Keyframes([0.0, 1.0, 2.0], p, "kochanek-bartels", bias=-1.0)
    np.testing.assert_allclose(kb.velocity(1.0 + 1e-9), [2.0], atol=1e-6)
    # continuity -1: incoming tangent = previous chord, outgoing = next chord: a corner at key 1
    kb = animate.Keyframes([0.0, 1.0, 2.0], p, "kochanek-bartels", continuity=-1.0)
    np.testing.assert_allclose(kb.velocity(1.0 - 1e-9), [1.0], atol=1e-6)
    np.testing.assert_allclose(kb.velocity(1.0 + 1e-9), [2.0], atol=1e-6)


def test_easing_starts_and_stops_with_zero_speed():
    keys = animate.Keyframes([0.0, 1.0], [[0.0], [1.0]], "linear", easing="ease-in-out")
    np.testing.assert_allclose(keys.velocity([0.0, 1.0]), [[0.0], [0.0]], atol=1e-12)
    np.testing.assert_allclose(keys(0.5), [0.5])
    for name, f in animate.EASINGS.items():
        u = np.linspace(0, 1, 9)
        assert f(np.array(0.0)) == 0 and np.isclose(f(np.array(1.0)), 1), name
        assert np.all(np.diff(f(u)) >= 0), name


def test_keyframes_take_values_of_any_shape():
    vertices = RNG.normal(size=(3, 50, 3))  # three keyed vertex arrays
    keys = animate.Keyframes([0.0, 1.0, 2.0], vertices, "catmull-rom")
    out = keys(np.array([[0.0, 0.5], [1.0, 2.0]]))
    assert out.shape == (2, 2, 50, 3)
    np.testing.assert_allclose(out[1, 0], vertices[1])


@pytest.mark.parametrize(
    "times, values, message",
    [
        ([0.0, 0.0], [[1.0], [2.0]], "increase strictly"),
        ([0.0, 1.0], [[1.0]], "2 key times for 1"),
        ([0.0, np.nan], [[1.0], [2.0]], "non-finite"),
        ([0.0, 1.0], [[1.0], [np.inf]], "non-finite"),
    ],
)
def test_bad_keys_are_refused(times, values, message):
    with pytest.raises(ValueError, match=message):
        animate.Keyframes(times, values)


def test_slerp_matches_scipy_and_stays_unit():
    r = Rotation.random(2, random_state=3)
    u = np.linspace(0, 1, 33)
    ours = animate.slerp(wxyz(r[0]), wxyz(r[1]), u)
    theirs = wxyz(Slerp([0, 1], r)(u))
    ours *= np.sign(np.sum(ours * theirs, axis=1))[:, None]
    np.testing.assert_allclose(ours, theirs, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(ours, axis=1), 1.0, atol=1e-15)


def test_slerp_turns_at_constant_angular_speed_along_the_short_arc():
    q0 = animate.quaternion_from_axis_angle([0, 0, 1], 0.0)
    q1 = -animate.quaternion_from_axis_angle([0, 0, 1], 2.0)  # the same rotation, other sign
    u = np.linspace(0, 1, 9)
    q = animate.slerp(q0, q1, u)
    angle = 2 * np.arccos(np.clip(np.abs(q[:, 0]), -1, 1))
    np.testing.assert_allclose(angle, 2.0 * u, atol=1e-12)
    # nearly equal quaternions fall back to normalised lerp without NaN
    q = animate.slerp(q0, animate.quaternion_from_axis_angle([0, 0, 1], 1e-12), u)
    assert np.all(np.isfinite(q))


def test_quaternion_matrix_round_trip_against_scipy():
    r = Rotation.random(200, random_state=5)
    q = animate.quaternion_from_matrix(r.as_matrix())
    assert np.all(q[:, 0] >= 0)
    expected = wxyz(r)
    expected *= np.sign(expected[:, :1])
    np.testing.assert_allclose(q, expected, atol=1e-12)
    np.testing.assert_allclose(animate.quaternion_to_matrix(q), r.as_matrix(), atol=1e-12)
    # 180-degree turns, where the trace-based formula alone would divide by zero
    half_turns = Rotation.from_rotvec(np.pi * np.eye(3)).as_matrix()
    np.testing.assert_allclose(
        animate.quaternion_to_matrix(animate.quaternion_from_matrix(half_turns)), half_turns, atol=1e-12
    )
    with pytest.raises(ValueError, match="not a rotation"):
        animate.quaternion_from_matrix(np.diag([1.0, 1.0, -1.0]))


def test_quaternion_product_composes_rotations_like_scipy():
    a, b = Rotation.random(2, random_state=11)
    np.testing.assert_allclose(
        animate.quaternion_to_matrix(animate.quaternion_multiply(wxyz(a), wxyz(b))), (a * b).as_matrix(), atol=1e-12
    )


@pytest.mark.parametrize("interpolation", ["slerp", "squad"])
def test_rotation_keyframes_pass_through_keys_and_stay_unit(interpolation):
    r = Rotation.random(5, random_state=2)
    times = np.array([0.0, 1.0, 1.5, 3.0, 4.0])
    keys = animate.RotationKeyframes(times, r.as_matrix(), interpolation)
    np.testing.assert_allclose(keys.matrices(times), r.as_matrix(), atol=1e-12)
    q = keys(np.linspace(0, 4, 201))
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)


def test_squad_is_smooth_across_keys_where_slerp_has_a_kink():
    r = Rotation.from_rotvec([[0, 0, 0], [0, 0, 1.0], [1.0, 0, 1.0], [1.0, 1.0, 1.0]])
    times = np.arange(4.0)
    eps = 1e-5

    def angular_velocity_jump(keys, t):
        before = Rotation.from_quat(np.roll(keys([t - 2 * eps, t - eps]), -1, axis=1))
        after = Rotation.from_quat(np.roll(keys([t + eps, t + 2 * eps]), -1, axis=1))
        w_before = (before[1] * before[0].inv()).as_rotvec() / eps
        w_after = (after[1] * after[0].inv()).as_rotvec() / eps
        return np.linalg.norm(w_after - w_before)

    slerp_keys = animate.RotationKeyframes(times, r.as_matrix(), "slerp")
    squad_keys = animate.RotationKeyframes(times, r.as_matrix(), "squad")
    assert angular_velocity_jump(slerp_keys, 1.0) > 0.3
    assert angular_velocity_jump(squad_keys, 1.0) < 1e-3


def test_transform_keyframes_hit_the_key_matrices():
    r = Rotation.random(3, random_state=9)
    translations = RNG.normal(size=(3, 3))
    scales = np.array([1.0, 2.0, 0.5])
    keys = animate.TransformKeyframes([0.0, 1.0, 2.0], translations, r.as_matrix(), scales)
    m = keys([0.0, 1.0, 2.0])
    for k in range(3):
        expected = np.eye(4)
        expected[:3, :3] = r[k].as_matrix() * scales[k]
        expected[:3, 3] = translations[k]
        np.testing.assert_allclose(m[k], expected, atol=1e-12)
    mid = keys(0.5)
    assert mid.shape == (4, 4) and np.allclose(mid[3], [0, 0, 0, 1])


def test_bad_rotations_are_refused():
    with pytest.raises(ValueError, match="is zero"):
        animate.RotationKeyframes([0.0, 1.0], [[1, 0, 0, 0], [0, 0, 0, 0]])
    with pytest.raises(ValueError, match="positive"):
        animate.TransformKeyframes([0.0, 1.0], np.zeros((2, 3)), scales=[1.0, 0.0])


def test_morph_of_same_connectivity_moves_vertices_on_lines():
    a = icosphere(2)
    b = shapekit.Mesh(a.vertices * 2.0 + 1.0, (a.face_offsets, a.face_indices))
    mid = animate.morph(a, b, 0.25)
    np.testing.assert_allclose(mid.vertices, 0.75 * a.vertices + 0.25 * b.vertices)
    frames = animate.morph_sequence(a, b, 5)
    np.testing.assert_allclose(frames[0].vertices, a.vertices)
    np.testing.assert_allclose(frames[-1].vertices, b.vertices)
    with pytest.raises(ValueError, match="same connectivity"):
        animate.morph(a, icosphere(1), 0.5)


def test_level_set_morph_between_concentric_spheres_has_the_blended_radius():
    # d = (1 - t)(|x| - 1) + t(|x| - 2) = |x| - (1 + t): the in-between is the sphere of radius 1 + t.
    small, large = icosphere(4), icosphere(4)
    large = shapekit.Mesh(large.vertices * 2.0, (large.face_offsets, large.face_indices))
    frames = animate.morph_level_set(small, large, [0.0, 0.5, 1.0], resolution=48)
    voxel = 4.0 * 1.02 / 48
    for t, mesh in zip([0.0, 0.5, 1.0], frames):
        topo = mesh.topology()
        assert topo.is_closed and topo.genus == 0
        radius = np.linalg.norm(mesh.vertices, axis=1)
        # the polyhedral icosphere lies slightly inside the unit sphere: allow its sag and a voxel
        assert abs(radius.mean() - (1 + t)) < voxel, (t, radius.mean())
        # outward wound: the signed volume is the ball's, positive
        assert topo.signed_volume == pytest.approx(4 / 3 * np.pi * (1 + t) ** 3, rel=0.06)


def test_level_set_morph_goes_from_a_cube_to_a_sphere():
    cube = shapekit.Mesh(
        np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float),
        [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]],
    )
    sphere = icosphere(4)
    start, end = animate.morph_level_set(cube, sphere, [0.0, 1.0], resolution=40)
    volume = lambda m: shapekit.rays.RayScene([m]).signed_distance(np.zeros((1, 3)))  # noqa: E731
    assert volume(start)[0] < 0 and volume(end)[0] < 0
    assert np.abs(start.vertices).max() == pytest.approx(1.0, abs=0.06)
    assert np.linalg.norm(end.vertices, axis=1).max() == pytest.approx(1.0, abs=0.06)
    with pytest.raises(ValueError, match="closed"):
        animate.morph_level_set(shapekit.Mesh(cube.vertices, [[0, 1, 3, 2]]), sphere, 0.5)


def test_frames_are_written_as_images_and_meshes(tmp_path):
    a = icosphere(1)
    b = shapekit.Mesh(a.vertices * 1.5, (a.face_offsets, a.face_indices))
    frames = animate.morph_sequence(a, b, 3)
    camera = shapekit.Camera(position=(0, 0, 5), target=(0, 0, 0), width=32, height=24)
    images = animate.render_frames(frames, camera, tmp_path / "png")
    assert [p.name for p in images] == ["frame_0000.png", "frame_0001.png", "frame_0002.png"]
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in images)
    meshes = animate.save_mesh_sequence(frames, tmp_path / "ply")
    for path, frame in zip(meshes, frames):
        np.testing.assert_allclose(shapekit.load(path).vertices, frame.vertices, atol=1e-6)
