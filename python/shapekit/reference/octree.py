"""Plain-numpy reference of shapekit.octree, on the cells' (levels, codes) arrays: Morton codes
by bit spreading, merging eight full siblings level by level, Booleans by ancestor look-ups per
level, point queries by a binary search per level, the top-down build from a function and the
dense grid by one slab per cell."""

from typing import Callable, Optional, Tuple

import numpy as np

Cells = Tuple[np.ndarray, np.ndarray]


def _spread(v: np.ndarray) -> np.ndarray:
    """The bits of v (< 2^21) spread to every third bit position."""
    v = v.astype(np.uint64) & np.uint64(0x1FFFFF)
    for shift, mask in (
        (32, 0x1F00000000FFFF),
        (16, 0x1F0000FF0000FF),
        (8, 0x100F00F00F00F00F),
        (4, 0x10C30C30C30C30C3),
        (2, 0x1249249249249249),
    ):
        v = (v | (v << np.uint64(shift))) & np.uint64(mask)
    return v


def _compact(v: np.ndarray) -> np.ndarray:
    """The inverse of _spread: every third bit of v gathered."""
    v = v.astype(np.uint64) & np.uint64(0x1249249249249249)
    for shift, mask in (
        (2, 0x10C30C30C30C30C3),
        (4, 0x100F00F00F00F00F),
        (8, 0x1F0000FF0000FF),
        (16, 0x1F00000000FFFF),
        (32, 0x1FFFFF),
    ):
        v = (v | (v >> np.uint64(shift))) & np.uint64(mask)
    return v


def morton(ijk: np.ndarray) -> np.ndarray:
    """(n,) uint64 Morton codes of (n, 3) non-negative integer cell coordinates."""
    ijk = np.asarray(ijk, dtype=np.int64).reshape(-1, 3)
    codes: np.ndarray = _spread(ijk[:, 0]) | (_spread(ijk[:, 1]) << np.uint64(1)) | (_spread(ijk[:, 2]) << np.uint64(2))
    return codes


def demorton(codes: np.ndarray) -> np.ndarray:
    """(n, 3) int64 cell coordinates of Morton codes."""
    c = np.asarray(codes, dtype=np.uint64)
    return np.stack([_compact(c), _compact(c >> np.uint64(1)), _compact(c >> np.uint64(2))], axis=1).astype(np.int64)


def merged(levels: np.ndarray, codes: np.ndarray, depth: int) -> Cells:
    """The cells sorted by (level, code) and unique, cells inside others dropped, every set of
    eight full siblings replaced by their parent, bottom up."""
    levels, codes = np.asarray(levels).astype(np.uint8), np.asarray(codes).astype(np.uint64)
    keep = ~_covered_by(levels, codes, levels, codes, strict=True)
    levels, codes = levels[keep], codes[keep]
    for level in range(depth, 0, -1):
        at = levels == level
        mine = np.unique(codes[at])
        parents, counts = np.unique(mine >> np.uint64(3), return_counts=True)
        full = parents[counts == 8]
        kept = mine[~np.isin(mine >> np.uint64(3), full)]
        levels = np.concatenate(
            [levels[~at], np.full(len(kept), level, np.uint8), np.full(len(full), level - 1, np.uint8)]
        )
        codes = np.concatenate([codes[~at], kept, full])
    order = np.lexsort((codes, levels))
    levels, codes = levels[order], codes[order]
    first = np.ones(len(codes), bool)
    first[1:] = (levels[1:] != levels[:-1]) | (codes[1:] != codes[:-1])
    return levels[first], codes[first]


def _covered_by(
    levels: np.ndarray, codes: np.ndarray, by_levels: np.ndarray, by_codes: np.ndarray, strict: bool
) -> np.ndarray:
    """(n,) whether each cell lies inside a cell of the other set: one of its ancestors
    (``strict``) or itself or an ancestor."""
    covered = np.zeros(len(codes), bool)
    for level in np.unique(by_levels):
        at = np.sort(by_codes[by_levels == level])
        deeper = levels > level if strict else levels >= level
        if not deeper.any():
            continue
        code = codes[deeper] >> (np.uint64(3) * (levels[deeper].astype(np.uint64) - np.uint64(level)))
        k = np.searchsorted(at, code).clip(max=len(at) - 1)
        covered[deeper] |= at[k] == code
    return covered


def _holds_smaller(levels: np.ndarray, codes: np.ndarray, by_levels: np.ndarray, by_codes: np.ndarray) -> np.ndarray:
    """(n,) whether each cell strictly contains a cell of the other set."""
    holds = np.zeros(len(codes), bool)
    for level in np.unique(levels):
        mine = levels == level
        smaller = by_levels > level
        if not smaller.any():
            continue
        ancestors = np.unique(
            by_codes[smaller] >> (np.uint64(3) * (by_levels[smaller].astype(np.uint64) - np.uint64(level)))
        )
        holds[mine] = np.isin(codes[mine], ancestors)
    return holds


def union(a: Cells, b: Cells, depth: int) -> Cells:
    """The cells of either (cells inside the other's larger cells dropped, siblings merged)."""
    levels, codes = np.concatenate([a[0], b[0]]), np.concatenate([a[1], b[1]])
    return merged(levels, codes, depth)


