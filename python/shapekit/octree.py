"""Octrees: the voxel representation's memory saver.

An :class:`Octree` divides a cube (``origin``, ``size``) recursively into eight octants down to
``depth`` levels and keeps only the cells wholly inside the solid, each as large as it can be:
eight full siblings are always merged into their parent, so a solid's interior costs a few large
cells and only its boundary reaches the finest level (the cell count grows as 4^depth for a
surface, against 8^depth voxels of a dense grid). It is a linear octree: each full cell is its
level and its Morton code at that level (x, y, z bits interleaved), held as numpy arrays sorted
by level and code, 9 bytes per cell.

Build one from an implicit function (``f < 0`` inside, as :mod:`shapekit.implicit`), a closed
mesh (its exact signed distance through :class:`shapekit.RayScene`), points (the finest cells
holding them) or a :class:`shapekit.volume.Volume`; query which points it contains; combine two
on the same cube by union, intersection and difference (exactly, cell by cell); convert back to
a Volume. A cell at the finest level whose classification needs a sample counts as inside when
its centre is; coarser cells are refined wherever the function changes sign among their corners
and centre, or, with a ``lipschitz`` bound on the function's slope, wherever the surface could
pass through them (then nothing thinner than a finest cell is missed).
"""
from __future__ import annotations

from typing import Any, Callable, Optional, Sequence, Tuple

import numpy as np

from ._args import whole_number

__all__ = ["Octree", "from_function", "from_mesh", "from_points", "from_volume"]

MAX_DEPTH = 20  # 3 * 20 = 60 bits of Morton code


def _spread(v: np.ndarray) -> np.ndarray:
    """The bits of v (< 2^21) spread to every third bit position."""
    v = v.astype(np.uint64) & np.uint64(0x1FFFFF)
    for shift, mask in ((32, 0x1F00000000FFFF), (16, 0x1F0000FF0000FF), (8, 0x100F00F00F00F00F),
                        (4, 0x10C30C30C30C30C3), (2, 0x1249249249249249)):
        v = (v | (v << np.uint64(shift))) & np.uint64(mask)
    return v


def _compact(v: np.ndarray) -> np.ndarray:
    """The inverse of _spread: every third bit of v gathered."""
    v = v.astype(np.uint64) & np.uint64(0x1249249249249249)
    for shift, mask in ((2, 0x10C30C30C30C30C3), (4, 0x100F00F00F00F00F), (8, 0x1F0000FF0000FF),
                        (16, 0x1F00000000FFFF), (32, 0x1FFFFF)):
        v = (v | (v >> np.uint64(shift))) & np.uint64(mask)
    return v


def morton(ijk: np.ndarray) -> np.ndarray:
    """(n,) uint64 Morton codes of (n, 3) non-negative integer cell coordinates (< 2^20)."""
    ijk = np.asarray(ijk, dtype=np.int64)
    return _spread(ijk[:, 0]) | (_spread(ijk[:, 1]) << np.uint64(1)) | (_spread(ijk[:, 2]) << np.uint64(2))


def demorton(codes: np.ndarray) -> np.ndarray:
    """(n, 3) int64 cell coordinates of Morton codes."""
    c = np.asarray(codes, dtype=np.uint64)
    return np.stack([_compact(c), _compact(c >> np.uint64(1)), _compact(c >> np.uint64(2))], axis=1).astype(np.int64)


