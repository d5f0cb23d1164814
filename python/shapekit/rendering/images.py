"""Image files: PNG bytes (Pillow, or a small zlib writer without it), :func:`save_png` and
:func:`save_image` (PNG, JPEG, WebP)."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path
from typing import Any, Union

import numpy as np

from .._files import write_bytes


def _as_uint8_image(image: Any, what: str) -> np.ndarray:
    img = np.asarray(image)
    if img.dtype != np.uint8:
        img = np.floor(np.clip(img.astype(np.float64), 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    if img.ndim == 2:
        img = img[:, :, None]
    if img.ndim != 3 or img.shape[2] not in (1, 3, 4) or img.shape[0] == 0 or img.shape[1] == 0:
        raise ValueError(f"{what} needs an (H, W), (H, W, 3) or (H, W, 4) image, got shape {img.shape}")
    return np.ascontiguousarray(img)


def png_bytes(image: Any) -> bytes:
    """PNG file contents of an (H, W), (H, W, 3) or (H, W, 4) image (uint8, or float in [0, 1]).

    Encoded by Pillow when it is installed, else by a small writer on zlib (one IDAT chunk,
    filter 0); both give the same pixels."""
    img = _as_uint8_image(image, "png_bytes")
    try:
        from PIL import Image
    except ImportError:
        return _png_bytes_zlib(img)
    import io

    buffer = io.BytesIO()
    Image.fromarray(img[:, :, 0] if img.shape[2] == 1 else img).save(buffer, format="PNG", optimize=True)
    return buffer.getvalue()


def _png_bytes_zlib(img: np.ndarray) -> bytes:
    h, w, c = img.shape
    color_type = {1: 0, 3: 2, 4: 6}[c]
    raw = np.concatenate([np.zeros((h, 1), np.uint8), img.reshape(h, w * c)], axis=1)

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, color_type, 0, 0, 0))
    return png + chunk(b"IDAT", zlib.compress(raw.tobytes(), 9)) + chunk(b"IEND", b"")


def save_png(path: Union[str, Path], image: Any) -> None:
    """Write an (H, W), (H, W, 3) or (H, W, 4) image as PNG (see :func:`png_bytes`).

    uint8 images are written as they are; float images are read as [0, 1] and rounded. An
    existing file is replaced only once the new one is complete (a failed write raises OSError
    and leaves it as it was)."""
    write_bytes(path, png_bytes(image))


def save_image(path: Union[str, Path], image: Any, quality: int = 92) -> None:
    """Write an image in the format its file name gives: ``.png`` (as :func:`save_png`),
    ``.jpg`` / ``.jpeg`` (JPEG at ``quality``) or ``.webp``, through Pillow (PNG needs none).
    The file is replaced only once the new one is complete; an unknown extension raises
    ValueError, a format that needs Pillow without it ImportError."""
    formats = {".png": "PNG", ".jpg": "JPEG", ".jpeg": "JPEG", ".webp": "WEBP"}
    suffix = Path(path).suffix.lower()
    if suffix not in formats:
        raise ValueError(f"save_image: {path}: unknown image format {suffix!r}; use one of {', '.join(formats)}")
    if suffix == ".png":
        save_png(path, image)
        return
    try:
        from PIL import Image
    except ImportError:
        raise ImportError(
            f"save_image: writing {formats[suffix]} needs Pillow (pip install pillow); PNG works without it"
        ) from None
    import io

    img = _as_uint8_image(image, "save_image")
    img = img[:, :, 0] if img.shape[2] == 1 else img[:, :, :3] if formats[suffix] == "JPEG" else img
    buffer = io.BytesIO()
    Image.fromarray(img).save(buffer, format=formats[suffix], quality=int(quality))
    write_bytes(path, buffer.getvalue())
