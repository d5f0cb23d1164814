"""The mesh topology report: :class:`Topology` and :func:`topology_differences`.

The exact definitions of every field are given in
:mod:`shapekit.reference.topology`, whose plain-numpy implementation is the
contract that the C++ core mirrors.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

if TYPE_CHECKING:
    from .reference.topology import Report

__all__ = ["Topology", "topology_differences"]


def _ro(a: Any, dtype: Any, shape: Optional[Tuple[int, ...]] = None) -> np.ndarray:
    arr = np.array(a, dtype=dtype, copy=True)
    if shape is not None:
        arr = arr.reshape(shape)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Topology:
    """Topology and basic geometry of a polygon mesh *as stored*.

    Instances are immutable (arrays are read-only copies).  ``==`` compares
    all fields exactly (boundary loops up to rotation/reversal, see
    :func:`topology_differences`); use :func:`topology_differences` for a
    tolerant comparison with readable output.  ``str(t)`` gives
    :meth:`table`.
    """

    n_vertices: int
    """Number of stored vertices, including unreferenced ones."""
    n_edges: int
    """Number of distinct undirected edges ``{u, v}``, ``u != v``."""
    n_faces: int
    """Number of faces (polygons as stored, degenerate ones included)."""
    n_unreferenced_vertices: int
    """Vertices used by no face corner."""
    n_boundary_edges: int
    """Edges with exactly one incident half-edge."""
    n_boundary_loops: int
    """Connected components of the graph formed by the boundary edges."""
    boundary_loops: List[np.ndarray]
    """One int64 vertex-index array per boundary component, in walking order,
    without repeating the first vertex at the end (see the reference module
    for the walking rule)."""
    n_components: int
    """Connected components of faces, two faces being connected when they
    share a vertex.  Unreferenced vertices form no component."""
    euler_characteristic: int
    """``V_referenced - E + F`` (unreferenced vertices excluded)."""
    genus: Optional[int]
    """Sum over components of ``(2 - chi_c - b_c) / 2``; ``None`` unless the
    mesh is edge-manifold, vertex-manifold and orientable and every face has at
    least 3 distinct vertices."""
    is_closed: bool
    """``n_boundary_edges == 0 and n_faces > 0``, and every face has at least 3
    distinct vertices (a face collapsed to a point or a segment bounds nothing)."""
    is_edge_manifold: bool
    """No edge has more than two incident half-edges."""
    is_vertex_manifold: bool
    """No referenced vertex is a pinch (its corners form one fan)."""
    nonmanifold_edges: np.ndarray
    """int64 ``(k, 2)``: edges with more than two incident half-edges, each
    row ``(u, v)`` with ``u < v``, rows sorted lexicographically."""
    nonmanifold_vertices: np.ndarray
    """int64 ``(p,)`` sorted: pinch vertices."""
    is_orientable: bool
    """Faces can be flipped per component so that every edge with two
    half-edges is used in opposite directions (edges with more are ignored)."""
    is_consistently_oriented: bool
    """No edge with two half-edges has both in the same direction."""
    signed_volume: Optional[float]
    """Signed enclosed volume (length units cubed; positive for outward
    winding, counter-clockwise seen from outside); ``None`` unless closed."""
    area: float
    """Total surface area (length units squared), fan-triangulating each
    face from its first corner."""
    bbox: np.ndarray
    """float64 ``(2, 3)``: row 0 the minimum, row 1 the maximum over all
    stored vertices; zeros when there are no vertices."""

    def __post_init__(self) -> None:
        s = object.__setattr__
        for name in (
            "n_vertices",
            "n_edges",
            "n_faces",
            "n_unreferenced_vertices",
            "n_boundary_edges",
            "n_boundary_loops",
            "n_components",
            "euler_characteristic",
        ):
            s(self, name, int(getattr(self, name)))
        for name in (
            "is_closed",
            "is_edge_manifold",
            "is_vertex_manifold",
            "is_orientable",
            "is_consistently_oriented",
        ):
            s(self, name, bool(getattr(self, name)))
        s(self, "genus", None if self.genus is None else int(self.genus))
        s(self, "signed_volume", None if self.signed_volume is None else float(self.signed_volume))
        s(self, "area", float(self.area))
        s(self, "boundary_loops", [_ro(loop, np.int64, (-1,)) for loop in self.boundary_loops])
        s(self, "nonmanifold_edges", _ro(self.nonmanifold_edges, np.int64, (-1, 2)))
        s(self, "nonmanifold_vertices", _ro(self.nonmanifold_vertices, np.int64, (-1,)))
        s(self, "bbox", _ro(self.bbox, np.float64, (2, 3)))

    @classmethod
    def from_report(cls, report: Any) -> "Topology":
        """The Topology of anything with its fields as attributes: the C++ report
        (``shapekit._core.topology.report``) or another Topology."""
        return cls(**{f.name: getattr(report, f.name) for f in dataclasses.fields(cls)})

    # ------------------------------------------------------------------ output

    def to_dict(self) -> Dict[str, Any]:
        """JSON-friendly dict: arrays become (nested) lists, field order kept."""
        out = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name == "boundary_loops":
                v = [loop.tolist() for loop in v]
            elif isinstance(v, np.ndarray):
                v = v.tolist()
            out[f.name] = v
        return out

    def table(self, max_items: int = 5) -> str:
        """A readable two-column table; arrays are summarised as their count
        and the first ``max_items`` entries."""
        rows = []
        for f in dataclasses.fields(self):
            rows.append((f.name, _summary(f.name, getattr(self, f.name), max_items)))
        width = max(len(r[0]) for r in rows)
        return "\n".join(f"{k.ljust(width)}  {v}" for k, v in rows)

    def __str__(self) -> str:
        return self.table()

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Topology):
            return NotImplemented
        return not topology_differences(self, other, rtol=0.0, atol=0.0)

    __hash__ = None  # type: ignore[assignment]  # equal reports compare by value: unhashable


def _fmt_float(x: Optional[float]) -> str:
    return "None" if x is None else f"{x:.9g}"


def _summary(name: str, v: Any, k: int) -> str:
    if name == "boundary_loops":
        if not v:
            return "0 loops"
        lens = [len(loop) for loop in v]
        first = "; ".join(_list_summary(loop.tolist(), k) for loop in v[:k])
        return f"{len(v)} loops, lengths {_list_summary(lens, k)}: {first}{'; ...' if len(v) > k else ''}"
    if name == "nonmanifold_edges":
        rows = [f"({a}, {b})" for a, b in v[:k].tolist()]
        return f"{len(v)}" + (f": {', '.join(rows)}" if rows else "") + (", ..." if len(v) > k else "")
    if name == "nonmanifold_vertices":
        return f"{len(v)}" + (f": {_list_summary(v.tolist(), k)}" if len(v) else "")
    if name == "bbox":
        lo = ", ".join(_fmt_float(x) for x in v[0])
        hi = ", ".join(_fmt_float(x) for x in v[1])
        return f"min ({lo})  max ({hi})"
    if isinstance(v, float) or name == "signed_volume":
        return _fmt_float(v)
    return str(v)


def _list_summary(items: Sequence[Any], k: int) -> str:
    return "[" + ", ".join(str(x) for x in items[:k]) + (", ..." if len(items) > k else "") + "]"


# ---------------------------------------------------------------------- compare


def _canonical_cycle(loop: Iterable[int]) -> Tuple[int, ...]:
    """Canonical form of a cyclic sequence up to rotation and reversal."""
    seq = [int(x) for x in loop]
    if not seq:
        return ()
    n = len(seq)
    m = min(seq)
    best: Optional[Tuple[int, ...]] = None
    rev = seq[::-1]
    for s in (seq, rev):
        for j in range(n):
            if s[j] == m:
                cand = tuple(s[j:] + s[:j])
                if best is None or cand < best:
                    best = cand
    assert best is not None  # m occurs in seq
    return best


def _close(x: float, y: float, rtol: float, atol: float) -> bool:
    return x == y or abs(x - y) <= atol + rtol * max(abs(x), abs(y))  # x == y: equal infinities


def _rows_summary(rows: Iterable[Any], k: int = 5) -> str:
    rows = sorted(rows)
    s = ", ".join(str(r) for r in rows[:k])
    return f"{len(rows)} [{s}{', ...' if len(rows) > k else ''}]"


def _set_differences(name: str, xs: Sequence[Any], ys: Sequence[Any], la: str, lb: str, what: str) -> str:
    """One line saying how two listings differ: counts, entries only in either, or order alone."""
    sx, sy = set(xs), set(ys)
    msg = f"{name}: {len(xs)} in {la}, {len(ys)} in {lb}"
    if sx - sy:
        msg += f"; only in {la}: {_rows_summary(sx - sy)}"
    if sy - sx:
        msg += f"; only in {lb}: {_rows_summary(sy - sx)}"
    if sx == sy:
        msg += f"; same {what} but different order"
    return msg


def topology_differences(
    a: Union[Topology, Report],
    b: Union[Topology, Report],
    rtol: float = 1e-9,
    atol: float = 1e-12,
    labels: Tuple[str, str] = ("a", "b"),
) -> List[str]:
    """Human-readable differences between two :class:`Topology` reports (or the reference's
    :class:`shapekit.reference.topology.Report`).

    Integers, booleans, ``genus`` and the index arrays are compared exactly;
    ``boundary_loops`` as multisets of cyclic sequences (equal up to rotation
    and reversal); ``signed_volume``, ``area`` and ``bbox`` with
    ``|x - y| <= atol + rtol * max(|x|, |y|)``.  Returns an empty list when
    the reports agree.  ``labels`` names the two sides in the messages.
    """
    la, lb = labels
    diffs = []
    for f in dataclasses.fields(Topology):
        name = f.name
        x, y = getattr(a, name), getattr(b, name)
        if name == "boundary_loops":
            cx = sorted(_canonical_cycle(l) for l in x)
            cy = sorted(_canonical_cycle(l) for l in y)
            if cx != cy:
                from collections import Counter

                ca, cb = Counter(cx), Counter(cy)
                only_a = list((ca - cb).elements())
                only_b = list((cb - ca).elements())
                parts = [f"{name}: {len(x)} loops in {la}, {len(y)} in {lb}"]
                if only_a:
                    parts.append(f"{len(only_a)} only in {la} (first: {_list_summary(list(only_a[0]), 8)})")
                if only_b:
                    parts.append(f"{len(only_b)} only in {lb} (first: {_list_summary(list(only_b[0]), 8)})")
                diffs.append("; ".join(parts))
        elif name == "nonmanifold_edges":
            if x.shape != y.shape or not np.array_equal(x, y):
                diffs.append(
                    _set_differences(name, list(map(tuple, x.tolist())), list(map(tuple, y.tolist())), la, lb, "edges")
                )
        elif name == "nonmanifold_vertices":
            if x.shape != y.shape or not np.array_equal(x, y):
                diffs.append(_set_differences(name, x.tolist(), y.tolist(), la, lb, "vertices"))
        elif name == "bbox":
            bad = [(i, j) for i in range(2) for j in range(3) if not _close(float(x[i, j]), float(y[i, j]), rtol, atol)]
            if bad:
                i, j = bad[0]
                diffs.append(
                    f"bbox: {la} {x.tolist()} != {lb} {y.tolist()} (first at [{i}, {j}]: {x[i, j]!r} vs {y[i, j]!r})"
                )
        elif name in ("signed_volume", "area"):
            if x is None or y is None:
                if (x is None) != (y is None):
                    diffs.append(f"{name}: {la} {_fmt_float(x)} != {lb} {_fmt_float(y)}")
            elif not (_close(x, y, rtol, atol) or (math.isnan(x) and math.isnan(y))):
                diffs.append(f"{name}: {la} {x!r} != {lb} {y!r} (difference {x - y:.3g})")
        else:
            if x != y:
                diffs.append(f"{name}: {la} {x} != {lb} {y}")
    return diffs
