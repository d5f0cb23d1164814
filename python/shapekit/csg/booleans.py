"""The Boolean operations on meshes: two operands in one call to the extension, more folded
left as exact solids."""

from __future__ import annotations

import warnings
from typing import Optional, Sequence

from .. import _checks
from .._progress import operation
from .._types import ProgressCallback, SelfIntersecting
from ..mesh import Mesh
from .operands import (
    _cgal_csg,
    _engine,
    _known_valid,
    _points_digest,
    _record_valid,
    _self_intersecting,
    _triangle_mesh,
)
from .reports import _cleaned
from .solid import ExactSolid


def _boolean(
    op: str,
    meshes: Sequence[Mesh],
    engine: str,
    check: bool,
    self_intersecting: SelfIntersecting,
    progress: Optional[ProgressCallback],
) -> Mesh:
    if len(meshes) < 2:
        raise ValueError(f"{op} needs at least two meshes, got {len(meshes)}")
    names = ["operand a", "operand b"] + [f"operand {i}" for i in range(2, len(meshes))]
    meshes = [_triangle_mesh(m, n) for m, n in zip(meshes, names)]
    engine = _engine(engine)
    _self_intersecting(self_intersecting)
    with operation(progress) as stages:
        if len(meshes) == 2:
            a, b = meshes
            digest_a, digest_b = (_points_digest(m) if check else None for m in meshes)
            stages.stage(0.0, 0.9)  # the checks, the corefinement and the cleaning; then the Mesh
            points, (offsets, indices), clean = _cgal_csg(f"shapekit.csg.{op}").boolean(
                a.vertices,
                a.face_offsets,
                a.face_indices,
                b.vertices,
                b.face_offsets,
                b.face_indices,
                op,
                engine,
                check,
                self_intersecting,
                known_valid_a=_known_valid(a, digest_a),
                known_valid_b=_known_valid(b, digest_b),
            )
            stages.stage(0.9, 1.0)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # a non-manifold (touching) result is split, as documented
                mesh = Mesh._from_arrays(points, offsets, indices)
            if self_intersecting == "refuse":  # autorefined operands were not valid as given
                _record_valid(a, digest_a)
                _record_valid(b, digest_b)
            if clean[4]:
                _record_valid(mesh, _points_digest(mesh))
            return _checks.csg.boolean(op, a, b, _cleaned(mesh, clean))
        # Many operands: fold left, exact between steps (no rounding, no re-checking results).
        # Each step's first 30 % checks its operand (the first step's, both), the rest folds it in.
        span = 0.9 / (len(meshes) - 1)
        stages.stage(0.0, 0.15 * span)
        solid = ExactSolid(meshes[0], check=check, name=names[0], self_intersecting=self_intersecting)
        for i, (mesh, name) in enumerate(zip(meshes[1:], names[1:])):
            stages.stage(span * (i + 0.15 if i == 0 else i), span * (i + 0.3))
            operand = ExactSolid(mesh, check=check, name=name, self_intersecting=self_intersecting)
            stages.stage(span * (i + 0.3), span * (i + 1))
            solid = solid.boolean(operand, op, engine)
        stages.stage(0.9, 1.0)
        return solid.to_mesh()


