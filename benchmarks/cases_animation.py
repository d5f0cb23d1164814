"""Benchmark cases of shapekit.animate's C++ parts against the plain-numpy implementations in
shapekit.reference.animation (the same numbers): mass-spring cloth steps (100x100 grid; quick:
40x40), boids' steering (20,000 agents against brute force on 3,000; quick: 5,000 and 1,000),
and a Beier-Neely image warp with 8 lines (512^2; quick: 128^2). No animation library is a
peer here: none installs from PyPI with these systems over numpy arrays."""

from __future__ import annotations

import numpy as np

import shapekit
from shapekit import animate
from shapekit.reference import animation as ref


def run(suite, quick: bool) -> None:
    side = 40 if quick else 100
    sheet = animate.cloth(
        animate.grid_mesh(side, side),
        mass=1.0,
        stiffness=100.0,
        damping=0.1,
        gravity=animate.STANDARD_GRAVITY,
        fixed=[0, side - 1],
    )
    rng = np.random.default_rng(0)
    n_big, n_small = (5000, 1000) if quick else (20000, 3000)
    extent = 5.0 * (n_big / 20000) ** (1 / 3)
    big = animate.Flock(
        rng.uniform(-extent, extent, (n_big, 3)), rng.normal(size=(n_big, 3)), radius=0.3, separation_radius=0.15
    )
    small = animate.Flock(big.positions[:n_small], big.velocities[:n_small], radius=0.3, separation_radius=0.15)
    size = 128 if quick else 512
    image = rng.uniform(size=(size, size, 3)).astype(np.float32)
    src = rng.uniform(0, size, (8, 4))
    dst = src + rng.normal(scale=size / 50, size=src.shape)
    with shapekit.checked(False):
        suite.case(
            f"cloth {side}x{side}, {len(sheet.springs)} springs, 10 semi-implicit steps",
            lambda: sheet.step(1e-3, 10),
            {"numpy": lambda: ref.particle_steps(sheet, 1e-3, 10)},
        )
        suite.case(
            f"boids steering, {n_big} agents (numpy: brute force on {n_small})",
            lambda: big.steering(),
            {"numpy": lambda: ref.flock_steering(small)},
        )
        suite.case(
            f"Beier-Neely warp {size}x{size}, 8 lines",
            lambda: animate.warp_image(image, src, dst),
            {"numpy": lambda: ref.warp_image(image, dst, src, 1.0, 2.0, 0.5)},
        )