class Octree:
    """Full cells of a cube divided ``depth`` times: ``levels`` (n,) uint8 (0 is the whole
    cube) and ``codes`` (n,) uint64 Morton codes at their level, sorted by (level, code), no
    cell inside another and no eight siblings all present (they are merged). Lengths are in
    world units; ``origin`` is the cube's low corner, ``size`` its edge."""

    def __init__(self, origin: Sequence[float], size: float, depth: int,
                 levels: Any = None, codes: Any = None) -> None:
        self.origin = np.asarray(origin, dtype=np.float64).reshape(3)
        self.size = float(size)
        if not (np.isfinite(self.origin).all() and np.isfinite(self.size) and self.size > 0):
            raise ValueError(f"an octree needs a finite origin and size > 0, got {origin}, {size}")
        self.depth = whole_number(depth, "depth", 0, MAX_DEPTH)
        levels = np.zeros(0, np.uint8) if levels is None else np.asarray(levels, dtype=np.uint8).reshape(-1)
        codes = np.zeros(0, np.uint64) if codes is None else np.asarray(codes, dtype=np.uint64).reshape(-1)
        if levels.shape != codes.shape or (len(levels) and levels.max() > self.depth):
            raise ValueError("levels and codes must be equal-length arrays with levels <= depth")
        self.levels, self.codes = _merged(levels, codes, self.depth)

    # ---------------------------------------------------------------- measures
    def __len__(self) -> int:
        return len(self.codes)

    @property
    def cell_size(self) -> np.ndarray:
        """(n,) the edge length of each full cell."""
        return self.size / 2.0 ** self.levels.astype(np.float64)

    @property
    def volume(self) -> float:
        """The volume of the full cells (exact: a sum of powers of two times size^3)."""
        return float(np.sum(self.cell_size ** 3))

    def memory(self, openvdb: bool = False) -> dict:
        """Bytes held by the cells (``octree``: 9 per cell) beside a dense grid of the finest
        cells at one bit each (``dense_bits``) and one byte each (``dense_bytes``); with
        ``openvdb`` also the bytes of the same occupancy as an OpenVDB bool grid
        (``openvdb``, from :meth:`to_volume`, which needs the dense grid once)."""
        cells = 8 ** self.depth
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
        their low faces, open at their high ones; points outside the cube are outside)."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        scale = 2 ** self.depth
        ijk = np.floor((p - self.origin) / self.size * scale)
        inside_cube = np.isfinite(ijk).all(axis=1) & (ijk >= 0).all(axis=1) & (ijk < scale).all(axis=1)
        finest = morton(np.where(inside_cube[:, None], ijk, 0).astype(np.int64))
        found = np.zeros(len(p), bool)
        for level in np.unique(self.levels):
            at = self.codes[self.levels == level]
            code = finest >> np.uint64(3 * (self.depth - int(level)))
            k = np.searchsorted(at, code).clip(max=len(at) - 1)
            found |= at[k] == code
        return found & inside_cube

    # ---------------------------------------------------------------- CSG (same cube)
    def _same_frame(self, other: "Octree") -> None:
        if not isinstance(other, Octree):
            raise TypeError(f"octree CSG takes another Octree, got {type(other).__name__}")
        if not (np.array_equal(self.origin, other.origin) and self.size == other.size and self.depth == other.depth):
            raise ValueError("octree CSG needs both octrees on the same cube and depth "
                             f"(origin {self.origin.tolist()} / {other.origin.tolist()}, size {self.size} / "
                             f"{other.size}, depth {self.depth} / {other.depth})")

    def _with(self, levels: np.ndarray, codes: np.ndarray) -> "Octree":
        return Octree(self.origin, self.size, self.depth, levels, codes)

    def union(self, other: "Octree") -> "Octree":
        """The cells of either (cells inside the other's larger cells dropped, siblings merged)."""
        self._same_frame(other)
        levels = np.concatenate([self.levels, other.levels])
        codes = np.concatenate([self.codes, other.codes])
        keep = ~_covered_by(levels, codes, levels, codes, strict=True)
        return self._with(levels[keep], codes[keep])

    def intersection(self, other: "Octree") -> "Octree":
        """The cells of each that lie in a cell of the other (the smaller of two nested cells)."""
        self._same_frame(other)
        mine = _covered_by(self.levels, self.codes, other.levels, other.codes, strict=False)
        theirs = _covered_by(other.levels, other.codes, self.levels, self.codes, strict=True)
        return self._with(np.concatenate([self.levels[mine], other.levels[theirs]]),
                          np.concatenate([self.codes[mine], other.codes[theirs]]))

    def difference(self, other: "Octree") -> "Octree":
        """This octree's cells outside ``other``: cells holding smaller cells of the other are
        split into their octants until none does, then those inside the other dropped."""
        self._same_frame(other)
        levels, codes = self.levels, self.codes
        for _ in range(self.depth + 1):
            split = _holds_smaller(levels, codes, other.levels, other.codes)
            if not split.any():
                break
            children = (codes[split][:, None] << np.uint64(3)) | np.arange(8, dtype=np.uint64)
            levels = np.concatenate([levels[~split], np.repeat(levels[split] + 1, 8).astype(np.uint8)])
            codes = np.concatenate([codes[~split], children.reshape(-1)])
        keep = ~_covered_by(levels, codes, other.levels, other.codes, strict=False)
        return self._with(levels[keep], codes[keep])

    __or__, __and__, __sub__ = union, intersection, difference

    # ---------------------------------------------------------------- conversion
    def to_dense(self) -> np.ndarray:
        """(2^depth,) * 3 bool occupancy of the finest cells, x-major (``[i, j, k]``)."""
        n = 2 ** self.depth
        if n ** 3 > 2 ** 31:
            raise MemoryError(f"a dense grid of depth {self.depth} holds {n ** 3} cells; use a smaller depth")
        grid = np.zeros((n, n, n), bool)
        corner, size = demorton(self.codes), (2 ** (self.depth - self.levels.astype(np.int64)))
        for span in np.unique(size):  # one slab assignment per cell size
            for c in corner[size == span] * span:
                grid[c[0]:c[0] + span, c[1]:c[1] + span, c[2]:c[2] + span] = True
        return grid

    def to_volume(self):
        """A :class:`shapekit.volume.Volume` occupancy grid (bool) of the finest cells: voxel
        (i, j, k) at the centre of cell (i, j, k)."""
        from .volume import Volume

        h = self.size / 2 ** self.depth
        return Volume.from_dense(self.to_dense(), voxel_size=h, origin=self.origin + h / 2, dtype="bool")

    def __repr__(self) -> str:
        return (f"Octree({len(self)} full cells, depth {self.depth}, cube {self.origin.tolist()} + {self.size}, "
                f"volume {self.volume:.6g})")