def union(
    *meshes: Mesh,
    engine: str = "auto",
    check: bool = True,
    self_intersecting: SelfIntersecting = "refuse",
    progress: Optional[ProgressCallback] = None,
) -> Mesh:
    """A ∪ B (∪ C ...) of closed triangle meshes, as a new triangle Mesh.

    Exact (CGAL's exact kernel), rounded to float64 at the end. ``engine``: "corefine" (PMP
    corefinement; refuses results that are not 2-manifold), "nef" (Nef polyhedra, regularised;
    any closed operands, non-manifold results split by the Mesh) or "auto" (corefinement,
    falling back to Nef). Each operand is checked first (``check=False`` skips the costly
    checks but still refuses open, degenerate and flat operands, which crash CGAL): closed,
    consistently oriented, no degenerate faces, no self-intersections, bounds a volume,
    outward; ValueError names the operand, the check and its faces ("operand b is not closed:
    3 boundary edges (faces 0, 4, 7)"). A Mesh that passed them before with the same vertex
    coordinates (an operand of an earlier checked call, an :class:`ExactSolid` built from it,
    or the clean result of a checked union, difference or intersection of two meshes) gets only
    the cheap ones again, so chains of Booleans check each result once. ``self_intersecting``:
    "refuse" (the default: an operand whose triangles cross is an error naming the face pairs,
    since a broken mesh would otherwise pass unnoticed) or "autorefine": the crossings are
    resolved exactly into the boundary of the union of the volumes the operand's shells bound (CGAL's autorefinement splits the triangles
    along the intersection curves and drops the patches inside another shell; two overlapping
    boxes in one mesh become their union), tested even with ``check=False``; ValueError names the
    crossing faces where that union has no 2-manifold boundary (more than two sheets along one
    curve, shells touching at a point, coplanar sheets of opposite orientation, a shell nested in
    another with the same orientation). More than two operands fold left keeping exact
    coordinates between steps. Faces of two operands that overlap nearly but not exactly in
    one plane (each one's corners within the sliver tolerance, see below, of the other's plane, as
    faces meant to be shared end up once a rotation is rounded) are first moved onto one
    exact plane, by at most four times that tolerance: the exact result would otherwise keep
    walls about 1e-16 thick between them, which no rounding can represent. Such planes cost
    exact rational arithmetic (seconds for a few thousand triangles in them); meshes without
    them pay a pass over their flat regions. The output is clean: once rounded to float64, each closed
    2-manifold shell loses its degenerate and sliver triangles (an edge or a height below
    :data:`SLIVER_TOLERANCE` = 1e-10 times the bounding-box diagonal), judged on the float64
    coordinates and again rounded to float32, by collapsing short edges and flipping the long
    edge of caps where the link condition holds and no triangle turns over; vertices keep their
    rounded exact positions, so the surface moves by less than the tolerance (less than float32's
    spacing where only float32 rounding needed it); then it is tested free of self-intersections
    with exact predicates, in full as float32 and around the changed faces as float64 (in full
    where float32 found any; not with ``check=False``). So a result saved
    as PLY or OBJ (float64) or binary STL (float32) loads back, welded, closed and manifold
    (float32 excepted where two sheets of the surface are closer than its spacing, which no
    cleaning can keep apart; non-manifold Nef results are not cleaned); :func:`check` with
    ``strict=False`` reports what a mesh has. The result's ``report`` is a :class:`CleanReport`,
    and a :class:`CleanOutputWarning` says when cleaning left anything. The GIL is released
    during the computation. ``progress``: a callable taking the fraction done (0 to 1), called
    from this thread at most every 0.1 s during the operands' checks (counted in faces tested)
    and the corefinement (the Nef engine reports no fractions); returning False cancels with
    :class:`shapekit.errors.Cancelled`."""
    return _boolean("union", meshes, engine, check, self_intersecting, progress)


def difference(
    *meshes: Mesh,
    engine: str = "auto",
    check: bool = True,
    self_intersecting: SelfIntersecting = "refuse",
    progress: Optional[ProgressCallback] = None,
) -> Mesh:
    """A − B (− C ...), as :func:`union`."""
    return _boolean("difference", meshes, engine, check, self_intersecting, progress)


def intersection(
    *meshes: Mesh,
    engine: str = "auto",
    check: bool = True,
    self_intersecting: SelfIntersecting = "refuse",
    progress: Optional[ProgressCallback] = None,
) -> Mesh:
    """A ∩ B (∩ C ...), as :func:`union`."""
    return _boolean("intersection", meshes, engine, check, self_intersecting, progress)


def symmetric_difference(
    *meshes: Mesh,
    engine: str = "auto",
    check: bool = True,
    self_intersecting: SelfIntersecting = "refuse",
    progress: Optional[ProgressCallback] = None,
) -> Mesh:
    """A △ B = (A − B) ∪ (B − A), as :func:`union`. The two halves touch along the operands'
    intersection curves, so the boundary is not a 2-manifold there: corefinement returns them
    as two closed shells with separate vertices (each closed and manifold, touching along the
    curves); Nef returns one surface whose touching vertices the Mesh splits."""
    return _boolean("symmetric_difference", meshes, engine, check, self_intersecting, progress)
