"""Benchmark cases of shapekit.octree's C++ core against the plain-numpy implementation in
shapekit.reference.octree (the same cells): building the octree of a sphere from its signed
distance (depth 8; quick: 6), the union, intersection and difference of two overlapping
balls, 10^6 point queries (quick: 10^5) and the finest cells of 10^6 points (quick: 10^5).
No octree library installs from PyPI with these operations over numpy arrays, so the numpy
reference is the peer."""

from __future__ import annotations

import numpy as np

import shapekit
from shapekit import implicit, octree
from shapekit.reference import octree as ref

CUBE = (np.array([-1.1, -1.1, -1.1]), 2.2)


def run(suite, quick: bool) -> None:
    depth = 6 if quick else 8
    n = 100_000 if quick else 1_000_000
    ball, bite = implicit.sphere(1.0), implicit.sphere(0.7, center=(0.5, 0.1, 0.0))
    with shapekit.checked(False):
        a = octree.from_function(ball, *CUBE, depth, lipschitz=1.0)
        b = octree.from_function(bite, *CUBE, depth, lipschitz=1.0)
        points = np.random.default_rng(0).uniform(-1.1, 1.1, (n, 3))
        suite.case(
            f"octree of a sphere, depth {depth} ({len(a)} cells)",
            lambda: octree.from_function(ball, *CUBE, depth, lipschitz=1.0),
            {"numpy": lambda: ref.from_function(ball, *CUBE, depth, 1.0)},
        )
        for name, op in (("union", a.union), ("intersection", a.intersection), ("difference", a.difference)):
            suite.case(
                f"octree {name}, {len(a)} + {len(b)} cells",
                lambda op=op: op(b),
                {"numpy": lambda name=name: getattr(ref, name)(a.cells, b.cells, depth)},
            )
        suite.case(
            f"octree contains, {n} points",
            lambda: a.contains(points),
            {"numpy": lambda: ref.contains(a.cells, depth, a.origin, a.size, points)},
        )
        suite.case(
            f"octree from {n} points, depth {depth}",
            lambda: octree.from_points(points, depth, origin=a.origin, size=a.size),
            {"numpy": lambda: ref.from_points(points, a.origin, a.size, depth)},
        )
