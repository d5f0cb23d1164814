"""Plain reference implementations of the 2D raster algorithms (shapekit.raster is checked
against these): the textbook Bresenham and midpoint loops, fill by point-in-polygon on pixel
centres, breadth-first flood fill. Pixel (x, y) is column x, row y; its centre is the integer
point (x, y). Slow on purpose: small inputs only."""

from __future__ import annotations

import math
from collections import deque
from fractions import Fraction
from typing import Callable, Dict, Iterable, List, Optional, Sequence, Set, Tuple

import numpy as np


def _text_frame(
    x0: int, y0: int, x1: int, y1: int
) -> Tuple[int, int, Tuple[int, int], Callable[[int, int], Tuple[int, int]], bool]:
    """The course text's frame for a line: slope in [0, 1] after swapping x and y (steep lines)
    and mirroring the minor axis (falling lines), drawn from the endpoint with the smaller
    major coordinate. Returns (dx, dy, start, to_pixel, reversed): to_pixel maps frame
    (u, v) back to (x, y)."""
    steep = abs(y1 - y0) > abs(x1 - x0)
    a0, b0, a1, b1 = (y0, x0, y1, x1) if steep else (x0, y0, x1, y1)
    reversed_ = a1 < a0
    if reversed_:
        a0, b0, a1, b1 = a1, b1, a0, b0
    mirror = -1 if b1 < b0 else 1

    def to_pixel(u: int, v: int) -> Tuple[int, int]:
        b = b0 + mirror * (v - b0)
        return (b, u) if steep else (u, b)

    return a1 - a0, mirror * (b1 - b0), (a0, b0), to_pixel, reversed_


def _listed(pixels: List[Tuple[int, int]], reversed_: bool) -> np.ndarray:
    return np.array(pixels[::-1] if reversed_ else pixels, dtype=np.int32).reshape(-1, 2)


def bresenham(x0: int, y0: int, x1: int, y1: int) -> np.ndarray:
    """(n, 2) pixels of the course text's BresenhamLine listing (p = 2 dy - dx; p < 0 keeps y,
    else y + 1 and p += 2 (dy - dx)), taken to every octant by its symmetries, listed from
    (x0, y0)."""
    dx, dy, (x, y), to_pixel, reversed_ = _text_frame(x0, y0, x1, y1)
    p, xend = 2 * dy - dx, x + dx
    out = [to_pixel(x, y)]
    while x < xend:
        x += 1
        if p < 0:
            p += 2 * dy
        else:
            y += 1
            p += 2 * (dy - dx)
        out.append(to_pixel(x, y))
    return _listed(out, reversed_)


def dda(x0: int, y0: int, x1: int, y1: int) -> np.ndarray:
    """(n, 2) pixels of the course text's incremental line: x + 1 and y + m each step (exact
    rational m), the upper pixel when it is strictly nearer (D1 < D2), otherwise the lower;
    every octant by symmetry, listed from (x0, y0)."""
    dx, dy, (x, y), to_pixel, reversed_ = _text_frame(x0, y0, x1, y1)
    m = Fraction(dy, dx) if dx else Fraction(0)
    exact = Fraction(y)
    out = [to_pixel(x, y)]
    for _ in range(dx):
        x, exact = x + 1, exact + m
        lower = math.floor(exact)
        d1, d2 = (lower + 1) - exact, exact - lower
        out.append(to_pixel(x, lower + 1 if d1 < d2 else lower))
    return _listed(out, reversed_)


def wu(x0: float, y0: float, x1: float, y1: float) -> Dict[Tuple[int, int], float]:
    """{(x, y): weight} of Xiaolin Wu's line (the textbook loop; repeated pixels add up)."""
    out: Dict[Tuple[int, int], float] = {}
    steep = abs(y1 - y0) > abs(x1 - x0)
    if steep:
        x0, y0, x1, y1 = y0, x0, y1, x1
    if x0 > x1:
        x0, x1, y0, y1 = x1, x0, y1, y0
    dx, dy = x1 - x0, y1 - y0
    gradient = 1.0 if dx == 0 else dy / dx

    def plot(a: int, b: int, w: float) -> None:
        if w > 0:
            key = (b, a) if steep else (a, b)
            out[key] = out.get(key, 0.0) + w

    def fpart(v: float) -> float:
        return float(v - np.floor(v))

    ends = []
    for x, y, first in ((x0, y0, True), (x1, y1, False)):
        x_end = np.floor(x + 0.5)
        y_end = y + gradient * (x_end - x)
        gap = 1 - fpart(x + 0.5) if first else fpart(x + 0.5)
        plot(int(x_end), int(np.floor(y_end)), (1 - fpart(y_end)) * gap)
        plot(int(x_end), int(np.floor(y_end)) + 1, fpart(y_end) * gap)
        ends.append((int(x_end), y_end))
    (first_x, first_y), (last_x, _) = ends
    for x in range(first_x + 1, last_x):
        y = first_y + gradient * (x - first_x)
        plot(x, int(np.floor(y)), 1 - fpart(y))
        plot(x, int(np.floor(y)) + 1, fpart(y))
    return out


def midpoint_circle(xc: int, yc: int, r: int) -> np.ndarray:
    """Unique (n, 2) outline pixels, sorted by (y, x): Hearn and Baker's loop with p = 1 - r."""
    x, y, p = 0, r, 1 - r
    pts = set()
    while x <= y:
        for u, v in ((x, y), (y, x)):
            for su in (-1, 1):
                for sv in (-1, 1):
                    pts.add((xc + su * u, yc + sv * v))
        x += 1
        if p < 0:
            p += 2 * x + 1
        else:
            y -= 1
            p += 2 * (x - y) + 1
    return _sorted(pts)


