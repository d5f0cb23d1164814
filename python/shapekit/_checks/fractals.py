"""Checks of :mod:`shapekit.fractals` against :mod:`shapekit.reference.fractals`, which builds
each fractal step by step in numpy from the same seeds; results up to the ``fractals.*`` limits."""

from __future__ import annotations

from typing import Any, Callable, Tuple

import numpy as np

from ..checked import array_differences, verify, within
from ..reference import fractals as _reference

_LIMIT = "fractals.elements"
Triangles = Tuple[np.ndarray, np.ndarray]


def _array(
    name: str,
    result: np.ndarray,
    reference: Callable[[], np.ndarray],
    size: int,
    rtol: float = 1e-9,
    atol: float = 1e-12,
    limit: str = _LIMIT,
) -> np.ndarray:
    if within(f"fractals.{name}", limit, size):
        return verify(
            f"fractals.{name}",
            result,
            reference,
            lambda got, exp: array_differences(name, got, exp, rtol=rtol, atol=atol),
        )
    return result


def _triangles(name: str, result: Triangles, reference: Callable[[], Triangles]) -> Triangles:
    if within(f"fractals.{name}", _LIMIT, result[0].size):
        verify(
            f"fractals.{name}",
            result,
            reference,
            lambda got, exp: (
                array_differences("points", got[0], exp[0]) + array_differences("triangles", got[1], exp[1])
            ),
        )
    return result


def koch(result: np.ndarray, base: np.ndarray, closed: bool, depth: int) -> np.ndarray:
    """The Koch curve's points against the reference's."""
    return _array("koch", result, lambda: _reference.koch(base, closed, depth), result.size)


def sierpinski_triangle(points: np.ndarray, corners: np.ndarray, depth: int) -> np.ndarray:
    """The Sierpinski triangle's vertices against the reference's."""
    return _array("sierpinski_triangle", points, lambda: _reference.sierpinski_triangle(corners, depth)[0], points.size)


def sierpinski_tetrahedron(points: np.ndarray, corners: np.ndarray, depth: int) -> np.ndarray:
    """The Sierpinski tetrahedron's vertices against the reference's."""
    return _array(
        "sierpinski_tetrahedron", points, lambda: _reference.sierpinski_tetrahedron(corners, depth)[0], points.size
    )


def pyramid_subdivision(
    result: Triangles, points: np.ndarray, triangles: np.ndarray, depth: int, height: float
) -> Triangles:
    """The Koch surface's points and triangles against the reference's."""
    return _triangles(
        "pyramid_subdivision", result, lambda: _reference.pyramid_subdivision(points, triangles, depth, height)
    )


def pyramid_fractal(result: Triangles, points: np.ndarray, triangles: np.ndarray, args: Tuple[Any, ...]) -> Triangles:
    """The pyramid fractal's points and triangles against the reference's (same seed)."""
    return _triangles("pyramid_fractal", result, lambda: _reference.pyramid_fractal(points, triangles, *args))


def midpoint_displacement(result: np.ndarray, depth: int, hurst: float, sigma: float, seed: int) -> np.ndarray:
    """The profile against the reference's (same seed)."""
    return _array(
        "midpoint_displacement",
        result,
        lambda: _reference.midpoint_displacement_1d(depth, hurst, sigma, seed),
        result.size,
    )


def terrain(result: np.ndarray, depth: int, hurst: float, sigma: float, seed: int, diamond_square: bool) -> np.ndarray:
    """The heightfield against the reference's (same seed)."""
    return _array("terrain", result, lambda: _reference.terrain(depth, hurst, sigma, seed, diamond_square), result.size)


def box_counting(
    counts: np.ndarray, pts: np.ndarray, origin: np.ndarray, sizes: np.ndarray, polyline: bool, closed: bool
) -> np.ndarray:
    """The box counts per size against the reference's, of points or of a polyline's segments."""
    if within("fractals.box_counting", _LIMIT, len(pts) * len(sizes)):
        ref = (
            (lambda: _reference.box_count_polyline(pts, closed, origin, sizes))
            if polyline
            else (lambda: _reference.box_count_points(pts, origin, sizes))
        )
        counts = verify("fractals.box_counting", counts, ref, lambda got, exp: array_differences("counts", got, exp))
    return counts


def generator_curve(
    result: np.ndarray, initiator: np.ndarray, closed: bool, generator: np.ndarray, depth: int
) -> np.ndarray:
    """The initiator-generator fractal's points against the reference's."""
    return _array(
        "generator_curve",
        result,
        lambda: _reference.generator_curve(initiator, closed, generator, depth),
        result.size,
    )


def ifs(result: np.ndarray, pts: np.ndarray, maps: np.ndarray, depth: int) -> np.ndarray:
    """The deterministic IFS points against the reference's."""
    return _array("ifs", result, lambda: _reference.ifs_points(pts, maps, depth), result.size)


def chaos_game(
    result: np.ndarray, maps: np.ndarray, probabilities: np.ndarray, x0: np.ndarray, args: Tuple[Any, ...]
) -> np.ndarray:
    """The chaos game's points against the reference's (same seed), up to ``fractals.chaos_points``."""
    return _array(
        "chaos_game",
        result,
        lambda: _reference.chaos_game(maps, probabilities, x0, *args),
        args[0],
        limit="fractals.chaos_points",
    )


def escape_time(
    counts: np.ndarray, args: Tuple[float, float, float, float, int, int, int, float], c: Any
) -> np.ndarray:
    """The escape-time counts against the reference's."""
    return _array("escape_time", counts, lambda: _reference.escape_time(*args, c), counts.size // 4)
