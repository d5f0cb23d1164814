"""Performance-based animation: BVH files, forward kinematics, linear blend skinning."""

from pathlib import Path

import numpy as np
import pytest

from shapekit import animate, primitives
from shapekit.reference.animation import forward_kinematics, skin

ARM = Path(__file__).parent / "data" / "mocap_arm.bvh"


def test_read_bvh_hierarchy_and_motion():
    cap = animate.read_bvh(ARM)
    s = cap.skeleton
    assert s.names == ["Hips", "Shoulder", "Elbow", "Elbow_end"]
    assert s.parents.tolist() == [-1, 0, 1, 2]
    assert s.n_channels == 12 and s.channels[3] == []
    assert cap.n_frames == 4 and cap.frame_time == 0.04 and cap.fps == pytest.approx(25.0)
    assert cap.motion[1, :4].tolist() == [1.0, 2.0, 3.0, 90.0]
    np.testing.assert_array_equal(cap.frame([0.0, 0.05, 0.09, 10.0]), [0, 1, 2, 3])


def test_forward_kinematics_worked_poses():
    p = animate.read_bvh(ARM).joint_positions()
    np.testing.assert_allclose(p[0], [[0, 0, 0], [0, 1, 0], [0, 2, 0], [0, 2.5, 0]], atol=1e-12)
    # root moved to (1, 2, 3) and turned 90 degrees about z: the arm points along -x
    np.testing.assert_allclose(p[1], [[1, 2, 3], [0, 2, 3], [-1, 2, 3], [-1.5, 2, 3]], atol=1e-12)
    # the shoulder turns another 90: the forearm points down
    np.testing.assert_allclose(p[2], [[0, 0, 0], [-1, 0, 0], [-1, -1, 0], [-1, -1.5, 0]], atol=1e-12)
    # root about x: the arm points along +z; the elbow's twist about its own bone moves nothing
    np.testing.assert_allclose(p[3], [[0, 0, 0], [0, 0, 1], [0, 0, 2], [0, 0, 2.5]], atol=1e-12)


def test_rotation_channels_apply_in_their_listed_order():
    for order, expected in (("ZX", [0, 0, 1]), ("XZ", [-1, 0, 0])):
        s = animate.Skeleton(["a", "b"], [-1, 0], [[0, 0, 0], [0, 1, 0]], [[c + "rotation" for c in order], []])
        np.testing.assert_allclose(s.joint_positions([90.0, 90.0])[0, 1], expected, atol=1e-12)


def test_forward_kinematics_match_reference_on_random_motion(tmp_path):
    cap = animate.read_bvh(ARM)
    motion = np.random.default_rng(0).uniform(-180, 180, (30, cap.skeleton.n_channels))
    cap = animate.MotionCapture(cap.skeleton, motion, 1 / 30)
    np.testing.assert_allclose(cap.global_transforms(), forward_kinematics(cap.skeleton, motion), atol=1e-12)
    animate.write_bvh(tmp_path / "again.bvh", cap)
    again = animate.read_bvh(tmp_path / "again.bvh")
    assert again.skeleton.names == cap.skeleton.names and again.frame_time == cap.frame_time
    np.testing.assert_array_equal(again.motion, motion)


@pytest.mark.parametrize(
    "text,message",
    [
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0\n}\nMOTION\n", ":4: OFFSET needs 3 numbers"),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 2 Xrotation Wrotation\n}\n", ":5: CHANNELS 2 needs"),
        (
            "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n1\n",
            "Frames: 2 but 1 frame lines",
        ),
        ("ROOT a\n", ":1: a BVH file starts with HIERARCHY"),
    ],
)
def test_bad_bvh_names_file_and_line(tmp_path, text, message):
    path = tmp_path / "bad.bvh"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        animate.read_bvh(path)