def intersection(a: Cells, b: Cells, depth: int) -> Cells:
    """The cells of each that lie in a cell of the other (the smaller of two nested cells)."""
    mine = _covered_by(a[0], a[1], b[0], b[1], strict=False)
    theirs = _covered_by(b[0], b[1], a[0], a[1], strict=True)
    return merged(np.concatenate([a[0][mine], b[0][theirs]]), np.concatenate([a[1][mine], b[1][theirs]]), depth)


def difference(a: Cells, b: Cells, depth: int) -> Cells:
    """a's cells outside b: cells holding smaller cells of b are split into their octants until
    none does, then those inside b dropped."""
    levels, codes = a
    for _ in range(depth + 1):
        split = _holds_smaller(levels, codes, b[0], b[1])
        if not split.any():
            break
        children = (codes[split][:, None] << np.uint64(3)) | np.arange(8, dtype=np.uint64)
        levels = np.concatenate([levels[~split], np.repeat(levels[split] + 1, 8).astype(np.uint8)])
        codes = np.concatenate([codes[~split], children.reshape(-1)])
    keep = ~_covered_by(levels, codes, b[0], b[1], strict=False)
    return merged(levels[keep], codes[keep], depth)


def _finest(points: np.ndarray, origin: np.ndarray, size: float, depth: int) -> Tuple[np.ndarray, np.ndarray]:
    """(Morton code of each point's finest cell (0 outside), whether it lies in the cube)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    scale = 2**depth
    with np.errstate(invalid="ignore"):
        ijk = np.floor((p - origin) / size * scale)
        inside = np.isfinite(ijk).all(axis=1) & (ijk >= 0).all(axis=1) & (ijk < scale).all(axis=1)
    return morton(np.where(inside[:, None], ijk, 0).astype(np.int64)), inside


def contains(cells: Cells, depth: int, origin: np.ndarray, size: float, points: np.ndarray) -> np.ndarray:
    """(n,) bool: whether each point lies in a cell (closed low faces, open high ones)."""
    levels, codes = cells
    finest, inside = _finest(points, origin, size, depth)
    found = np.zeros(len(finest), bool)
    for level in np.unique(levels):
        at = np.sort(codes[levels == level])
        code = finest >> np.uint64(3 * (depth - int(level)))
        k = np.searchsorted(at, code).clip(max=len(at) - 1)
        found |= at[k] == code
    held: np.ndarray = found & inside
    return held


def from_points(points: np.ndarray, origin: np.ndarray, size: float, depth: int) -> Cells:
    """The finest cells holding at least one point, merged."""
    finest, inside = _finest(points, origin, size, depth)
    codes = np.unique(finest[inside])
    return merged(np.full(len(codes), depth, np.uint8), codes, depth)


def from_function(
    f: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    origin: np.ndarray,
    size: float,
    depth: int,
    lipschitz: Optional[float],
) -> Cells:
    """The top-down build of shapekit.octree.from_function: per level, full cells where the
    centre and the eight corners are negative, split where some are; with a Lipschitz bound the
    centre alone decides (split within L times the half-diagonal of the surface); at the last
    level the centre decides."""
    corners = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float)
    codes = np.zeros(1, np.uint64)
    full_levels, full_codes = [], []
    for level in range(depth + 1):
        h = size / 2**level
        low = origin + demorton(codes) * h
        centre = low + h / 2
        c = np.asarray(f(centre[:, 0], centre[:, 1], centre[:, 2]), dtype=np.float64)
        if level == depth:
            inside, mixed = c < 0, np.zeros(len(c), bool)
        elif lipschitz is not None:
            mixed = np.abs(c) <= float(lipschitz) * h * np.sqrt(3) / 2
            inside = ~mixed & (c < 0)
        else:
            pts = (low[:, None, :] + corners * h).reshape(-1, 3)
            v = np.asarray(f(pts[:, 0], pts[:, 1], pts[:, 2]), dtype=np.float64).reshape(-1, 8)
            negative = (v < 0).sum(axis=1) + (c < 0)
            inside, mixed = negative == 9, (negative > 0) & (negative < 9)
        full_levels.append(np.full(int(inside.sum()), level, np.uint8))
        full_codes.append(codes[inside])
        codes = ((codes[mixed][:, None] << np.uint64(3)) | np.arange(8, dtype=np.uint64)).reshape(-1)
        if not len(codes):
            break
    return merged(np.concatenate(full_levels), np.concatenate(full_codes), depth)


def to_dense(cells: Cells, depth: int) -> np.ndarray:
    """(2^depth,) * 3 bool occupancy of the finest cells, x-major."""
    levels, codes = cells
    n = 2**depth
    grid = np.zeros((n, n, n), bool)
    corner, span_of = demorton(codes), (2 ** (depth - levels.astype(np.int64)))
    for span in np.unique(span_of):
        for c in corner[span_of == span] * span:
            grid[c[0] : c[0] + span, c[1] : c[1] + span, c[2] : c[2] + span] = True
    return grid
