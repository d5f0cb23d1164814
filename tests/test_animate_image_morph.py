"""Image morphing: Beier-Neely warps by feature lines, then a cross-dissolve."""

import numpy as np
import pytest

import shapekit
from shapekit import animate
from shapekit.reference.animation import warp_image


def noise(h=40, w=50, c=3, seed=0):
    return np.random.default_rng(seed).uniform(size=(h, w, c)).astype(np.float32)


def test_warp_matches_the_numpy_reference():
    image = noise()
    src = np.array([[[5, 5], [30, 8]], [[10, 30], [40, 35]], [[45, 2], [44, 38]]], float)
    dst = src + np.random.default_rng(1).normal(scale=3, size=src.shape)
    got = animate.warp_image(image, src, dst, a=0.5, b=1.5, p=0.3)
    ref = warp_image(image, dst.reshape(-1, 4), src.reshape(-1, 4), 0.5, 1.5, 0.3)
    np.testing.assert_allclose(got, ref, atol=2e-5)
    with shapekit.checked():
        animate.warp_image(image, src, dst)


def test_same_lines_leave_the_image_unchanged():
    image = noise()
    lines = [[[3, 4], [20, 30]], [[40, 10], [10, 12]]]
    np.testing.assert_allclose(animate.warp_image(image, lines, lines), image, atol=1e-5)


def test_one_shifted_line_translates_the_image():
    image = (noise(c=1)[..., 0] * 255).astype(np.uint8)
    src = [[[10, 10], [30, 15]]]
    dst = [[[13, 12], [33, 17]]]  # moved by x + 3, y + 2
    out = animate.warp_image(image, src, dst)
    assert out.dtype == np.uint8 and out.shape == image.shape
    np.testing.assert_array_equal(out[2:, 3:], image[:-2, :-3])


def test_one_turned_line_rotates_the_image_a_quarter_turn():
    n = 41
    c = (n - 1) / 2
    image = noise(n, n, 2)
    src = [[[c, c], [c + 10, c]]]  # pointing along +x (columns)
    dst = [[[c, c], [c, c + 10]]]  # pointing along +y (rows)
    out = animate.warp_image(image, src, dst)
    np.testing.assert_allclose(out, np.rot90(image, -1), atol=1e-5)


def dot(x, y, size=40):
    yy, xx = np.mgrid[0:size, 0:size]
    return np.exp(-((xx - x) ** 2 + (yy - y) ** 2) / 8.0).astype(np.float32)


def test_morph_ends_on_the_images_and_moves_the_feature_halfway():
    first, second = dot(10, 20), dot(30, 20)
    l1, l2 = [[[5, 20], [15, 20]]], [[[25, 20], [35, 20]]]
    start, middle, end = animate.morph_images(first, second, l1, l2, [0.0, 0.5, 1.0])
    np.testing.assert_allclose(start, first, atol=1e-5)
    np.testing.assert_allclose(end, second, atol=1e-5)
    assert np.unravel_index(np.argmax(middle), middle.shape) == (20, 20)
    np.testing.assert_allclose(middle, dot(20, 20), atol=1e-4)  # warped onto the middle, no ghosting


def test_bad_lines_are_named():
    with pytest.raises(ValueError, match="2 source lines but 1 destination"):
        animate.warp_image(noise(), [[0, 0, 1, 1], [2, 2, 3, 3]], [[0, 0, 1, 1]])
    with pytest.raises(ValueError, match="line 0 has zero length"):
        animate.warp_image(noise(), [[1, 1, 1, 1]], [[0, 0, 1, 1]])
    with pytest.raises(ValueError, match="differ in shape"):
        animate.morph_images(noise(), noise(20), [[0, 0, 1, 1]], [[0, 0, 1, 1]], 0.5)
