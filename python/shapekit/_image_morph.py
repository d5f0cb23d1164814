"""Image morphing: both images warped by feature-line correspondences, then cross-dissolved.

Exported through :mod:`shapekit.animate`.
"""

from __future__ import annotations

from typing import Any, List, Sequence, Tuple, Union, overload

import numpy as np

from . import _checks, _core

__all__ = ["warp_image", "morph_images"]


def _image(image: Any, name: str) -> Tuple[np.ndarray, bool, bool]:
    a = np.asarray(image)
    if a.ndim not in (2, 3):
        raise ValueError(f"{name} must be (H, W) or (H, W, channels), got shape {a.shape}")
    is_uint8 = a.dtype == np.uint8
    f = a.astype(np.float32) / (255.0 if is_uint8 else 1.0)
    return (f[..., None] if a.ndim == 2 else f), a.ndim == 2, is_uint8


def _lines(lines: Any, name: str) -> np.ndarray:
    a = np.asarray(lines, dtype=float)
    if a.ndim == 3 and a.shape[1:] == (2, 2):
        a = a.reshape(-1, 4)
    if a.ndim != 2 or a.shape[1] != 4:
        raise ValueError(f"{name} must have shape (n, 2, 2) or (n, 4): two (x, y) ends per line, got {a.shape}")
    return np.ascontiguousarray(a)


def _restore(out: np.ndarray, gray: bool, is_uint8: bool) -> np.ndarray:
    if gray:
        out = out[..., 0]
    return np.clip(np.rint(out * 255.0), 0, 255).astype(np.uint8) if is_uint8 else out


def warp_image(
    image: Any, source_lines: Any, destination_lines: Any, *, a: float = 1.0, b: float = 2.0, p: float = 0.5
) -> np.ndarray:
    """Warp ``image`` (H, W) or (H, W, C), uint8 or float, so that the features on
    ``source_lines`` move onto ``destination_lines`` ((n, 2, 2) or (n, 4) line ends as (x, y)
    pixel coordinates: x the column, y the row), by Beier and Neely's field warping: each output
    pixel is sampled (bilinearly, clamped at the edges) where the lines, weighted by
    (length^p / (a + distance))^b, carry it back to. Runs in C++ over all pixels, O(H W n)."""
    f, gray, is_uint8 = _image(image, "image")
    src, dst = _lines(source_lines, "source_lines"), _lines(destination_lines, "destination_lines")
    if len(src) != len(dst):
        raise ValueError(f"{len(src)} source lines but {len(dst)} destination lines")
    if len(src) == 0:
        raise ValueError("warp_image needs at least one line pair")
    f = np.ascontiguousarray(f)
    out = _core.animation.warp_image(f, dst, src, float(a), float(b), float(p))
    out = _checks.animate.warp_image(out, f, dst, src, a, b, p)
    return _restore(out, gray, is_uint8)


@overload
def morph_images(
    first: Any, second: Any, first_lines: Any, second_lines: Any, t: float, **weights: Any
) -> np.ndarray: ...


@overload
def morph_images(
    first: Any, second: Any, first_lines: Any, second_lines: Any, t: Sequence[float], **weights: Any
) -> List[np.ndarray]: ...


@overload
def morph_images(
    first: Any, second: Any, first_lines: Any, second_lines: Any, t: np.ndarray, **weights: Any
) -> Union[np.ndarray, List[np.ndarray]]: ...


def morph_images(
    first: Any,
    second: Any,
    first_lines: Any,
    second_lines: Any,
    t: Union[float, Sequence[float], np.ndarray],
    **weights: Any,
) -> Union[np.ndarray, List[np.ndarray]]:
    """The morph between two images of the same size at ``t`` in [0, 1] (a scalar, or a
    sequence for one image each): the feature lines are interpolated, L_t = (1 - t) L_first +
    t L_second, both images are warped so their features lie on L_t (:func:`warp_image`, with
    ``weights`` a, b, p), and the two warps are cross-dissolved, (1 - t) first' + t second'."""
    f1, gray, is_uint8 = _image(first, "first")
    f2, _, _ = _image(second, "second")
    if f1.shape != f2.shape:
        raise ValueError(f"the images differ in shape: {f1.shape} and {f2.shape}")
    l1, l2 = _lines(first_lines, "first_lines"), _lines(second_lines, "second_lines")
    if l1.shape != l2.shape:
        raise ValueError(f"{len(l1)} lines on the first image but {len(l2)} on the second")
    scalar = np.ndim(t) == 0
    frames = []
    for u in np.atleast_1d(np.asarray(t, dtype=float)):
        if not 0.0 <= u <= 1.0:
            raise ValueError(f"t must lie in [0, 1], got {u!r}")
        lines = (1 - u) * l1 + u * l2
        w1 = warp_image(f1, l1, lines, **weights)
        w2 = warp_image(f2, l2, lines, **weights)
        frames.append(_restore((1 - u) * w1 + u * w2, gray, is_uint8))
    return frames[0] if scalar else frames
