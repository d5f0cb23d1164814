"""Frame-by-frame output: a timeline at a frame rate, frames rendered and written."""

import numpy as np
import pytest

import shapekit
from shapekit import animate, primitives


def test_timeline_frames_at_the_rate():
    t = animate.Timeline(2.0, fps=24)
    assert len(t) == 49 and t.times[-1] == pytest.approx(2.0)
    np.testing.assert_array_equal(t.frame_at([0.0, 1 / 24 - 1e-6, 1 / 24, 5.0]), [0, 0, 1, 48])
    assert animate.Timeline(1.0, fps=30, start=0.5).times[0] == 0.5
    with pytest.raises(ValueError, match="fps"):
        animate.Timeline(1.0, fps=0)


def test_timeline_renders_a_falling_ball_to_pngs_and_a_gif(tmp_path):
    ball = primitives.icosphere(2, 0.3)
    drop = animate.ParticleSystem([[0.0, 0.0, 1.0]], gravity=animate.STANDARD_GRAVITY)
    timeline = animate.Timeline(0.4, fps=10)
    heights = []

    def scene(t):
        drop.step(1e-3, round(t * 1000) - round(drop.time * 1000))
        heights.append(drop.positions[0, 2])
        return ball.transformed(shapekit.transform.translation(drop.positions[0]))

    camera = shapekit.Camera(position=[0, -5, 0.5], target=[0, 0, 0.5], up=[0, 0, 1], width=48, height=48)
    images = timeline.render(scene, camera)
    assert len(images) == 5 and images[0].shape == (48, 48, 3)
    np.testing.assert_allclose(heights, 1 - 0.5 * 9.80665 * timeline.times**2, atol=0.01)
    rows_with_ball = [np.flatnonzero((im < 250).any(axis=(1, 2))) for im in images]
    assert rows_with_ball[-1].mean() > rows_with_ball[0].mean() + 5  # it falls down the picture
    paths = animate.save_frames(images, tmp_path / "frames")
    assert [p.name for p in paths][:2] == ["frame_0000.png", "frame_0001.png"]
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    if animate.has_gif_writer():
        from PIL import Image

        gif = animate.save_gif(images, tmp_path / "drop.gif", fps=10)
        with Image.open(gif) as im:
            assert im.n_frames == 5 and im.info["duration"] == 100


def test_video_has_the_frames_and_the_rate(tmp_path):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    frames = [np.full((31, 40, 3), 20 * k, np.uint8) for k in range(12)]  # odd height: padded
    path = animate.save_video(frames, tmp_path / "grey.mp4", fps=12)
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = reader.__next__()
    assert meta["fps"] == pytest.approx(12) and tuple(meta["size"]) == (40, 32)
    got = [np.frombuffer(f, np.uint8).reshape(32, 40, 3) for f in reader]
    assert len(got) == 12
    np.testing.assert_allclose([g[:31].mean() for g in got], [20 * k for k in range(12)], atol=3)
    assert not list(tmp_path.glob(".*partial*"))
    with pytest.raises(ValueError, match="share one size"):
        animate.save_video([frames[0], frames[1][:10]], tmp_path / "bad.mp4")