def test_skinning_is_rigid_for_one_joint_and_matches_reference():
    mesh = primitives.box()
    turn = np.eye(4)
    turn[:3, :3] = animate.quaternion_to_matrix(animate.quaternion_from_axis_angle([0, 0, 1], 0.7))
    turn[:3, 3] = [1, 2, 3]
    bind = np.tile(np.eye(4), (2, 1, 1))
    pose = np.stack([np.eye(4), turn])
    joints = np.ones((mesh.n_vertices, 1), np.int32)
    moved = animate.skin(mesh, joints, np.ones((mesh.n_vertices, 1)), bind, pose)
    np.testing.assert_allclose(moved.vertices, mesh.vertices @ turn[:3, :3].T + turn[:3, 3], atol=1e-12)
    rng = np.random.default_rng(1)
    j = rng.integers(0, 2, (mesh.n_vertices, 2)).astype(np.int32)
    w = rng.uniform(size=(mesh.n_vertices, 2))
    got = animate.skin(mesh, j, w, bind, pose).vertices
    np.testing.assert_allclose(got, skin(mesh.vertices, j, w, pose), atol=1e-12)


def test_skinned_arm_follows_the_captured_bones():
    cap = animate.read_bvh(ARM)
    s = cap.skeleton
    arm = primitives.cylinder(
        0.1,
        2.5,
        resolution=12,
        transform=np.array([[1, 0, 0, 0], [0, 0, -1, 1.25], [0, 1, 0, 0], [0, 0, 0, 1]], dtype=float),
    )  # along +y from 0 to 2.5
    joints, weights = animate.skinning_weights(arm, s)
    np.testing.assert_allclose(weights.sum(axis=1), 1.0)
    bind = s.global_transforms()[0]
    frames = animate.skin(arm, joints, weights, bind, cap.global_transforms())
    assert len(frames) == 4
    np.testing.assert_allclose(frames[0].vertices, arm.vertices, atol=1e-12)
    # frame 1 is a rigid move of the whole figure: the arm is rigidly moved too
    rigid = cap.global_transforms([1])[0, 0]
    np.testing.assert_allclose(frames[1].vertices, arm.vertices @ rigid[:3, :3].T + rigid[:3, 3], atol=1e-9)
    # frame 2: the tip of the arm (bound to the elbow) ends near the end site, the forearm hangs down
    tip = frames[2].vertices[np.argmax(arm.vertices[:, 1])]
    assert np.linalg.norm(tip[[0, 1]] - [-1.0, -1.5]) < 0.15


def test_skin_rejects_bad_joints():
    mesh = primitives.box()
    with pytest.raises(ValueError, match="weighted to joint 5"):
        animate.skin(
            mesh,
            np.full((mesh.n_vertices, 1), 5),
            np.ones((mesh.n_vertices, 1)),
            np.tile(np.eye(4), (2, 1, 1)),
            np.tile(np.eye(4), (2, 1, 1)),
        )


def test_sampling_between_frames_slerps_the_joints():
    cap = animate.read_bvh(ARM)
    at_frames = cap.sample(np.arange(4) * cap.frame_time)
    np.testing.assert_allclose(at_frames, cap.global_transforms(), atol=1e-12)
    # Between frames 1 and 2 the shoulder turns from 0 to 90 degrees about z: halfway it is at 45,
    # and the root's translation is halfway from (1, 2, 3) to the origin.
    middle = cap.sample(1.5 * cap.frame_time)[0]
    np.testing.assert_allclose(middle[0, :3, 3], [0.5, 1.0, 1.5], atol=1e-12)
    shoulder_local = np.linalg.inv(middle[0]) @ middle[1]
    angle = np.degrees(np.arctan2(shoulder_local[1, 0], shoulder_local[0, 0]))
    assert angle == pytest.approx(45.0, abs=1e-9)
    # A 30 fps timeline over the 25 fps capture: one pose per frame, clamped at the end.
    timeline = animate.Timeline(cap.duration, fps=30)
    assert cap.sample(timeline.times).shape == (len(timeline), 4, 4, 4)
    np.testing.assert_allclose(cap.sample(10.0)[0], cap.global_transforms([3])[0], atol=1e-12)
