"""Frame-by-frame output: a timeline at a frame rate, frames rendered and written as PNGs or a GIF.

Exported through :mod:`shapekit.animate`.
"""

from __future__ import annotations

import io
import math
import os
from pathlib import Path
from typing import Any, Callable, Iterable, List, Sequence, Union

import numpy as np

from ._files import write_bytes
from .mesh import Mesh, concatenate
from .rendering import render_mesh, save_png

__all__ = ["Timeline", "save_frames", "save_gif", "has_gif_writer", "save_video", "has_video_writer"]


class Timeline:
    """The frames of a ``duration`` (seconds) shown at ``fps`` frames per second (24, film's
    rate, by default) from ``start``: frame k is at start + k / fps, the last at or before
    start + duration, so there are floor(duration fps) + 1 frames."""

    def __init__(self, duration: float, fps: float = 24.0, start: float = 0.0) -> None:
        duration, fps, start = float(duration), float(fps), float(start)
        if not (math.isfinite(duration) and duration >= 0):
            raise ValueError(f"duration must be finite and >= 0, got {duration!r}")
        if not (math.isfinite(fps) and fps > 0):
            raise ValueError(f"fps must be positive, got {fps!r}")
        self.duration, self.fps, self.start = duration, fps, start
        self.n_frames = math.floor(duration * fps + 1e-9) + 1

    @property
    def frame_time(self) -> float:
        return 1.0 / self.fps

    @property
    def times(self) -> np.ndarray:
        """(n_frames,) frame times in seconds."""
        return self.start + np.arange(self.n_frames) / self.fps

    def frame_at(self, t: Any) -> np.ndarray:
        """Index of the frame shown at time(s) ``t`` (the latest frame at or before t), clamped."""
        k = np.floor((np.asarray(t, dtype=float) - self.start) * self.fps + 1e-9)
        frame: np.ndarray = np.clip(k, 0, self.n_frames - 1).astype(np.intp)
        return frame

    def __len__(self) -> int:
        return self.n_frames

    def render(self, scene: Callable[[float], Any], camera: Any, **render_options: Any) -> List[np.ndarray]:
        """One image per frame: ``scene(t)`` gives what to draw at time t (a Mesh, a sequence of
        Meshes drawn together, or anything :func:`shapekit.render_mesh` takes), ``camera`` is a
        :class:`shapekit.Camera` or a callable t -> Camera. Returns (H, W, 3) uint8 images."""
        images: List[Any] = []  # RenderResults where render_options ask for buffers
        for t in self.times:
            what = scene(float(t))
            if isinstance(what, (list, tuple)) and what and all(isinstance(m, Mesh) for m in what):
                what = concatenate(list(what))
            cam = camera(float(t)) if callable(camera) else camera
            images.append(render_mesh(what, cam, **render_options))
        return images


def _uint8(image: Any) -> np.ndarray:
    a = np.asarray(image)
    if a.dtype != np.uint8:
        a = np.clip(np.rint(np.asarray(a, dtype=float) * 255.0), 0, 255).astype(np.uint8)
    if a.ndim not in (2, 3):
        raise ValueError(f"a frame must be (H, W) or (H, W, 3|4), got shape {a.shape}")
    return a


def save_frames(images: Iterable[Any], directory: Union[str, Path], *, prefix: str = "frame") -> List[Path]:
    """Write each image as ``directory/prefix_0000.png``, ...; returns the paths."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for i, image in enumerate(images):
        path = out / f"{prefix}_{i:04d}.png"
        save_png(path, _uint8(image))
        paths.append(path)
    return paths


def _importable(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is not None


def has_gif_writer() -> bool:
    """Whether :func:`save_gif` can write (Pillow is installed)."""
    return _importable("PIL")


def save_gif(images: Sequence[Any], path: Union[str, Path], fps: float = 24.0, *, loop: int = 0) -> Path:
    """Write the images as an animated GIF at ``fps`` frames per second (GIF stores delays in
    hundredths of a second, so the rate is rounded to that), repeating ``loop`` times (0:
    forever). Needs Pillow (``pip install pillow``); without it raises ImportError saying so."""
    try:
        from PIL import Image
    except ImportError:
        raise ImportError("save_gif needs Pillow (pip install pillow); save_frames writes PNGs without it") from None
    frames = [Image.fromarray(_uint8(im)) for im in images]
    if not frames:
        raise ValueError("save_gif needs at least one image")
    if not float(fps) > 0:
        raise ValueError(f"fps must be positive, got {fps!r}")
    buffer = io.BytesIO()
    delay = max(1, round(100.0 / float(fps))) * 10  # milliseconds, in GIF's 10 ms units
    frames[0].save(buffer, format="GIF", save_all=True, append_images=frames[1:], duration=delay, loop=int(loop))
    write_bytes(path, buffer.getvalue())
    return Path(path)


def has_video_writer() -> bool:
    """Whether :func:`save_video` can write (imageio-ffmpeg is installed)."""
    return _importable("imageio_ffmpeg")


def save_video(images: Sequence[Any], path: Union[str, Path], fps: float = 24.0, *, quality: int = 8) -> Path:
    """Write the images as an H.264 MP4 video at ``fps`` frames per second (``quality`` 0..10,
    imageio-ffmpeg's scale). The video needs even sizes, so odd images get one white row or
    column. Needs imageio-ffmpeg (``pip install imageio-ffmpeg``, which brings its own ffmpeg);
    without it raises ImportError saying so. The file is replaced only once it is complete."""
    try:
        import imageio_ffmpeg
    except ImportError:
        raise ImportError(
            "save_video needs imageio-ffmpeg (pip install imageio-ffmpeg); save_frames writes PNGs "
            "and save_gif a GIF without it"
        ) from None
    frames = [_uint8(im) for im in images]
    if not frames:
        raise ValueError("save_video needs at least one image")
    if not float(fps) > 0:
        raise ValueError(f"fps must be positive, got {fps!r}")
    frames = [np.repeat(f[..., None], 3, axis=2) if f.ndim == 2 else f[..., :3] for f in frames]
    h, w = frames[0].shape[:2]
    for i, f in enumerate(frames):
        if f.shape[:2] != (h, w):
            raise ValueError(
                f"frame {i} is {f.shape[1]}x{f.shape[0]}, frame 0 {w}x{h}: a video's frames share one size"
            )
    even_h, even_w = h + h % 2, w + w % 2
    path = Path(path)
    partial = path.with_name(f".{path.name}.partial{os.getpid()}{path.suffix or '.mp4'}")
    writer = imageio_ffmpeg.write_frames(
        str(partial),
        (even_w, even_h),
        fps=float(fps),
        quality=int(quality),
        codec="libx264",
        pix_fmt_out="yuv420p",
        macro_block_size=1,
    )
    try:
        writer.send(None)
        for f in frames:
            padded = np.full((even_h, even_w, 3), 255, np.uint8)
            padded[:h, :w] = f
            writer.send(np.ascontiguousarray(padded))
        writer.close()
        os.replace(partial, path)
    finally:
        if partial.exists():
            partial.unlink()
    return path
