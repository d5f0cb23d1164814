"""Benchmark cases of shapekit.raster against scikit-image's draw and morphology modules:
1M short Bresenham lines into a 1024^2 image (quick: 20k; scikit-image draws one line per
Python call, so its time is measured on 20k lines and scaled), polygon fill of a 200-vertex
star into 2048^2 (quick: 256^2), midpoint circles and a filled disc, and a 4096^2 flood fill (quick: 512^2),
4- and 8-connected, span-based and breadth-first."""

from __future__ import annotations

import numpy as np

import shapekit
from run import best_time, optional
from shapekit import raster


def run(suite, quick: bool) -> None:
    skimage_draw = optional("skimage.draw") and __import__("skimage.draw", fromlist=["draw"])
    skimage_morph = optional("skimage.morphology") and __import__("skimage.morphology", fromlist=["morphology"])
    rng = np.random.default_rng(0)
    n_lines = 20_000 if quick else 1_000_000
    size = 1024
    start = rng.integers(0, size, (n_lines, 2))
    segments = np.hstack([start, np.clip(start + rng.integers(-12, 13, (n_lines, 2)), 0, size - 1)])
    image = np.zeros((size, size), np.uint8)

    sample = segments[:20_000]

    def skimage_lines():
        for x0, y0, x1, y1 in sample.tolist():
            rr, cc = skimage_draw.line(y0, x0, y1, x1)
            image[rr, cc] = 255
        return None

    scale = n_lines / len(sample)
    with shapekit.checked(False):
        suite.case(f"{n_lines} short lines (<= 12 px), {size}^2", lambda: raster.lines(image, segments, 255), {})
        if skimage_draw:
            t = best_time(skimage_lines, 1) * scale
            ours = suite.rows[-1]["shapekit_s"]
            suite.rows[-1]["peers"]["scikit-image draw.line (loop, scaled)"] = {"seconds": t, "ratio": t / ours}
            print(f"{'':<40} scikit-image draw.line in a Python loop: {t * 1e3:.0f} ms scaled = x{t / ours:.1f}")

        side = 256 if quick else 2048
        angles = np.linspace(0, 2 * np.pi, 200, endpoint=False)
        radius = np.where(np.arange(200) % 2 == 0, 0.48, 0.2) * side
        star = np.stack([side / 2 + radius * np.cos(angles), side / 2 + radius * np.sin(angles)], 1)
        canvas = np.zeros((side, side), np.uint8)
        suite.case(
            f"polygon fill, 200-vertex star, {side}^2",
            lambda: raster.polygon(canvas, star, 1),
            {
                "scikit-image draw.polygon": skimage_draw
                and (lambda: canvas.__setitem__(skimage_draw.polygon(star[:, 1], star[:, 0], canvas.shape), 1))
            },
        )
        # One Python call per circle on both sides: this measures the call overhead as much as the drawing.
        suite.case(
            f"101 midpoint circles r = 0..100, {side}^2, one call each",
            lambda: [raster.circle(canvas, (side // 2, side // 2), r, 1) for r in range(101)] and None,
            {
                "scikit-image draw.circle_perimeter": skimage_draw
                and (
                    lambda: (
                        [
                            canvas.__setitem__(
                                skimage_draw.circle_perimeter(side // 2, side // 2, r, shape=canvas.shape), 1
                            )
                            for r in range(101)
                        ]
                        and None
                    )
                )
            },
        )
        big_side = 512 if quick else 4096
        big = np.zeros((big_side, big_side), np.uint8)
        r = big_side // 2 - 48
        suite.case(
            f"filled midpoint disc r = {r}, {big_side}^2",
            lambda: raster.circle(big, (big_side // 2, big_side // 2), r, 1, filled=True),
            {
                "scikit-image draw.disk": skimage_draw
                and (lambda: big.__setitem__(skimage_draw.disk((big_side // 2, big_side // 2), r, shape=big.shape), 1))
            },
        )

        n = 512 if quick else 4096
        empty = np.zeros((n, n), np.uint8)

        def fill_empty():
            empty[:] = 0
            raster.flood_fill(empty, (n // 2, n // 2), 1)

        suite.case(
            f"flood fill {n}^2 empty image (one {n * n // 1000}k-pixel region), span",
            fill_empty,
            {
                "scikit-image morphology.flood_fill": skimage_morph
                and (lambda: skimage_morph.flood_fill(empty * 0, (n // 2, n // 2), 1, connectivity=1))
            },
        )
        base = (rng.random((n, n)) < 0.3).astype(np.uint8)  # 30% walls: one big 4-connected region
        seed = tuple(int(v) for v in np.argwhere(base == 0)[0][::-1])
        for connectivity in (4, 8):
            work = base.copy()

            def ours(method="span"):
                work[:] = base
                raster.flood_fill(work, seed, 2, connectivity=connectivity, method=method)

            def theirs():
                skimage_morph.flood_fill(base, (seed[1], seed[0]), 2, connectivity=1 if connectivity == 4 else 2)

            suite.case(
                f"flood fill {n}^2, {connectivity}-connected, span",
                ours,
                {"scikit-image morphology.flood_fill": skimage_morph and theirs},
            )
            suite.case(f"flood fill {n}^2, {connectivity}-connected, queue", lambda: ours("queue"), {})
