"""shapekit.raster: lines, conics, polygon fill and region fills vs the plain reference and scikit-image."""

import time

import numpy as np
import pytest

import shapekit
from shapekit import raster
from shapekit.reference import raster as ref


def as_set(pixels):
    return {tuple(p) for p in np.asarray(pixels).tolist()}


# ------------------------------------------------------------------------------------- lines
def test_bresenham_equals_reference_in_every_octant():
    rng = np.random.default_rng(7)
    octants = set()
    for _ in range(1500):
        x0, y0, x1, y1 = (int(v) for v in rng.integers(-40, 40, 4))
        dx, dy = x1 - x0, y1 - y0
        octants.add((dx >= 0, dy >= 0, abs(dx) >= abs(dy)))
        got = raster.line_pixels((x0, y0), (x1, y1))
        np.testing.assert_array_equal(got, ref.bresenham(x0, y0, x1, y1))
        assert len(got) == max(abs(dx), abs(dy)) + 1
        # Drawn into an image, the line is the reference's visible pixels, in order.
        image = np.zeros((23, 31), np.uint8)
        drawn = raster.line(image, (x0, y0), (x1, y1), 255)
        np.testing.assert_array_equal(drawn, ref.clip(ref.bresenham(x0, y0, x1, y1), image.shape))
        assert image.sum() == 255 * len(as_set(drawn))
    assert len(octants) == 8


def test_bresenham_matches_skimage_except_at_exact_halves():
    draw = pytest.importorskip("skimage.draw")
    rng = np.random.default_rng(3)
    compared = 0
    for _ in range(800):
        x0, y0, x1, y1 = (int(v) for v in rng.integers(0, 60, 4))
        major, minor = max(abs(x1 - x0), abs(y1 - y0)), min(abs(x1 - x0), abs(y1 - y0))
        steps = np.arange(major + 1)
        if major and ((2 * steps * minor) % (2 * major) == major).any():
            continue  # a step lands exactly halfway: the two round it differently
        rr, cc = draw.line(y0, x0, y1, x1)
        assert as_set(raster.line_pixels((x0, y0), (x1, y1))) == as_set(np.stack([cc, rr], 1))
        compared += 1
    assert compared > 300


