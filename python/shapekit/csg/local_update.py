"""Local re-evaluation of a CSG tree after one of its subtrees changes.

As a function of the edited subtree's solid Y (placed in the root's frame), the root's solid is
``g(Y) = (Y & P) | (Q - Y)`` for two solids that the rest of the tree fixes: ``Q = g(empty)`` and
``P = g(everything)``. Every Boolean on the path from the edited node to the root maps (P, Q)
to a new pair (a union with S: P | S and Q | S, an intersection: P & S and Q & S, a difference
Y - S: P - S and Q - S, and S - Y: S - P and S - Q). Inside a box B around Y only P and Q
inside B matter, and outside B the root is Q. So a plan for one node of one tree keeps Q's
boundary outside B (``ExactSolid.cut``), Q inside B and P inside a larger box; an edit that
keeps the node inside B is then one or two Booleans on those small parts and a join along the
cut (``rejoined``), however large the rest of the tree. Without a symmetric difference on the
path, Q lies in P (or P in Q after an odd number of S - Y steps), so the root inside B is
``(Y & P) | Q`` (or ``Q - (Y - P)``), where what is taken from Y lies strictly inside B: Q's
faces along the cut stay as they are, and the join finds them. The result is
the solid of a fresh evaluation (the same exact volume), triangulated differently along the
box's faces. Its mesh is rounded, cleaned and tested near B only (``ExactOutside.arrays_of``):
Q's faces away from B are made ready once, at the plan's first result."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, List, Optional, Tuple

import numpy as np

from .. import primitives
from ..mesh import Mesh
from .nodes import Node, Operation, Transform, _leaves
from .solid import ExactSolid, _mesh_of

# Margin of a plan's box around the edited subtree's bounding box, as a fraction of its size on
# each axis: room for later edits that move it a little (the common drag) without a new plan.
_BOX_MARGIN = 0.1


class Refused(Exception):
    """A local update that does not apply: the caller evaluates the path instead.
    ``move_the_box``: a plane of the plan's box passed through a vertex (another box may do)."""

    def __init__(self, why: str, move_the_box: bool = False) -> None:
        super().__init__(why)
        self.move_the_box = move_the_box


@dataclass
class Step:
    """One Boolean on the path from the edited node up to the root, in the root's frame: ``op``
    with the other operand ``other``, the edited side on the right (``other op Y``) or left."""

    op: str
    other: ExactSolid
    edited_on_right: bool


@dataclass
class Plan:
    """What a local update of one node of one tree keeps (see the module's docstring)."""

    context: str  # the tree's key with the edited node left out
    placement: np.ndarray  # the edited node's frame in the root's
    lo: np.ndarray
    hi: np.ndarray
    outside: Any  # _cgal ExactOutside: Q's boundary outside the box
    q_inside: ExactSolid  # Q & B
    p_inside: Optional[ExactSolid]  # P in a box around B; None for all of it
    monotone: bool  # Q lies in P (else P in Q)


def placement_of(root: Node, path: Tuple[int, ...]) -> np.ndarray:
    """The frame of the node at ``path`` in the root's: the product of the transforms above it."""
    placement = np.eye(4)
    node = root
    for index in path:
        if isinstance(node, Transform):
            placement = placement @ node.matrix
        node = node.children()[index]
    return placement


def path_steps(
    root: Node,
    path: Tuple[int, ...],
    solid: Callable[[Node], ExactSolid],
    fold_prefix: Callable[[Operation, int], ExactSolid],
) -> List[Step]:
    """The Booleans on the path from the node at ``path`` up to the root, bottom-up, each other
    operand placed in the root's frame. ``solid(node)`` is a node's exact solid,
    ``fold_prefix(node, k)`` the fold of a many-operand node's first k operands."""
    placement = np.eye(4)  # of the node being passed, as placement_of gives it
    steps: List[Step] = []
    node = root
    for index in path:
        if isinstance(node, Transform):
            placement = placement @ node.matrix
        else:
            assert isinstance(node, Operation)
            here: List[Step] = []
            if index > 0:
                here.append(Step(node.op, _placed(fold_prefix(node, index), placement), edited_on_right=True))
            for later in node.operands[index + 1 :]:
                here.append(Step(node.op, _placed(solid(later), placement), edited_on_right=False))
            steps[:0] = here  # the steps below come first
        node = node.children()[index]
    return steps


def _placed(solid: ExactSolid, placement: np.ndarray) -> ExactSolid:
    """The solid moved into the root's frame (as it is where no transform lies above it)."""
    return solid if np.array_equal(placement, np.eye(4)) else solid.transformed(placement)


def _step(step: Step, q: ExactSolid, engine: str) -> ExactSolid:
    """The step applied to Q."""
    if step.op == "difference" and step.edited_on_right:
        return step.other.boolean(q, "difference", engine)
    return q.boolean(step.other, step.op, engine)


