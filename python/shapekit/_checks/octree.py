"""Checks of :mod:`shapekit.octree` against :mod:`shapekit.reference.octree`: Morton codes bit
by bit, cells as merged sets of finest-level codes (normalizing, the Booleans, the builds from
points and functions), point queries and the dense grid, up to the limit ``octree.cells``."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, List, Optional, Tuple

import numpy as np

from ..checked import array_differences, verify
from ..reference import octree as _reference

if TYPE_CHECKING:
    from ..octree import Octree

Cells = Tuple[np.ndarray, np.ndarray]
_LIMIT = "octree.cells"


def morton(result: np.ndarray, ijk: np.ndarray) -> np.ndarray:
    """Morton codes against the reference's interleaved bits."""
    return verify(
        "octree.morton", result, lambda: _reference.morton(ijk), lambda g, e: array_differences("codes", g, e)
    )


def demorton(result: np.ndarray, codes: np.ndarray) -> np.ndarray:
    """Cell coordinates against the reference's de-interleaved bits."""
    return verify(
        "octree.demorton", result, lambda: _reference.demorton(codes), lambda g, e: array_differences("ijk", g, e)
    )


def _cells_differences(got: Cells, expected: Cells) -> List[str]:
    return array_differences("levels", got[0], expected[0]) + array_differences("codes", got[1], expected[1])


def _cells(operation: str, cells: Cells, reference: Callable[[], Any], size: int) -> Cells:
    return verify(operation, cells, reference, _cells_differences, _LIMIT, size)


def normalized(cells: Cells, levels: np.ndarray, codes: np.ndarray, depth: int) -> Cells:
    """The normalized cells of an :class:`Octree` against the reference's merge."""
    return _cells("octree.Octree", cells, lambda: _reference.merged(levels, codes, depth), len(codes))


def boolean(cells: Cells, name: str, a: Octree, b: Octree) -> Cells:
    """The cells of the Boolean ``name`` (``"union"``, ...) of ``a`` and ``b`` against the reference's."""
    return _cells(
        f"octree.{name}", cells, lambda: getattr(_reference, name)(a.cells, b.cells, a.depth), len(a) + len(b)
    )


def from_function(
    cells: Cells,
    f: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    tree: Octree,
    lipschitz: Optional[float],
    n_codes: int,
) -> Cells:
    """The cells of :func:`shapekit.octree.from_function` against the reference's sampling."""
    return _cells(
        "octree.from_function",
        cells,
        lambda: _reference.from_function(f, tree.origin, tree.size, tree.depth, lipschitz),
        n_codes,
    )


def from_points(cells: Cells, points: np.ndarray, tree: Octree) -> Cells:
    """The cells holding the points against the reference's."""
    return _cells(
        "octree.from_points",
        cells,
        lambda: _reference.from_points(points, tree.origin, tree.size, tree.depth),
        len(points),
    )


def contains(result: np.ndarray, tree: Octree, points: np.ndarray) -> np.ndarray:
    """Point membership against the reference's search of the cells."""
    return verify(
        "octree.contains",
        result,
        lambda: _reference.contains(tree.cells, tree.depth, tree.origin, tree.size, points),
        lambda got, exp: array_differences("contains", got, exp),
        _LIMIT,
        len(points) + len(tree),
    )


def to_dense(grid: np.ndarray, tree: Octree) -> np.ndarray:
    """The dense occupancy against the reference's painting of every cell."""
    return verify(
        "octree.to_dense",
        grid,
        lambda: _reference.to_dense(tree.cells, tree.depth),
        lambda got, exp: array_differences("occupancy", got, exp),
        _LIMIT,
        len(tree),
    )
