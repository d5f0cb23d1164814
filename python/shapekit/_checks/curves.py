"""Checks of :mod:`shapekit.curves` against :mod:`shapekit.reference.parametric`: derivatives
at the parameters (clipped to the domain, as the core clips them), the de Casteljau split,
degree elevation, knot insertion and marching squares."""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable, List, Optional, Tuple

import numpy as np

from ..checked import array_differences, is_checked, verify
from ..reference import parametric as _reference

if TYPE_CHECKING:
    from ..curves import BezierCurve, BSplineCurve, CubicCurve

_LIMIT = "curves.parameters"
# Knots, control points and weights (None for a non-rational curve).
KnotInsertion = Tuple[np.ndarray, np.ndarray, Optional[np.ndarray]]
# Polyline points (n, 2), offsets and closed flags.
ContourArrays = Tuple[np.ndarray, np.ndarray, np.ndarray]


def _derivatives(operation: str, result: np.ndarray, reference: Callable[[], np.ndarray]) -> np.ndarray:
    return verify(
        operation,
        result,
        reference,
        lambda got, ref: array_differences("derivatives", got, ref, rtol=1e-9, atol=1e-9 * max(1.0, np.abs(ref).max())),
        _LIMIT,
        len(result),
    )


def cubic_derivatives(result: np.ndarray, curve: CubicCurve, u: np.ndarray, order: int) -> np.ndarray:
    """:meth:`CubicCurve.derivatives` against U·M·G per order."""
    return _derivatives(
        "CubicCurve.derivatives",
        result,
        lambda: np.stack(
            [
                _reference.cubic_basis(curve.basis, curve.geometry, np.clip(u, *curve.domain), k)
                for k in range(order + 1)
            ],
            1,
        ),
    )


def bezier_derivatives(result: np.ndarray, curve: BezierCurve, u: np.ndarray, order: int) -> np.ndarray:
    """:meth:`BezierCurve.derivatives` against the reference's Bernstein sums."""
    return _derivatives(
        "BezierCurve.derivatives", result, lambda: _reference.bezier_derivatives(curve.control, np.clip(u, 0, 1), order)
    )


def bspline_derivatives(result: np.ndarray, curve: BSplineCurve, u: np.ndarray, order: int) -> np.ndarray:
    """:meth:`BSplineCurve.derivatives` against the reference's Cox-de Boor recursion."""
    return _derivatives(
        "BSplineCurve.derivatives",
        result,
        lambda: _reference.bspline_curve_derivatives(
            curve.degree, curve.knots, curve.control, curve.weights, np.clip(u, *curve.domain), order
        ),
    )


def _control_differences(got: np.ndarray, ref: np.ndarray) -> List[str]:
    return array_differences("control", got, ref, atol=1e-12 * max(1.0, np.abs(ref).max()))


def bezier_split(halves: np.ndarray, curve: BezierCurve, t: float) -> np.ndarray:
    """The two halves' control points against the reference's de Casteljau triangle."""
    return verify(
        "BezierCurve.split", halves, lambda: np.stack(_reference.bezier_split(curve.control, t)), _control_differences
    )


def bezier_elevate(control: np.ndarray, curve: BezierCurve, times: int) -> np.ndarray:
    """Degree elevation's control points against the reference's."""
    return verify(
        "BezierCurve.elevate", control, lambda: _reference.bezier_elevate(curve.control, times), _control_differences
    )


def insert_knot(result: KnotInsertion, curve: BSplineCurve, t: float, times: int) -> KnotInsertion:
    """Knots, control points and weights after Boehm's insertion against the reference's."""

    def differences(got: KnotInsertion, ref: KnotInsertion) -> List[str]:
        return (
            array_differences("knots", got[0], ref[0])
            + array_differences("control", got[1], ref[1], atol=1e-10 * max(1.0, np.abs(ref[1]).max()))
            + ([] if got[2] is None else array_differences("weights", got[2], ref[2]))
        )

    return verify(
        "BSplineCurve.insert_knot",
        result,
        lambda: _reference.insert_knot(curve.degree, curve.knots, curve.control, curve.weights, t, times),
        differences,
    )


def contour_grid(
    result: ContourArrays, values: np.ndarray, x0: float, y0: float, dx: float, dy: float, level: float
) -> ContourArrays:
    """Marching squares' polylines against the reference's."""

    def differences(got: ContourArrays, exp: ContourArrays) -> List[str]:
        found = array_differences("offsets", got[1], exp[1]) + array_differences("closed", got[2], exp[2])
        return found or array_differences("points", got[0], exp[0])

    return verify(
        "curves.contour_grid",
        result,
        lambda: _reference.marching_squares(values, x0, y0, dx, dy, level),
        differences,
        _LIMIT,
        is_checked() and values.size,
    )