# -------------------------------------------------------------------- cell set algebra
def _merged(levels: np.ndarray, codes: np.ndarray, depth: int) -> Tuple[np.ndarray, np.ndarray]:
    """The cells sorted and unique, with every set of eight full siblings replaced by their
    parent, bottom up (a merge can complete the parent's own siblings)."""
    levels, codes = levels.astype(np.uint8), codes.astype(np.uint64)
    for level in range(depth, 0, -1):
        at = levels == level
        mine = np.unique(codes[at])
        parents, counts = np.unique(mine >> np.uint64(3), return_counts=True)
        full = parents[counts == 8]
        if len(full):
            kept = mine[~np.isin(mine >> np.uint64(3), full)]
            levels = np.concatenate([levels[~at], np.full(len(kept), level, np.uint8), np.full(len(full), level - 1, np.uint8)])
            codes = np.concatenate([codes[~at], kept, full])
        else:
            levels, codes = np.concatenate([levels[~at], np.full(len(mine), level, np.uint8)]), np.concatenate([codes[~at], mine])
    order = np.lexsort((codes, levels))
    levels, codes = levels[order], codes[order]
    first = np.ones(len(codes), bool)
    first[1:] = (levels[1:] != levels[:-1]) | (codes[1:] != codes[:-1])
    return levels[first], codes[first]


def _covered_by(levels: np.ndarray, codes: np.ndarray, by_levels: np.ndarray, by_codes: np.ndarray,
                strict: bool) -> np.ndarray:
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
        ancestors = np.unique(by_codes[smaller] >> (np.uint64(3) * (by_levels[smaller].astype(np.uint64) - np.uint64(level))))
        holds[mine] = np.isin(codes[mine], ancestors)
    return holds


# -------------------------------------------------------------------- construction
def _frame(lo: np.ndarray, hi: np.ndarray, padding: float) -> Tuple[np.ndarray, float]:
    size = float(np.max(hi - lo)) * (1 + 2 * padding)
    size = size if size > 0 else 1.0
    return (lo + hi) / 2 - size / 2, size