def midpoint_ellipse(xc: int, yc: int, rx: int, ry: int) -> np.ndarray:
    """Unique (n, 2) outline pixels of Hearn and Baker's two-region midpoint ellipse (real
    decision variables, exact for these quarter-integer values)."""
    pts: Set[Tuple[int, int]] = set()

    def plot(x: int, y: int) -> None:
        for sx in (-1, 1):
            for sy in (-1, 1):
                pts.add((xc + sx * x, yc + sy * y))

    if rx == 0 or ry == 0:
        for x in range(rx + 1):
            plot(x, 0)
        for y in range(ry + 1):
            plot(0, y)
        return _sorted(pts)
    rx2, ry2 = rx * rx, ry * ry
    x, y = 0, ry
    px, py = 0, 2 * rx2 * y
    p = ry2 - rx2 * ry + 0.25 * rx2
    plot(x, y)
    while px < py:
        x += 1
        px += 2 * ry2
        if p < 0:
            p += ry2 + px
        else:
            y -= 1
            py -= 2 * rx2
            p += ry2 + px - py
        plot(x, y)
    p = ry2 * (x + 0.5) ** 2 + rx2 * (y - 1) ** 2 - rx2 * ry2
    while y > 0:
        y -= 1
        py -= 2 * rx2
        if p > 0:
            p += rx2 - py
        else:
            x += 1
            px += 2 * ry2
            p += rx2 - py + px
        plot(x, y)
    return _sorted(pts)


def _sorted(pts: Iterable[Tuple[int, int]]) -> np.ndarray:
    a = np.array(sorted(pts, key=lambda q: (q[1], q[0])), dtype=np.int32).reshape(-1, 2)
    return a


def clip(pixels: np.ndarray, shape: Tuple[int, int]) -> np.ndarray:
    """The rows of (n, 2) pixels inside an image of shape (H, W)."""
    h, w = shape
    keep = (pixels[:, 0] >= 0) & (pixels[:, 0] < w) & (pixels[:, 1] >= 0) & (pixels[:, 1] < h)
    return pixels[keep]


def winding_numbers(shape: Tuple[int, int], rings: Sequence[np.ndarray]) -> Tuple[np.ndarray, np.ndarray]:
    """(crossing parity, winding number) at every pixel centre, both (H, W) int: an edge with
    y_lo <= y < y_hi crosses row y at x_c = x_lo + (y - y_lo) (x_hi - x_lo) / (y_hi - y_lo) and
    counts for the pixels with x_c <= x, +1 when the ring runs towards larger y."""
    h, w = shape
    ys = np.arange(h, dtype=float)[:, None]
    xs = np.arange(w, dtype=float)[None, :]
    parity = np.zeros((h, w), dtype=np.int64)
    winding = np.zeros((h, w), dtype=np.int64)
    for ring in rings:
        ring = np.asarray(ring, dtype=float)
        for a, b in zip(ring, np.roll(ring, -1, axis=0)):
            if a[1] == b[1]:
                continue
            up = b[1] > a[1]
            lo, hi = (a, b) if up else (b, a)
            rows = (ys >= lo[1]) & (ys < hi[1])
            xc = lo[0] + (ys - lo[1]) * (hi[0] - lo[0]) / (hi[1] - lo[1])
            hit = rows & (xc <= xs)
            parity += hit
            winding += np.where(hit, 1 if up else -1, 0)
    return parity % 2, winding


def polygon_mask(shape: Tuple[int, int], rings: Sequence[np.ndarray], rule: str) -> np.ndarray:
    """(H, W) bool: pixel centres inside the rings by the even-odd or non-zero rule."""
    parity, winding = winding_numbers(shape, rings)
    return parity.astype(bool) if rule == "even-odd" else winding != 0


def flood_region(
    image: np.ndarray,
    seed: Tuple[int, int],
    connectivity: int,
    boundary: Optional[np.ndarray] = None,
    fill: Optional[np.ndarray] = None,
) -> np.ndarray:
    """(H, W) bool region grown breadth-first from seed (x, y): pixels equal to the seed's
    colour (flood fill), or unequal to both the boundary and the fill colour (boundary fill)."""
    h, w = image.shape[:2]
    pix = image.reshape(h, w, -1)
    if boundary is None:
        target = pix[seed[1], seed[0]].copy()
        inside = np.all(pix == target, axis=2)
    else:
        inside = ~np.all(pix == np.asarray(boundary).reshape(-1), axis=2) & ~np.all(
            pix == np.asarray(fill).reshape(-1), axis=2
        )
    mask = np.zeros((h, w), dtype=bool)
    if not inside[seed[1], seed[0]]:
        return mask
    steps: List[Tuple[int, int]] = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    if connectivity == 8:
        steps += [(1, 1), (1, -1), (-1, 1), (-1, -1)]
    queue = deque([seed])
    mask[seed[1], seed[0]] = True
    while queue:
        x, y = queue.popleft()
        for dx, dy in steps:
            nx, ny = x + dx, y + dy
            if 0 <= nx < w and 0 <= ny < h and not mask[ny, nx] and inside[ny, nx]:
                mask[ny, nx] = True
                queue.append((nx, ny))
    return mask
