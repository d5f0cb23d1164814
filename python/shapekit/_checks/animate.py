"""Checks of :mod:`shapekit.animate` (its image morphing, skinning, particle and flock modules)
against :mod:`shapekit.reference.animation`: the warped image, the skinned vertices, particle
accelerations and flock steering, each recomputed in numpy."""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Any

import numpy as np

from ..checked import array_differences, verify, within
from ..reference import animation as _reference

if TYPE_CHECKING:
    from .._flocking import Flock
    from .._particles import ParticleSystem


def warp_image(
    result: np.ndarray, image: np.ndarray, dst: np.ndarray, src: np.ndarray, a: float, b: float, p: float
) -> np.ndarray:
    """Beier-Neely field warping against the reference's, within 1e-4."""
    return verify(
        "warp_image",
        result,
        lambda: _reference.warp_image(image, dst, src, a, b, p),
        lambda got, ref: array_differences("warped image", got, ref, rtol=1e-4, atol=1e-4),
    )


def skin(
    result: np.ndarray, vertices: np.ndarray, joints: np.ndarray, weights: np.ndarray, matrices: np.ndarray
) -> np.ndarray:
    """One frame's linear blend skinning against the reference's weighted sums."""
    return verify(
        "skin",
        result,
        functools.partial(_reference.skin, vertices, joints, weights, matrices),
        lambda got, ref: array_differences("skinned vertices", got, ref, rtol=1e-9, atol=1e-9),
    )


def particle_accelerations(result: np.ndarray, system: ParticleSystem, external: Any) -> np.ndarray:
    """:meth:`ParticleSystem.accelerations` against the reference's forces over the masses."""
    return verify(
        "ParticleSystem.accelerations",
        result,
        lambda: _reference.particle_accelerations(system, system.positions, system.velocities, external),
        lambda got, ref: array_differences("accelerations", got, ref, rtol=1e-9, atol=1e-9),
    )


def flock_steering(result: np.ndarray, flock: Flock) -> np.ndarray:
    """:meth:`Flock.steering` without obstacles against the reference's brute-force rules."""
    if flock.obstacles is None and within("Flock.steering", "flock.agents", len(result)):
        verify(
            "Flock.steering",
            result,
            lambda: _reference.flock_steering(flock),
            lambda got, ref: array_differences("steering", got, ref, rtol=1e-9, atol=1e-9),
        )
    return result