def _step_inside(step: Step, p: Optional[ExactSolid], box: ExactSolid, engine: str) -> Optional[ExactSolid]:
    """The step applied to P & B (None: all of B), its other operand clipped to the box."""
    if p is None and step.op == "union":
        return None
    clipped = step.other.boolean(box, "intersection", engine)
    if p is None:
        p = box
    if step.op == "difference" and step.edited_on_right:
        return clipped.boolean(p, "difference", engine)
    return p.boolean(clipped, step.op, engine)


def build_plan(
    context: str, steps: List[Step], placement: np.ndarray, lo: np.ndarray, hi: np.ndarray, engine: str
) -> Plan:
    """The plan for the box (lo, hi): Q from the steps, cut by the box, and P inside a box
    around it (so that P's faces stay off the cut). Raises Refused for a symmetric difference on
    the path, or where a plane of the box passes through a vertex of Q (``move_the_box``) or the
    cut fails otherwise."""
    if any(step.op == "symmetric_difference" for step in steps):
        raise Refused("a symmetric difference on the edited path")
    pad = _BOX_MARGIN * (hi - lo)
    around = ExactSolid(_box_mesh(lo - pad, hi + pad), check=False, name="box")
    q, p = ExactSolid(), None
    try:  # a Boolean refused (engine "corefine", solids touching) or the cut refused (InvalidInput)
        for step in steps:
            q, p = _step(step, q, engine), _step_inside(step, p, around, engine)
        q_inside, outside = q._solid.cut(lo.tolist(), hi.tolist())
    except ValueError as error:
        raise Refused(str(error), move_the_box="passes through vertex" in str(error)) from error
    flips = sum(step.op == "difference" and step.edited_on_right for step in steps)
    return Plan(context, placement, lo, hi, outside, ExactSolid._wrap(q_inside), p, monotone=flips % 2 == 0)


def evaluate(plan: Plan, edited: ExactSolid, engine: str) -> ExactSolid:
    """The root's solid for the edited node's solid ``edited`` (in its own frame), which must lie
    strictly inside the plan's box once placed: the part inside the box from Y, P and Q, joined
    to Q's boundary outside it. Raises Refused where a Boolean inside the box or the join
    refuses (InvalidInput: with engine "corefine", solids touching there; a join that does not
    close up): the path then decides, and raises what it raises."""
    y = _placed(edited, plan.placement)
    q, p = plan.q_inside, plan.p_inside
    try:
        if plan.monotone:  # Q in P: (Y & P) | (Q - Y) = (Y & P) | Q
            inside = y if p is None else y.boolean(p, "intersection", engine)
            if not q.is_empty:
                inside = inside.boolean(q, "union", engine)
        else:  # P in Q: (Y & P) | (Q - Y) = Q - (Y - P)
            removed = y if p is None or p.is_empty else y.boolean(p, "difference", engine)
            inside = q.boolean(removed, "difference", engine)
        return ExactSolid._wrap(plan.outside.rejoined(inside._solid))
    except ValueError as error:
        raise Refused(str(error)) from error


def to_mesh(plan: Optional[Plan], solid: ExactSolid) -> Mesh:
    """The root solid's Mesh; for a result of ``evaluate(plan, ...)``, the outside part's faces
    away from the box as rounded, cleaned and tested once for the plan, and only the rest
    rounded, cleaned and tested again (``ExactOutside.arrays_of``)."""
    if plan is None:
        return solid.to_mesh()
    return _mesh_of(plan.outside.arrays_of(solid._solid))


def bounds(node: Node, placement: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """A box holding the node's solid placed by ``placement``: that of its leaves' meshes (a
    Boolean's solid lies within its operands')."""
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for leaf, matrix in _leaves(node, placement):
        v = leaf.mesh().vertices @ matrix[:3, :3].T + matrix[:3, 3]
        lo, hi = np.minimum(lo, v.min(axis=0)), np.maximum(hi, v.max(axis=0))
    return lo, hi


def fits(plan: Plan, lo: np.ndarray, hi: np.ndarray) -> bool:
    """Whether a solid with bounds (lo, hi) lies strictly inside the plan's box, with room for
    the rounding of the placed leaves' coordinates that the bounds were taken from."""
    slack = 1e-9 * float(np.max(plan.hi - plan.lo))
    return bool(np.all(lo > plan.lo + slack) and np.all(hi < plan.hi - slack))


def plan_box(lo: np.ndarray, hi: np.ndarray, attempt: int) -> Tuple[np.ndarray, np.ndarray]:
    """The box of a new plan around bounds (lo, hi): widened by _BOX_MARGIN of their size, and a
    little more on each attempt (a plane through a vertex refuses the cut)."""
    size = np.maximum(hi - lo, 1e-9 * max(1.0, float(np.max(np.abs(hi)))))
    margin = size * (_BOX_MARGIN + 1e-7 * attempt * (1 + np.arange(3)))
    return lo - margin, hi + margin


def _box_mesh(lo: np.ndarray, hi: np.ndarray) -> Mesh:
    unit = primitives.box(size=1.0, center=(0.5, 0.5, 0.5))  # corners at 0 and 1
    return Mesh(np.where(unit.vertices > 0.5, hi, lo), unit.faces)
