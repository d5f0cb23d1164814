"""Checks of :mod:`shapekit.surfaces` against :mod:`shapekit.reference.parametric`: surface
points at the parameters, clipped to the domain as the core clips them."""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable

import numpy as np

from ..checked import array_differences, verify
from ..reference import parametric as _reference

if TYPE_CHECKING:
    from ..surfaces import BicubicPatches, BSplineSurface


def _points(operation: str, result: np.ndarray, reference: Callable[[], np.ndarray]) -> np.ndarray:
    return verify(
        operation,
        result,
        reference,
        lambda got, ref: array_differences(
            "points", got[:, 0], ref, rtol=1e-9, atol=1e-10 * max(1.0, float(np.abs(ref).max(initial=0)))
        ),
        "surfaces.parameters",
        len(result),
    )


def patch_derivatives(
    result: np.ndarray, surface: BicubicPatches, patch: np.ndarray, u: np.ndarray, v: np.ndarray
) -> np.ndarray:
    """:meth:`BicubicPatches.derivatives`' points against U·M·G·Mᵀ·Vᵀ per patch."""
    return _points(
        "BicubicPatches.derivatives",
        result,
        lambda: _reference.basis_patches(
            surface.basis_u, surface.basis_v, surface.patches, patch, np.clip(u, 0, 1), np.clip(v, 0, 1)
        ),
    )


def bspline_derivatives(result: np.ndarray, surface: BSplineSurface, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """:meth:`BSplineSurface.derivatives`' points against the reference's tensor-product sums."""
    (p, q), (lo_u, hi_u, lo_v, hi_v) = surface.degree, surface.domain
    return _points(
        "BSplineSurface.derivatives",
        result,
        lambda: _reference.bspline_surface(
            p,
            q,
            surface.knots_u,
            surface.knots_v,
            surface.control,
            surface.weights,
            np.clip(u, lo_u, hi_u),
            np.clip(v, lo_v, hi_v),
        ),
    )
