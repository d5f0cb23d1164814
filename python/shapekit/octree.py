"""Octrees: the voxel representation's memory saver.

An :class:`Octree` divides a cube (``origin``, ``size``) recursively into eight octants down to
``depth`` levels and keeps only the cells wholly inside the solid, each as large as it can be:
eight full siblings are always merged into their parent, so a solid's interior costs a few large
cells and only its boundary reaches the finest level (the cell count grows as 4^depth for a
surface, against 8^depth voxels of a dense grid). It is a linear octree: each full cell is its
level and its Morton code at that level (x, y, z bits interleaved), held as numpy arrays sorted
by level and code, 9 bytes per cell. The work is done in C++ with the GIL released: the cells
are read as intervals of finest-level Morton codes, so Booleans are linear merges and point
queries binary searches; in checked mode results are compared with
``shapekit.reference.octree``.

Build one from an implicit function (``f < 0`` inside, as :mod:`shapekit.implicit`), a closed
mesh (its exact signed distance through :class:`shapekit.RayScene`), points (the finest cells
holding them) or a :class:`shapekit.volume.Volume`; query which points it contains; combine two
on the same cube by union, intersection and difference (exactly, cell by cell); convert back to
a Volume. A cell at the finest level counts as inside when its centre is; coarser cells are refined
wherever the function changes sign among their corners and centre, or, with a ``lipschitz``
bound on the function's slope, wherever the surface could pass through them (then nothing
thinner than a finest cell is missed, and the corners need not be sampled).
"""

from __future__ import annotations

from typing import Any, Callable, Dict, Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike

from . import _checks, _core
from ._args import whole_number
from .mesh import as_mesh
from .rays import RayScene
from .volume import Volume

__all__ = ["Octree", "from_function", "from_mesh", "from_points", "from_volume", "morton", "demorton"]

MAX_DEPTH = 20  # 3 * 20 = 60 bits of Morton code


def morton(ijk: Any) -> np.ndarray:
    """(n,) uint64 Morton codes of (n, 3) non-negative integer cell coordinates (< 2^20): bit b
    of x, y, z goes to bit 3b, 3b + 1, 3b + 2."""
    ijk = np.ascontiguousarray(np.asarray(ijk, dtype=np.int64).reshape(-1, 3))
    return _checks.octree.morton(_core.octree.morton(ijk), ijk)


def demorton(codes: Any) -> np.ndarray:
    """(n, 3) int64 cell coordinates of Morton codes (the inverse of :func:`morton`)."""
    codes = np.ascontiguousarray(np.asarray(codes, dtype=np.uint64).reshape(-1))
    return _checks.octree.demorton(_core.octree.demorton(codes), codes)