@pytest.mark.serial  # timed: run alone
def test_huge_line_is_clipped_without_walking_it():
    image = np.zeros((64, 64), np.uint8)
    start = time.perf_counter()
    drawn = raster.line(image, (-100_000_000, -100_000_003), (100_000_000, 99_999_990), 1)
    assert time.perf_counter() - start < 0.05
    # The closed form of the same line on the visible steps.
    x0, y0, x1, y1 = -100_000_000, -100_000_003, 100_000_000, 99_999_990
    dx, dy = x1 - x0, y1 - y0
    i = drawn[:, 0].astype(np.int64) - x0
    np.testing.assert_array_equal(drawn[:, 1], y0 + (2 * i * dy + dx) // (2 * dx))
    assert len(drawn) > 50


def test_lines_break_exact_halves_as_the_text_does():
    """The course text's BresenhamLine listing by hand for (0, 0) -> (4, 1): p = -2, 0, -6,
    -4, so y steps at x = 2 where the line is exactly halfway (p = 0 steps). Its incremental
    line keeps the lower pixel there ("if D1 < D2 the upper, otherwise the lower")."""
    assert raster.line_pixels((0, 0), (4, 1)).tolist() == [[0, 0], [1, 0], [2, 1], [3, 1], [4, 1]]
    assert raster.line_pixels((0, 0), (4, 1), algorithm="dda").tolist() == [[0, 0], [1, 0], [2, 0], [3, 1], [4, 1]]
    # The same by symmetry in the other octants: a step halfway goes away from the endpoint
    # with the smaller major coordinate (Bresenham) or stays on its side (incremental).
    assert raster.line_pixels((0, 0), (1, 2))[1].tolist() == [1, 1]
    assert raster.line_pixels((0, 0), (1, 2), algorithm="dda")[1].tolist() == [0, 1]
    # Drawn from (-4, 1), the left end: Bresenham steps down to y = 0 at x = -2, DDA stays at 1.
    assert raster.line_pixels((0, 0), (-4, 1))[2].tolist() == [-2, 0]
    assert raster.line_pixels((0, 0), (-4, 1), algorithm="dda")[2].tolist() == [-2, 1]


@pytest.mark.parametrize("algorithm", ["bresenham", "dda"])
def test_line_pixels_do_not_depend_on_the_endpoint_order(algorithm):
    rng = np.random.default_rng(17)
    halves = 0
    for _ in range(1500):
        x0, y0, x1, y1 = (int(v) for v in rng.integers(-25, 25, 4))
        forward = raster.line_pixels((x0, y0), (x1, y1), algorithm=algorithm)
        backward = raster.line_pixels((x1, y1), (x0, y0), algorithm=algorithm)
        np.testing.assert_array_equal(forward, backward[::-1])
        assert tuple(forward[0]) == (x0, y0) and tuple(forward[-1]) == (x1, y1)
        reference = ref.bresenham if algorithm == "bresenham" else ref.dda
        np.testing.assert_array_equal(forward, reference(x0, y0, x1, y1))
        major, minor = max(abs(x1 - x0), abs(y1 - y0)), min(abs(x1 - x0), abs(y1 - y0))
        halves += bool(major and ((2 * np.arange(major + 1) * minor) % (2 * major) == major).any())
        # Drawn into an image (clipped, and through the batch loop) the same pixels.
        image = np.zeros((20, 20), np.uint8)
        drawn = raster.line(image, (x1, y1), (x0, y0), 1, algorithm=algorithm)
        assert as_set(drawn) == as_set(ref.clip(forward, image.shape))
    assert halves > 200  # exact halves were exercised


def test_dda_differs_from_bresenham_only_at_exact_halves():
    rng = np.random.default_rng(11)
    for _ in range(500):
        x0, y0, x1, y1 = (int(v) for v in rng.integers(-30, 30, 4))
        b = raster.line_pixels((x0, y0), (x1, y1))
        d = raster.line_pixels((x0, y0), (x1, y1), algorithm="dda")
        assert len(b) == len(d)
        major = max(abs(x1 - x0), abs(y1 - y0))
        minor = min(abs(x1 - x0), abs(y1 - y0))
        differ = np.flatnonzero((b != d).any(axis=1))
        assert all((2 * i * minor) % (2 * major) == major for i in differ)


def test_batch_lines_equal_single_lines():
    rng = np.random.default_rng(5)
    segments = rng.integers(-10, 90, (300, 4))
    one, many = np.zeros((80, 70, 3), np.uint8), np.zeros((80, 70, 3), np.uint8)
    for s in segments:
        raster.line(one, s[:2], s[2:], (1, 2, 3))
    raster.lines(many, segments, (1, 2, 3))
    np.testing.assert_array_equal(one, many)


def test_wu_line_weights():
    image = np.zeros((20, 40), np.float64)
    pixels, weights = raster.aa_line(image, (2, 5), (30, 5), 1.0)  # horizontal: full weight on one row
    assert set(pixels[:, 1].tolist()) == {5} and np.allclose(weights[pixels[:, 0] % 28 != 2], 1.0)
    assert np.allclose(weights[pixels[:, 0] % 28 == 2], 0.5)  # each end pixel is half covered
    image = np.zeros((40, 40), np.float64)
    pixels, weights = raster.aa_line(image, (3.0, 4.25), (33.0, 14.25), 1.0)
    assert (weights >= 0).all() and (weights <= 1).all()
    columns = np.bincount(pixels[:, 0], weights=weights, minlength=40)
    np.testing.assert_allclose(columns[4:33], 1.0)  # two pixels per step sum to 1
    np.testing.assert_allclose(image.sum(axis=0), columns[:40])  # blended onto black with colour 1
    rgb = np.full((40, 40, 3), 200, np.uint8)
    raster.aa_line(rgb, (3.0, 4.25), (33.0, 14.25), (0, 0, 255))
    k = np.argmax(weights)
    assert tuple(rgb[pixels[k, 1], pixels[k, 0]]) == tuple(
        np.round(np.array([200, 200, 200]) * (1 - weights[k]) + np.array([0, 0, 255]) * weights[k]).astype(int)
    )


# ------------------------------------------------------------------------ circles, ellipses
@pytest.mark.parametrize("radius", [0, 1, 2, 3, 7, 10, 31, 64])
def test_midpoint_circle_is_symmetric_and_equals_reference(radius):
    got = raster.circle_pixels((50, 40), radius)
    np.testing.assert_array_equal(got, ref.midpoint_circle(50, 40, radius))
    offsets = as_set(got - [50, 40])
    for x, y in offsets:
        assert {(y, x), (-x, y), (x, -y), (-y, -x)} <= offsets
        assert abs(np.hypot(x, y) - radius) < 0.75


def test_circle_matches_skimage_circle_perimeter():
    draw = pytest.importorskip("skimage.draw")
    for r in range(60):
        rr, cc = draw.circle_perimeter(70, 65, r)
        assert as_set(raster.circle_pixels((65, 70), r)) == as_set(np.stack([cc, rr], 1))


def test_filled_circle_and_ellipse_contain_outline_and_are_row_convex():
    for fill in (
        lambda img: raster.circle(img, (20, 30), 17, 1, filled=True),
        lambda img: raster.ellipse(img, (20, 30), 25, 9, 1, filled=True),
    ):
        image = np.zeros((50, 60), np.uint8)
        spans = fill(image)
        rows = np.flatnonzero(image.any(axis=1))
        for y in rows:
            xs = np.flatnonzero(image[y])
            assert xs[-1] - xs[0] + 1 == len(xs)
        assert image.sum() == sum(x1 - x0 + 1 for _, x0, x1 in spans.tolist())
    image = np.zeros((50, 60), np.uint8)
    raster.circle(image, (20, 30), 17, 1, filled=True)
    outline = np.zeros_like(image)
    raster.circle(outline, (20, 30), 17, 1)
    assert (image >= outline).all()
    assert abs(image.sum() - np.pi * 17**2) < 2 * np.pi * 17


def test_ellipse_equals_reference_and_stays_near_skimage():
    draw = pytest.importorskip("skimage.draw")
    for rx, ry in [(0, 5), (6, 0), (1, 1), (10, 4), (3, 17), (25, 25), (40, 9)]:
        got = raster.ellipse_pixels((50, 45), rx, ry)
        np.testing.assert_array_equal(got, ref.midpoint_ellipse(50, 45, rx, ry))
        if rx and ry:
            rr, cc = draw.ellipse_perimeter(45, 50, ry, rx)
            theirs = np.stack([cc, rr], 1)
            # A different algorithm: every pixel within one pixel of the other's outline.
            gap = np.abs(got[:, None, :] - theirs[None, :, :]).max(axis=2).min(axis=1)
            assert gap.max() <= 1


def test_conics_clip_to_the_image():
    image = np.zeros((30, 30), np.uint8)
    drawn = raster.circle(image, (0, 0), 20, 1)
    np.testing.assert_array_equal(drawn, ref.clip(ref.midpoint_circle(0, 0, 20), image.shape))
    image = np.zeros((30, 30), np.uint8)
    raster.circle(image, (-5, 15), 1_000_000, 1, filled=True)  # a huge disc covering everything
    assert image.all()


# ------------------------------------------------------------------------------- polygons
def star(n_points=5, radius=20.0, center=(25.0, 25.0), step=2):
    angles = np.pi / 2 + 2 * np.pi * step * np.arange(n_points) / n_points
    return np.stack([center[0] + radius * np.cos(angles), center[1] + radius * np.sin(angles)], 1)


@pytest.mark.parametrize("rule", ["even-odd", "non-zero"])
def test_polygon_fill_equals_point_in_polygon_sampling(rule):
    rng = np.random.default_rng(2)
    for _ in range(30):
        rings = [rng.uniform(-8, 48, (rng.integers(3, 12), 2)) for _ in range(rng.integers(1, 4))]
        got = raster.polygon_mask((40, 44), rings, rule=rule)
        np.testing.assert_array_equal(got, ref.polygon_mask((40, 44), rings, rule))
    # Vertices exactly on pixel centres and edges through them.
    square = np.array([[2, 2], [10, 2], [10, 9], [2, 9]], float)
    np.testing.assert_array_equal(
        raster.polygon_mask((12, 12), square, rule=rule), ref.polygon_mask((12, 12), [square], rule)
    )


def test_self_intersecting_star_differs_exactly_in_the_centre():
    pentagram = star()
    even = raster.polygon_mask((50, 50), pentagram, rule="even-odd")
    nonzero = raster.polygon_mask((50, 50), pentagram, rule="non-zero")
    _, winding = ref.winding_numbers((50, 50), [pentagram])
    assert (even <= nonzero).all()
    centre = nonzero & ~even
    np.testing.assert_array_equal(centre, np.abs(winding) == 2)
    assert centre.sum() > 50
    # The centre pentagon: inside every one of the five lines of the star.
    ys, xs = np.nonzero(centre)
    for a, b in zip(pentagram, np.roll(pentagram, -1, axis=0)):
        side = np.sign((b[0] - a[0]) * (ys - a[1]) - (b[1] - a[1]) * (xs - a[0]))
        assert len(set(side.tolist())) == 1


def test_holes_by_orientation_and_rule():
    outer = np.array([[2, 2], [30, 2], [30, 30], [2, 30]], float)
    hole = np.array([[10, 10], [20, 10], [20, 20], [10, 20]], float)
    for rule in ("even-odd", "non-zero"):
        assert not raster.polygon_mask((33, 33), [outer, hole[::-1]], rule=rule)[15, 15]
    assert not raster.polygon_mask((33, 33), [outer, hole], rule="even-odd")[15, 15]
    assert raster.polygon_mask((33, 33), [outer, hole], rule="non-zero")[15, 15]


def test_polygon_matches_skimage_polygon():
    draw = pytest.importorskip("skimage.draw")
    rng = np.random.default_rng(9)
    for _ in range(20):
        pts = rng.uniform(-5, 55, (int(rng.integers(3, 9)), 2))
        rr, cc = draw.polygon(pts[:, 1], pts[:, 0], (50, 50))
        theirs = np.zeros((50, 50), bool)
        theirs[rr, cc] = True
        ours = raster.polygon_mask((50, 50), pts)
        np.testing.assert_array_equal(ours, theirs)  # same sampling of pixel centres


def test_filled_ellipse_differs_from_skimage_only_along_the_outline():
    draw = pytest.importorskip("skimage.draw")
    for rx, ry in [(12, 7), (5, 19), (30, 30), (22, 3)]:
        ours = np.zeros((60, 70), bool)
        raster.ellipse(ours, (35, 30), rx, ry, True, filled=True)
        theirs = np.zeros_like(ours)
        rr, cc = draw.ellipse(30, 35, ry + 0.5, rx + 0.5, shape=ours.shape)  # centres inside the half-grown ellipse
        theirs[rr, cc] = True
        outline = np.zeros_like(ours)
        raster.ellipse(outline, (35, 30), rx, ry, True)
        near = outline.copy()
        near[1:] |= outline[:-1]
        near[:-1] |= outline[1:]
        near[:, 1:] |= outline[:, :-1]
        near[:, :-1] |= outline[:, 1:]
        assert (ours ^ theirs <= near).all()
        assert (ours ^ theirs).sum() < 0.05 * ours.sum()


def test_polygon_paints_multichannel_images():
    image = np.zeros((20, 20, 4), np.float32)
    n = raster.polygon(image, np.array([[1, 1], [15, 1], [15, 12]], float), (0.5, 1, 0, 1))
    mask = raster.polygon_mask((20, 20), np.array([[1, 1], [15, 1], [15, 12]], float))
    assert n == mask.sum() and (image[mask] == [0.5, 1, 0, 1]).all() and (image[~mask] == 0).all()


# ---------------------------------------------------------------------------- region fills
def diagonal_wall(size=40):
    """A wall drawn by Bresenham: 8-connected, so it stops 4-fills but leaks to 8-fills."""
    image = np.zeros((size, size), np.uint8)
    raster.line(image, (0, 3), (size - 1, size - 14), 1)
    raster.line(image, (0, size - 9), (size - 1, 6), 1)
    return image


@pytest.mark.parametrize("method", ["span", "queue"])
def test_flood_fill_four_vs_eight_differ_exactly_at_diagonal_leaks(method):
    wall = diagonal_wall()
    four = raster.fill_region(wall, (0, 0), connectivity=4, method=method)
    eight = raster.fill_region(wall, (0, 0), connectivity=8, method=method)
    np.testing.assert_array_equal(four, ref.flood_region(wall, (0, 0), 4))
    np.testing.assert_array_equal(eight, ref.flood_region(wall, (0, 0), 8))
    assert (four <= eight).all()
    # 8-connectivity reaches every open pixel (all the wall's gaps are diagonal); 4 does not
    # cross the walls: the difference is exactly the open pixels beyond the first wall.
    np.testing.assert_array_equal(eight, wall == 0)
    leaked = eight & ~four
    assert leaked.sum() > 100
    # Each leak point: a diagonal step between two open pixels whose two 4-neighbours in between are wall.
    open_ = wall == 0
    leaks = open_[:-1, :-1] & open_[1:, 1:] & ~open_[:-1, 1:] & ~open_[1:, :-1]
    leaks |= open_[:-1, 1:] & open_[1:, :-1] & ~open_[:-1, :-1] & ~open_[1:, 1:]
    assert leaks.any()
    # Closing every leak (one extra wall pixel per diagonal step) makes 8 agree with 4.
    sealed = wall.copy()
    ys, xs = np.nonzero(leaks)
    sealed[ys, xs + 1] = 1
    sealed[ys + 1, xs + 1] = 1
    np.testing.assert_array_equal(
        raster.fill_region(sealed, (0, 0), connectivity=8, method=method),
        raster.fill_region(sealed, (0, 0), connectivity=4, method=method),
    )


@pytest.mark.parametrize("connectivity", [4, 8])
@pytest.mark.parametrize("method", ["span", "queue"])
def test_flood_fill_equals_reference_and_skimage(connectivity, method):
    rng = np.random.default_rng(connectivity)
    morphology = pytest.importorskip("skimage.morphology")
    for _ in range(10):
        image = (rng.random((50, 60)) < 0.42).astype(np.uint8)
        seed = (int(rng.integers(0, 60)), int(rng.integers(0, 50)))
        painted = image.copy()
        n = raster.flood_fill(painted, seed, 9, connectivity=connectivity, method=method)
        region = ref.flood_region(image, seed, connectivity)
        assert n == region.sum()
        np.testing.assert_array_equal(painted, np.where(region, 9, image))
        theirs = morphology.flood_fill(image, (seed[1], seed[0]), 9, connectivity=1 if connectivity == 4 else 2)
        np.testing.assert_array_equal(painted, theirs)


def test_boundary_fill_stops_at_the_boundary_colour():
    image = np.zeros((40, 40, 3), np.uint8)
    raster.circle(image, (20, 20), 12, (255, 0, 0))
    image[20, 20] = (0, 0, 7)  # a different interior colour is still filled
    n = raster.boundary_fill(image, (20, 20), (0, 255, 0), (255, 0, 0))
    inside = np.zeros((40, 40), np.uint8)
    raster.circle(inside, (20, 20), 12, 1, filled=True)
    outline = np.zeros((40, 40), np.uint8)
    raster.circle(outline, (20, 20), 12, 1)
    expected = (inside == 1) & (outline == 0)
    np.testing.assert_array_equal((image == (0, 255, 0)).all(axis=2), expected)
    assert n == expected.sum()


@pytest.mark.parametrize("method", ["span", "queue"])
def test_4096_square_regions_do_not_overflow(method):
    image = np.zeros((4096, 4096), np.uint8)
    start = time.perf_counter()
    assert raster.flood_fill(image, (2048, 100), 1, connectivity=4, method=method) == 4096 * 4096
    assert image.all()
    # A serpentine corridor: one region 4096 rows long that turns at every wall.
    maze = np.zeros((4096, 4096), np.uint8)
    maze[1::2, :] = 1
    maze[1::4, -1] = 0
    maze[3::4, 0] = 0
    n = raster.flood_fill(maze, (0, 0), 2, connectivity=8, method=method)
    assert n == (maze == 2).sum() == 4096 * 2048 + 2048
    assert time.perf_counter() - start < 20


def test_dtypes_and_channels():
    for dtype in (np.uint8, np.int16, np.uint16, np.int32, np.float32, np.float64, bool):
        image = np.zeros((10, 12, 2), dtype)
        raster.line(image, (0, 0), (11, 9), 1)
        assert image[9, 11].tolist() == [1, 1] and image.sum() == 2 * 12
    gray = np.zeros((10, 12), np.uint16)
    raster.circle(gray, (5, 5), 3, 60000, filled=True)
    assert gray.max() == 60000


def test_bad_input_raises_clear_errors():
    image = np.zeros((10, 10, 3), np.uint8)
    with pytest.raises(ValueError, match="3 channels"):
        raster.line(image, (0, 0), (5, 5), (1, 2))
    with pytest.raises(ValueError, match="does not fit"):
        raster.line(image, (0, 0), (5, 5), 300)
    with pytest.raises(ValueError, match="C-contiguous"):
        raster.line(image[:, ::2], (0, 0), (5, 5), 1)
    frozen = np.zeros((5, 5), np.uint8)
    frozen.flags.writeable = False
    with pytest.raises(ValueError, match="read-only"):
        raster.circle(frozen, (2, 2), 1, 1)
    with pytest.raises(ValueError, match="zero-size"):
        raster.line(np.zeros((0, 5), np.uint8), (0, 0), (1, 1), 1)
    with pytest.raises(ValueError, match="outside"):
        raster.flood_fill(np.zeros((5, 5), np.uint8), (7, 1), 1)
    with pytest.raises(ValueError, match="connectivity"):
        raster.flood_fill(np.zeros((5, 5), np.uint8), (1, 1), 1, connectivity=6)
    with pytest.raises(ValueError, match="rule"):
        raster.polygon_mask((5, 5), [[0, 0], [4, 0], [0, 4]], rule="odd")
    with pytest.raises(ValueError, match="ring 0 point 1"):
        raster.polygon_mask((5, 5), [[0, 0], [np.nan, 0], [0, 4]])
    with pytest.raises(ValueError, match="integer"):
        raster.line(image, (0.5, 0), (5, 5), 1)
    with pytest.raises(ValueError, match="2\\^28"):
        raster.line_pixels((0, 0), (2**40, 1))
    with pytest.raises(ValueError, match="radius"):
        raster.circle_pixels((0, 0), -1)
    with pytest.raises(ValueError, match="algorithm"):
        raster.line_pixels((0, 0), (1, 1), algorithm="wu")


def test_checked_mode_runs_the_reference():
    with shapekit.checked():
        image = np.zeros((30, 30), np.uint8)
        raster.line(image, (-3, 2), (40, 25), 1)
        raster.circle(image, (10, 10), 6, 2, filled=True)
        raster.polygon(image, star(radius=12, center=(15, 15)), 3, rule="non-zero")
        raster.flood_fill(image, (0, 29), 4, connectivity=8)


@pytest.mark.serial  # timed: run alone
def test_wu_line_far_outside_is_clipped_without_changing_visible_weights():
    near = np.zeros((30, 40), np.float64)
    far = np.zeros((30, 40), np.float64)
    slope = 0.3
    raster.aa_line(near, (-5.0, 2.0 - 5 * slope), (45.0, 2.0 + 45 * slope), 1.0)
    start = time.perf_counter()
    raster.aa_line(far, (-1e7, 2.0 - 1e7 * slope), (1e7, 2.0 + 1e7 * slope), 1.0)
    assert time.perf_counter() - start < 0.05
    np.testing.assert_allclose(far, near, atol=1e-6)
    np.testing.assert_allclose(far.sum(axis=0)[:27], 1.0, atol=1e-6)  # the columns the line crosses inside


def test_dda_batch_equals_single_dda_lines():
    rng = np.random.default_rng(8)
    segments = rng.integers(-5, 45, (200, 4))
    one, many = np.zeros((40, 40), np.uint8), np.zeros((40, 40), np.uint8)
    for s in segments:
        raster.line(one, s[:2], s[2:], 1, algorithm="dda")
    raster.lines(many, segments, 1, algorithm="dda")
    np.testing.assert_array_equal(one, many)


def test_wu_and_dda_equal_their_references():
    rng = np.random.default_rng(12)
    for _ in range(200):
        x0, y0, x1, y1 = rng.uniform(-10, 50, 4)
        image = np.zeros((40, 45), np.float64)
        pixels, weights = raster.aa_line(image, (x0, y0), (x1, y1), 1.0)
        expected = {p: w for p, w in ref.wu(x0, y0, x1, y1).items() if 0 <= p[0] < 45 and 0 <= p[1] < 40}
        got = {}
        for p, w in zip(map(tuple, pixels.tolist()), weights.tolist()):
            got[p] = got.get(p, 0.0) + w
        assert set(got) == {p for p, w in expected.items() if w > 0}
        assert all(abs(got[p] - expected[p]) < 1e-9 for p in got)
        a, b, c, d = (int(v) for v in np.round([x0, y0, x1, y1]))
        np.testing.assert_array_equal(raster.line_pixels((a, b), (c, d), algorithm="dda"), ref.dda(a, b, c, d))


def test_aa_line_with_far_endpoints_matches_the_clipped_segment():
    # Endpoints beyond ~1e19 once painted a single column: clipping x0 + t dx cancelled to within
    # thousands of pixels of the image. The far line and its visible part paint the same pixels.
    far = raster.aa_line(np.zeros((20, 40), np.float64), (-1e20, 5.0), (1e20, 15.0), 1.0)
    # Along the visible part the line rises 10 / 2e20 per pixel: y = 10 everywhere in the image.
    near = raster.aa_line(np.zeros((20, 40), np.float64), (-3.0, 10.0), (43.0, 10.0), 1.0)
    got = {tuple(p): w for p, w in zip(far[0].tolist(), far[1].tolist())}
    expected = {tuple(p): w for p, w in zip(near[0].tolist(), near[1].tolist())}
    assert len({x for x, _ in got}) == 40
    assert got.keys() == expected.keys()
    assert all(abs(got[p] - expected[p]) < 1e-9 for p in got)
