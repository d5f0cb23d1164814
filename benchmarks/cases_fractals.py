"""Benchmark cases of shapekit.fractals: box counting of a Koch curve (4^9 segments; quick: 4^6)
as a polyline and as a point set, and diamond-square terrain on a 4097^2 grid (quick: 257^2),
each against the plain-numpy implementation in shapekit.reference.fractals (vectorized, the
same numbers). No fractal library is a peer here: none installs from PyPI with these
algorithms."""

from __future__ import annotations

import numpy as np

import shapekit
from shapekit import fractals
from shapekit.reference import fractals as ref


def run(suite, quick: bool) -> None:
    depth = 6 if quick else 9
    curve = fractals.koch_curve(depth)
    sizes = 3.0 ** -np.arange(3, depth)
    origin = curve.min(axis=0)
    terrain_depth = 8 if quick else 12
    side = 2**terrain_depth + 1
    with shapekit.checked(False):
        suite.case(
            f"box counting, Koch polyline {len(curve) - 1} segments, {len(sizes)} sizes",
            lambda: fractals.box_counting(curve, sizes, polyline=True),
            {"numpy": lambda: ref.box_count_polyline(curve, False, origin, sizes)},
        )
        suite.case(
            f"box counting, {len(curve)} points, {len(sizes)} sizes",
            lambda: fractals.box_counting(curve, sizes),
            {"numpy": lambda: ref.box_count_points(curve, origin, sizes)},
        )
        suite.case(
            f"diamond-square terrain {side}x{side}",
            lambda: fractals.terrain(terrain_depth, seed=1),
            {"numpy": lambda: ref.terrain(terrain_depth, 0.8, 1.0, 1, True)},
        )
        suite.case(
            f"midpoint displacement terrain {side}x{side}",
            lambda: fractals.terrain(terrain_depth, seed=1, method="midpoint"),
            {"numpy": lambda: ref.terrain(terrain_depth, 0.8, 1.0, 1, False)},
        )
        suite.case(
            f"pyramid subdivision, {4 * 6 ** (3 if quick else 6)} triangles",
            lambda: fractals.pyramid_subdivision(3 if quick else 6),
            {},
        )