class Octree:
    """Full cells of a cube divided ``depth`` times: ``levels`` (n,) uint8 (0 is the whole
    cube) and ``codes`` (n,) uint64 Morton codes at their level, sorted by (level, code), no
    cell inside another and no eight siblings all present (they are merged). Lengths are in
    world units; ``origin`` is the cube's low corner, ``size`` its edge."""

    def __init__(self, origin: ArrayLike, size: float, depth: int, levels: Any = None, codes: Any = None) -> None:
        self.origin = np.asarray(origin, dtype=np.float64).reshape(3)
        self.size = float(size)
        if not (np.isfinite(self.origin).all() and np.isfinite(self.size) and self.size > 0):
            raise ValueError(f"an octree needs a finite origin and size > 0, got {self.origin.tolist()}, {size}")
        self.depth = whole_number(depth, "depth", 0, MAX_DEPTH)
        levels = np.zeros(0, np.uint8) if levels is None else np.asarray(levels).reshape(-1)
        codes = np.zeros(0, np.uint64) if codes is None else np.asarray(codes).reshape(-1)
        if levels.shape != codes.shape or (len(levels) and (levels.min() < 0 or levels.max() > self.depth)):
            raise ValueError("levels and codes must be equal-length arrays with levels in [0, depth]")
        levels, codes = np.ascontiguousarray(levels, np.uint8), np.ascontiguousarray(codes, np.uint64)
        cells = _core.octree.normalized(levels, codes, self.depth)
        self.levels, self.codes = _checks.octree.normalized(cells, levels, codes, self.depth)

    @classmethod
    def _normalized(cls, origin: np.ndarray, size: float, depth: int, cells: Tuple[np.ndarray, np.ndarray]) -> "Octree":
        """An Octree of cells already normalized by the core (no second pass)."""
        tree = cls(origin, size, depth)
        tree.levels, tree.codes = cells
        return tree

    # ---------------------------------------------------------------- measures
    def __len__(self) -> int:
        return len(self.codes)

    @property
    def cells(self) -> Tuple[np.ndarray, np.ndarray]:
        """(levels, codes)."""
        return self.levels, self.codes

    @property
    def cell_size(self) -> np.ndarray:
        """(n,) the edge length of each full cell."""
        return self.size / 2.0 ** self.levels.astype(np.float64)

    @property
    def volume(self) -> float:
        """The volume of the full cells (exact: a sum of powers of two times size^3)."""
        return float(np.sum(self.cell_size**3))

    def memory(self, openvdb: bool = False) -> Dict[str, float]:
        """Bytes held by the cells (``octree``: 9 per cell) beside a dense grid of the finest
        cells at one bit each (``dense_bits``) and one byte each (``dense_bytes``); with
        ``openvdb`` also the bytes of the same occupancy as an OpenVDB bool grid
        (``openvdb``, from :meth:`to_volume`, which needs the dense grid once)."""
        cells = 8**self.depth
        out = {"octree": 9 * len(self), "dense_bits": cells / 8, "dense_bytes": cells, "cells": len(self)}
        if openvdb:
            out["openvdb"] = self.to_volume().memory()["tree_bytes"]
        return out

    def boxes(self) -> Tuple[np.ndarray, np.ndarray]:
        """The full cells as boxes: (n, 3) low corners and (n,) edge lengths."""
        size = self.cell_size
        return self.origin + demorton(self.codes) * size[:, None], size

    # ---------------------------------------------------------------- queries
    def contains(self, points: Any) -> np.ndarray:
        """(n,) bool: whether each of the (n, 3) points lies in a full cell (cells are closed at
        their low faces, open at their high ones; points outside the cube are outside).
        O(log cells) per point, threaded."""
        p = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 3))
        found = _core.octree.contains(self.levels, self.codes, self.depth, self.origin, self.size, p).astype(bool)
        return _checks.octree.contains(found, self, p)

    # ---------------------------------------------------------------- CSG (same cube)
    def _same_frame(self, other: "Octree") -> None:
        if not isinstance(other, Octree):
            raise TypeError(f"octree CSG takes another Octree, got {type(other).__name__}")
        if not (np.array_equal(self.origin, other.origin) and self.size == other.size and self.depth == other.depth):
            raise ValueError(
                "octree CSG needs both octrees on the same cube and depth "
                f"(origin {self.origin.tolist()} / {other.origin.tolist()}, size {self.size} / "
                f"{other.size}, depth {self.depth} / {other.depth})"
            )

    def _boolean(self, other: "Octree", name: str) -> "Octree":
        self._same_frame(other)
        cells = getattr(_core.octree, name)(*self.cells, *other.cells, self.depth)
        cells = _checks.octree.boolean(cells, name, self, other)
        return Octree._normalized(self.origin, self.size, self.depth, cells)

    def union(self, other: "Octree") -> "Octree":
        """The cells of either (the merged cells of the union of the two occupancies)."""
        return self._boolean(other, "union")

    def intersection(self, other: "Octree") -> "Octree":
        """The merged cells of the space inside both."""
        return self._boolean(other, "intersection")

    def difference(self, other: "Octree") -> "Octree":
        """The merged cells of this octree's space outside ``other`` (cells split as needed)."""
        return self._boolean(other, "difference")

    __or__, __and__, __sub__ = union, intersection, difference

    # ---------------------------------------------------------------- conversion
    def to_dense(self) -> np.ndarray:
        """(2^depth,) * 3 bool occupancy of the finest cells, x-major (``[i, j, k]``)."""
        n = 2**self.depth
        if n**3 > 2**30:
            raise MemoryError(f"a dense grid of depth {self.depth} holds {n**3} cells; use a depth of at most 10")
        grid = _core.octree.dense(self.levels, self.codes, self.depth).view(bool)
        return _checks.octree.to_dense(grid, self)

    def to_volume(self) -> Volume:
        """A :class:`shapekit.volume.Volume` occupancy grid (bool) of the finest cells: voxel
        (i, j, k) at the centre of cell (i, j, k)."""
        h = self.size / 2**self.depth
        return Volume.from_dense(self.to_dense(), voxel_size=h, origin=self.origin + h / 2, dtype="bool")

    def __repr__(self) -> str:
        return (
            f"Octree({len(self)} full cells, depth {self.depth}, cube {self.origin.tolist()} + {self.size}, "
            f"volume {self.volume:.6g})"
        )


# -------------------------------------------------------------------- construction
def _frame(lo: np.ndarray, hi: np.ndarray, padding: float) -> Tuple[np.ndarray, float]:
    size = float(np.max(hi - lo)) * (1 + 2 * padding)
    size = size if size > 0 else 1.0
    return (lo + hi) / 2 - size / 2, size


def _evaluate(f: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray], points: np.ndarray) -> np.ndarray:
    values = np.asarray(f(points[:, 0], points[:, 1], points[:, 2]), dtype=np.float64)
    try:
        values = np.ascontiguousarray(np.broadcast_to(values, (len(points),)))
    except ValueError:
        raise ValueError(f"f must return one value per point: {len(points)} points gave shape {values.shape}") from None
    if not np.isfinite(values).all():
        bad = int(np.flatnonzero(~np.isfinite(values))[0])
        raise ValueError(f"f is not finite at {points[bad].tolist()}")
    return values