def from_function(f: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray], origin: Sequence[float], size: float,
                  depth: int, *, lipschitz: Optional[float] = None) -> Octree:
    """The octree of the solid ``f(x, y, z) < 0`` in the cube (``origin``, ``size``), refined
    top down: a cell is full where f is negative at its corners and centre, empty where it is
    positive there, and split otherwise; at ``depth`` its centre decides. With ``lipschitz``
    (a bound on |grad f|; 1 for signed distances) a cell whose centre value exceeds lipschitz
    times its half-diagonal is decided without sampling its corners, and one whose centre is
    within that distance of the surface is always split, so thin parts are not missed. O(cells
    near the surface x 9 evaluations); f is called once per level on whole arrays."""
    tree = Octree(origin, size, depth)
    corners = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float)
    codes = np.zeros(1, np.uint64)
    full_levels, full_codes = [], []
    for level in range(tree.depth + 1):
        h = tree.size / 2 ** level
        low = tree.origin + demorton(codes) * h
        centre = low + h / 2
        c = np.asarray(f(centre[:, 0], centre[:, 1], centre[:, 2]), dtype=np.float64)
        if not np.isfinite(c).all():
            bad = int(np.flatnonzero(~np.isfinite(c))[0])
            raise ValueError(f"f is not finite at {centre[bad].tolist()}")
        if level == tree.depth:
            inside, mixed = c < 0, np.zeros(len(c), bool)
        else:
            pts = (low[:, None, :] + corners * h).reshape(-1, 3)
            v = np.asarray(f(pts[:, 0], pts[:, 1], pts[:, 2]), dtype=np.float64).reshape(-1, 8)
            negative = (v < 0).sum(axis=1) + (c < 0)
            inside, mixed = negative == 9, (negative > 0) & (negative < 9)
            if lipschitz is not None:
                near = np.abs(c) <= float(lipschitz) * h * np.sqrt(3) / 2
                inside, mixed = inside & ~near, mixed | near
        full_levels.append(np.full(int(inside.sum()), level, np.uint8))
        full_codes.append(codes[inside])
        codes = ((codes[mixed][:, None] << np.uint64(3)) | np.arange(8, dtype=np.uint64)).reshape(-1)
        if not len(codes):
            break
    return Octree(tree.origin, tree.size, tree.depth, np.concatenate(full_levels), np.concatenate(full_codes))


def from_mesh(mesh: Any, depth: int, *, padding: float = 0.01) -> Octree:
    """The octree of the solid a closed, outward mesh bounds, in the cube around its bounding
    box (grown by ``padding`` of its size): :func:`from_function` on the mesh's exact signed
    distance (:meth:`shapekit.RayScene.signed_distance`, Lipschitz 1)."""
    from .mesh import as_mesh
    from .rays import RayScene

    mesh = as_mesh(mesh)
    scene = RayScene(mesh)
    origin, size = _frame(mesh.vertices.min(0), mesh.vertices.max(0), padding)

    def distance(x, y, z):
        return scene.signed_distance(np.stack([x, y, z], axis=1))

    return from_function(distance, origin, size, depth, lipschitz=1.0)


def from_points(points: Any, depth: int, *, origin: Optional[Sequence[float]] = None,
                size: Optional[float] = None) -> Octree:
    """The finest cells that hold at least one of the (n, 3) points (merged where eight
    siblings all do), in the given cube or the one around the points."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(p) == 0 or not np.isfinite(p).all():
        raise ValueError("from_points needs at least one point, all finite")
    if origin is None or size is None:
        origin, size = _frame(p.min(0), p.max(0), 1e-9)
    tree = Octree(origin, size, depth)
    scale = 2 ** tree.depth
    ijk = np.floor((p - tree.origin) / tree.size * scale)
    inside = (ijk >= 0).all(axis=1) & (ijk < scale).all(axis=1)
    codes = np.unique(morton(ijk[inside].astype(np.int64)))
    return Octree(tree.origin, tree.size, tree.depth, np.full(len(codes), tree.depth, np.uint8), codes)


def from_volume(volume: Any, depth: Optional[int] = None, *, origin: Optional[Sequence[float]] = None) -> Octree:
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
    return Octree(low, h * 2 ** depth, depth, np.full(len(codes), depth, np.uint8), codes)