def from_function(
    f: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    origin: ArrayLike,
    size: float,
    depth: int,
    *,
    lipschitz: Optional[float] = None,
) -> Octree:
    """The octree of the solid ``f(x, y, z) < 0`` in the cube (``origin``, ``size``), refined
    top down: a cell is full where f is negative at its corners and centre, empty where it is
    positive there, and split otherwise; at ``depth`` its centre decides. With ``lipschitz``
    (a bound on |grad f|; 1 for signed distances) only centres are sampled: a cell whose centre
    value exceeds lipschitz times its half-diagonal is full or empty by its sign, and one whose
    centre is within that distance of the surface is split, so thin parts are not missed.
    O(cells near the surface) evaluations (9 per cell without ``lipschitz``, 1 with it); f is
    called on whole arrays, once or twice per level; the cells are set up and classified in C++."""
    tree = Octree(origin, size, depth)
    if lipschitz is not None and not float(lipschitz) > 0:
        raise ValueError(f"lipschitz must be a positive bound on |grad f|, got {lipschitz!r}")
    bound = -1.0 if lipschitz is None else float(lipschitz)
    codes = np.zeros(1, np.uint64)
    full_levels, full_codes = [], []
    for level in range(tree.depth + 1):
        centre = _evaluate(f, _core.octree.sample_points(codes, level, tree.origin, tree.size, False))
        corners = None
        if level < tree.depth and lipschitz is None:
            corners = _evaluate(f, _core.octree.sample_points(codes, level, tree.origin, tree.size, True))
        full, codes = _core.octree.refine(codes, level, tree.depth, tree.size, centre, corners, bound)
        full_levels.append(np.full(len(full), level, np.uint8))
        full_codes.append(full)
        if not len(codes):
            break
    levels, codes = np.concatenate(full_levels), np.concatenate(full_codes)
    cells = _core.octree.normalized(levels, codes, tree.depth)
    cells = _checks.octree.from_function(cells, f, tree, lipschitz, len(codes))
    return Octree._normalized(tree.origin, tree.size, tree.depth, cells)


def from_mesh(mesh: Any, depth: int, *, padding: float = 0.01) -> Octree:
    """The octree of the solid a closed, outward mesh bounds, in the cube around its bounding
    box (grown by ``padding`` of its size): :func:`from_function` on the mesh's exact signed
    distance (:meth:`shapekit.RayScene.signed_distance`, Lipschitz 1, one distance per cell
    near the surface)."""
    mesh = as_mesh(mesh)
    scene = RayScene(mesh)
    origin, size = _frame(mesh.vertices.min(0), mesh.vertices.max(0), padding)

    def distance(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        return scene.signed_distance(np.stack([x, y, z], axis=1))

    return from_function(distance, origin, size, depth, lipschitz=1.0)


def from_points(points: Any, depth: int, *, origin: Optional[ArrayLike] = None, size: Optional[float] = None) -> Octree:
    """The finest cells that hold at least one of the (n, 3) points (merged where eight
    siblings all do), in the given cube or the one around the points."""
    p = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 3))
    if len(p) == 0 or not np.isfinite(p).all():
        raise ValueError("from_points needs at least one point, all finite")
    if origin is None or size is None:
        origin, size = _frame(p.min(0), p.max(0), 1e-9)
    tree = Octree(origin, size, depth)
    cells = _core.octree.from_points(p, tree.origin, tree.size, tree.depth)
    cells = _checks.octree.from_points(cells, p, tree)
    return Octree._normalized(tree.origin, tree.size, tree.depth, cells)


def from_volume(volume: Any, depth: Optional[int] = None, *, origin: Optional[ArrayLike] = None) -> Octree:
    """The octree of a :class:`shapekit.volume.Volume`'s inside (a level set's negative voxels,
    an occupancy grid's true ones, a density's positive ones): one finest cell per voxel, on the
    cube of 2^depth voxels (depth: the smallest that holds them) whose low corner is ``origin``
    (default: the low corner of the active box's first voxel), which must lie on the voxel grid."""
    if volume.index_bbox is None:
        raise ValueError("from_volume: the volume has no active voxels")
    dense, first_centre = volume.to_dense()
    values = np.asarray(dense)
    inside = values < 0 if volume.grid_class == "level_set" else values > 0
    h = volume.voxel_size
    start = np.asarray(first_centre, dtype=np.float64) - h / 2
    low = start if origin is None else np.asarray(origin, dtype=np.float64).reshape(3)
    shift = (start - low) / h
    if np.abs(shift - np.round(shift)).max() > 1e-6 or (np.round(shift) < 0).any():
        raise ValueError(f"origin {low.tolist()} is not a voxel corner below the volume's active box")
    ijk = np.argwhere(inside) + np.round(shift).astype(np.int64)
    extent = int(ijk.max(initial=0)) + 1
    needed = max(0, int(np.ceil(np.log2(extent))))
    depth = needed if depth is None else whole_number(depth, "depth", needed, MAX_DEPTH)
    codes = morton(ijk)
    return Octree(low, h * 2**depth, depth, np.full(len(codes), depth, np.uint8), codes)
