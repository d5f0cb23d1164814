"""The CSG tree: cached evaluation, edits and undo, ray casting without meshing, JSON."""

from __future__ import annotations

import json
from collections import OrderedDict
from typing import Any, Callable, Dict, Hashable, List, Optional, Tuple, TypeVar, cast

import numpy as np

from .. import volume
from .._files import write_bytes
from .._types import PathLike, SelfIntersecting
from ..mesh import Mesh
from ..rays import RayScene
from ..transform import apply_to_mesh
from . import local_update
from .nodes import Node, Operation, Primitive, Transform, _digest, _leaves
from .operands import _engine, _self_intersecting
from .solid import ExactSolid

_Value = TypeVar("_Value")
_Path = Tuple[int, ...]
_SEVERAL = (-1,)  # stands for edits at more than one place since the last evaluation

# With local_updates=None an edit is applied locally once the tree's solid has this many
# faces: below it recomputing the path costs about as much, and gives the fresh evaluation's
# arrays. Plans (local_update.Plan) kept at most: one per node being edited.
_LOCAL_FACES = 20_000
_PLANS = 2
# Faces (of exact solids and meshes) the cache holds at most, beside its count of entries: a
# long drag makes a root result as large as the whole solid at every step.
_CACHE_FACES = 10_000_000

# Inside a Boolean's solid, from boolean (N,) arrays of inside its operands.
_INSIDE: Dict[str, Callable[[np.ndarray, np.ndarray], np.ndarray]] = {
    "union": lambda a, b: a | b,
    "intersection": lambda a, b: a & b,
    "difference": lambda a, b: a & ~b,
    "symmetric_difference": lambda a, b: a ^ b,
}


class Tree:
    """A CSG tree with a result cache and undo.

    ``evaluate(engine)`` computes the root's solid bottom-up; each node's result is cached
    under (engine, the node's content hash), so after an edit only the nodes whose content
    changed — the edited node and its ancestors — are recomputed (``last_evaluations`` counts
    them). The cache holds up to ``cache_size`` results and 10 million faces, dropping the least
    recently used ones of nodes no longer in the tree first (past roots, each as large as the
    whole solid, and past versions of edited nodes). Edits (:meth:`replace`) build a new root
    sharing the unchanged subtrees and push the old root on a history that :meth:`undo` pops.
    Engines: "exact" (CGAL, auto engine, exact coordinates kept between nodes), "corefine",
    "nef", and "levelset" (OpenVDB level sets of ``voxel_size``: approximate and fast);
    :meth:`ray_cast` renders the tree without meshing.
    ``self_intersecting`` of :meth:`evaluate` reads every leaf as the Boolean functions read
    their operands ("refuse", or "autorefine": a leaf whose triangles cross is the union of its
    shells); results are cached per mode.

    ``local_updates``: after an edit of one node (one :meth:`replace` since the last evaluation,
    or several at the same place), the exact engines recompute the root only inside a box
    around that node and join the result to the rest of the solid, kept from a plan made at the
    node's second edit in a row (shapekit.csg.local_update), instead of recomputing the path up
    to the root: the same solid (the same exact volume), triangulated differently along the
    box's faces. Later edits that keep the node inside the box (10 % beyond its bounds) reuse
    the plan, as dragging a part does; their meshes round, clean and test only the triangles near
    the box, the others kept from the plan's first result, cleaned and tested once (the same
    guarantees as a fresh mesh, cleaned differently near the box). None (the default): for solids
    of 20,000 faces and more, where it pays; True: always; False: never (every result is then
    the fresh evaluation's mesh, array for array). An edit under a symmetric difference, or
    whose cut or join does not close up, is evaluated along its path."""

    def __init__(self, root: Node, cache_size: int = 512, local_updates: Optional[bool] = None) -> None:
        if not isinstance(root, Node):
            raise TypeError(f"root must be a csg Node, got {type(root).__name__}")
        self.root = root
        self.history: List[Node] = []
        self._cache: "OrderedDict[Tuple[Hashable, ...], Any]" = OrderedDict()
        self._cache_size = int(cache_size)
        self._cached_faces = 0
        self.last_evaluations = 0
        self._keys: Dict[int, str] = {}
        self.local_updates = local_updates
        self._edited: Optional[_Path] = None  # where the tree changed since the last evaluation
        self._edited_before: Optional[_Path] = None  # where it had changed before that evaluation
        self._plans: "OrderedDict[Tuple[Hashable, ...], local_update.Plan]" = OrderedDict()
        self._last_faces = 0  # of the last root solid evaluated

    # ---------------------------------------------------------------- edits
    def find(self, name: str) -> _Path:
        """The child-index path from the root to the node called ``name`` (KeyError if none)."""

        def search(node: Node, path: _Path) -> Optional[_Path]:
            if node.name == name:
                return path
            for i, child in enumerate(node.children()):
                found = search(child, path + (i,))
                if found is not None:
                    return found
            return None

        path = search(self.root, ())
        if path is None:
            raise KeyError(f"no node named {name!r} in the tree")
        return path

    def node(self, where: Any) -> Node:
        """The node at a path (tuple of child indices) or with a name."""
        node = self.root
        for i in self.find(where) if isinstance(where, str) else where:
            node = node.children()[i]
        return node

    def replace(self, where: Any, new: Node) -> None:
        """Replace the node at ``where`` (a name or a path) with ``new``; undoable. Only the path
        from it to the root is rebuilt; every other subtree is shared with the old tree."""
        path = self.find(where) if isinstance(where, str) else tuple(where)
        if new.name is None:
            new.name = self.node(path).name

        def rebuild(node: Node, rest: _Path) -> Node:
            if not rest:
                return new
            children = list(node.children())
            children[rest[0]] = rebuild(children[rest[0]], rest[1:])
            return node.with_children(children)

        self.history.append(self.root)
        self.root = rebuild(self.root, path)
        self._edited = path if self._edited in (None, path) else _SEVERAL

    def undo(self) -> None:
        """Go back to the tree before the last :meth:`replace` (its results stay cached unless the
        cache dropped them to stay within its bounds)."""
        if not self.history:
            raise IndexError("nothing to undo")
        self.root = self.history.pop()
        self._edited = _SEVERAL

    # ---------------------------------------------------------------- evaluation
    def _key(self, node: Node) -> str:
        """node.key, each node's computed once per evaluation (a leaf's hash reads its arrays)."""
        k = self._keys.get(id(node))
        if k is None:
            k = self._keys[id(node)] = node._combine([self._key(c) for c in node.children()])
        return k

    def _cached(self, key: Tuple[Hashable, ...], compute: Callable[[], _Value], count: bool = True) -> _Value:
        if key in self._cache:
            self._cache.move_to_end(key)
            return cast(_Value, self._cache[key])
        value = compute()
        self.last_evaluations += count
        self._cache[key] = value
        self._cached_faces += _faces_of(value)
        self._evict(keep=key)
        return value

    def _evict(self, keep: Tuple[Hashable, ...]) -> None:
        """Drops the least recently used results while the cache holds more than cache_size of
        them or _CACHE_FACES faces: first those of nodes that are not in the current tree (past
        roots and edited nodes), then the current tree's; never ``keep``. O(cache)."""

        def full() -> bool:
            return len(self._cache) > self._cache_size or self._cached_faces > _CACHE_FACES

        if not full():
            return
        current = set(self._keys.values())
        order = [k for k in self._cache if k[-1] not in current] + [k for k in self._cache if k[-1] in current]
        for key in order:
            if not full():
                break
            if key != keep:
                self._cached_faces -= _faces_of(self._cache.pop(key))

    def _exact(self, node: Node, engine: str, mode: str) -> ExactSolid:
        def compute() -> ExactSolid:
            if isinstance(node, Primitive):
                return ExactSolid(node.mesh(), name=f"leaf {node.name or node.kind}", self_intersecting=mode)
            if isinstance(node, Transform):
                return self._exact(node.child, engine, mode).transformed(node.matrix)
            assert isinstance(node, Operation)
            # The fold's partial results are cached too, each under the key of the node of the
            # operands so far: an edit of operand k of a many-operand node redoes the fold from k on.
            result = self._fold(node, len(node.operands) - 1, engine, mode)
            return result.boolean(self._exact(node.operands[-1], engine, mode), node.op, engine)

        return self._cached((engine, mode, self._key(node)), compute)

    def _fold(self, node: Operation, k: int, engine: str, mode: str) -> ExactSolid:
        """The node's op folded over its first k operands. The partial folds are cached too, each
        under the key of the node of the operands so far: an edit of operand k of a many-operand
        node redoes the fold from k on."""
        keys = [self._key(c) for c in node.operands[:k]]
        result = self._exact(node.operands[0], engine, mode)
        for j in range(1, k):
            key = (engine, mode, _digest(b"operation", node.op.encode(), *(x.encode() for x in keys[: j + 1])))
            step = lambda a=result, b=node.operands[j]: a.boolean(self._exact(b, engine, mode), node.op, engine)  # noqa: E731
            result = self._cached(key, step, count=False)
        return result

    def _root_exact(self, engine: str, mode: str) -> Tuple[ExactSolid, Optional[local_update.Plan]]:
        """The root's solid: cached, or after an edit of one node applied locally where that is
        wanted (see :meth:`evaluate`), or evaluated along the edited path; with the local plan
        that made it, if one did."""
        key = (engine, mode, self._key(self.root))
        edited, self._edited = self._edited, None
        again = edited == self._edited_before
        if edited is not None:
            self._edited_before = edited
        wanted = self.local_updates if self.local_updates is not None else self._last_faces >= _LOCAL_FACES
        plan = None
        if key not in self._cache and edited not in (None, _SEVERAL, ()) and engine != "nef" and wanted:
            assert edited is not None
            local = self._locally(edited, engine, mode, again)
            if local is not None:
                solid, plan = local
                self._cached(key, lambda: solid)
        result = self._exact(self.root, engine, mode)
        self._last_faces = result.n_faces
        return result, plan

    def _locally(
        self, path: _Path, engine: str, mode: str, again: bool
    ) -> Optional[Tuple[ExactSolid, local_update.Plan]]:
        """The root's solid after an edit of the node at ``path`` by local_update, and the plan
        kept for that node that made it; None where there is none yet (it is made at the node's
        second edit in a row, ``again``: a plan costs about what evaluating the path does, so a
        node edited once does without), or where local_update refuses the plan or the join (the
        caller evaluates the path). A plan is made anew where the node left its box or the rest
        of the tree changed. The edited node's own solid (cached) is read first."""
        node = self.node(path)
        context = self._context_key(path)
        placement = local_update.placement_of(self.root, path)
        lo, hi = local_update.bounds(node, placement)
        edited = self._exact(node, engine, mode)  # an invalid node raises here, before any plan
        plan_key = (engine, mode, path, context)
        plan = self._plans.get(plan_key)
        if plan is None or not local_update.fits(plan, lo, hi):
            if not again:
                return None
            plan = self._new_plan(path, context, placement, lo, hi, engine, mode)
            if plan is None:
                return None
            self._plans[plan_key] = plan
            while len(self._plans) > _PLANS:
                self._plans.popitem(last=False)
        self._plans.move_to_end(plan_key)
        try:
            return local_update.evaluate(plan, edited, engine), plan
        except local_update.Refused:
            return None

    def _new_plan(
        self, path: _Path, context: str, placement: np.ndarray, lo: np.ndarray, hi: np.ndarray, engine: str, mode: str
    ) -> Optional[local_update.Plan]:
        steps = local_update.path_steps(
            self.root, path, lambda n: self._exact(n, engine, mode), lambda n, k: self._fold(n, k, engine, mode)
        )
        for attempt in range(4):
            box_lo, box_hi = local_update.plan_box(lo, hi, attempt)
            try:
                return local_update.build_plan(context, steps, placement, box_lo, box_hi, engine)
            except local_update.Refused as refusal:
                if not refusal.move_the_box:
                    return None
        return None

    def _context_key(self, path: _Path) -> str:
        """The root's key with the node at ``path`` left out: what a plan for it depends on."""

        def masked(node: Node, rest: _Path) -> str:
            if not rest:
                return "edited"
            children = node.children()
            return node._combine(
                [masked(c, rest[1:]) if i == rest[0] else self._key(c) for i, c in enumerate(children)]
            )

        return masked(self.root, path)

    def _levelset(self, node: Node, voxel_size: float, matrix: np.ndarray) -> volume.Volume:
        # Level sets cannot be moved exactly, so transforms are pushed down to the leaves and
        # a node's cache key includes the placement above it.
        def compute() -> volume.Volume:
            if isinstance(node, Primitive):
                return volume.mesh_to_level_set(apply_to_mesh(matrix, node.mesh()), voxel_size)
            if isinstance(node, Transform):
                return self._levelset(node.child, voxel_size, matrix @ node.matrix)
            assert isinstance(node, Operation)
            grids = [self._levelset(c, voxel_size, matrix) for c in node.operands]
            result = grids[0]
            for g in grids[1:]:
                if node.op == "symmetric_difference":
                    result = (result - g) | (g - result)
                else:
                    result = getattr(result, node.op)(g)
            return result

        return self._cached(("levelset", voxel_size, matrix.tobytes(), self._key(node)), compute)

    def evaluate(
        self, engine: str = "exact", voxel_size: float = 0.05, self_intersecting: SelfIntersecting = "refuse"
    ) -> Mesh:
        """The root's solid as a Mesh. "exact" (= CGAL auto), "corefine", "nef": exact Booleans,
        results kept exact between nodes, leaves read as ``self_intersecting`` says (as in
        :func:`union`); "levelset": OpenVDB level sets of ``voxel_size`` (length units), meshed
        with quads at the end. Cached as the class describes."""
        self.last_evaluations = 0
        self._keys = {}
        mode = _self_intersecting(self_intersecting)
        if engine == "levelset":
            return self._levelset(self.root, float(voxel_size), np.eye(4)).to_mesh()
        cgal_engine = {"exact": "auto"}.get(engine, engine)
        _engine(cgal_engine)
        # The rounded mesh of a root is cached too (an undo, or an edit undone by hand, costs
        # nothing); each call returns its own copy.
        key = ("mesh", cgal_engine, mode, self._key(self.root))

        def root_mesh() -> Mesh:
            solid, plan = self._root_exact(cgal_engine, mode)
            return local_update.to_mesh(plan, solid)

        mesh = self._cached(key, root_mesh, count=False)
        return mesh.copy()

    def exact_solid(self, engine: str = "exact", self_intersecting: SelfIntersecting = "refuse") -> ExactSolid:
        """The root's solid with exact coordinates (cached as :meth:`evaluate`)."""
        self.last_evaluations = 0
        self._keys = {}
        mode = _self_intersecting(self_intersecting)
        return self._root_exact(_engine({"exact": "auto"}.get(engine, engine)), mode)[0]

    def ray_cast(self, origins: Any, directions: Any) -> Tuple[np.ndarray, np.ndarray]:
        """First entry of each ray into the tree's solid, without meshing the tree.

        Every leaf (placed by the transforms above it) goes into one RayScene; all hits along
        each ray (RayScene.all_hits) toggle that leaf's inside state, starting from the state
        at the origin (RayScene.contains); the tree's Boolean is evaluated on those states
        after every hit and the first hit where the solid's state changes is the answer.
        Returns (t, leaf): (N,) float64 distance along the (unnormalised) direction, inf for a
        miss, and (N,) int32 index of the leaf hit (in the tree's left-to-right leaf order),
        -1 for a miss. Cost: one all-hits traversal plus O(hits x leaves) numpy work."""
        t, leaf, _ = self._ray_cast(origins, directions)
        return t, leaf

    def _ray_cast(self, origins: Any, directions: Any) -> Tuple[np.ndarray, np.ndarray, Tuple[np.ndarray, List[Mesh]]]:
        """:meth:`ray_cast` plus the face of the leaf's (placed) mesh that each ray hits, and
        those placed meshes, for shading."""
        leaves = _leaves(self.root, np.eye(4))
        placed = [apply_to_mesh(m, leaf.mesh()) for leaf, m in leaves]
        scene = RayScene(placed).commit()
        origins = np.ascontiguousarray(origins, dtype=float).reshape(-1, 3)
        directions = np.ascontiguousarray(directions, dtype=float).reshape(-1, 3)
        n_rays, n_leaves = len(origins), len(leaves)
        start = np.stack([scene.contains(origins, mesh_id=i) for i in range(n_leaves)], axis=1)
        hits = scene.all_hits(origins, directions)
        ray_of_hit = np.repeat(np.arange(n_rays), hits.counts)
        # Leaf states after each hit: the start state flipped by the hits of that leaf so far.
        flips = np.zeros((len(hits.t), n_leaves), dtype=np.int64)
        flips[np.arange(len(hits.t)), hits.mesh_id] = 1
        cumulative = np.cumsum(flips, axis=0)
        first_of_ray = hits.offsets[:-1]
        before = (
            np.vstack([np.zeros((1, n_leaves), np.int64), cumulative])[first_of_ray][ray_of_hit]
            if len(hits.t)
            else np.zeros((0, n_leaves), np.int64)
        )
        states = start[ray_of_hit] ^ ((cumulative - before) % 2).astype(bool)
        counter = iter(range(n_leaves))

        def solid(node: Node, columns: np.ndarray) -> np.ndarray:
            if isinstance(node, Primitive):
                return columns[:, next(counter)]
            if isinstance(node, Transform):
                return solid(node.child, columns)
            assert isinstance(node, Operation)
            values = [solid(c, columns) for c in node.operands]
            combine = _INSIDE[node.op]
            result = values[0]
            for v in values[1:]:
                result = combine(result, v)
            return result

        inside_at_origin = solid(self.root, start)
        counter = iter(range(n_leaves))
        inside_after = solid(self.root, states)
        changed = inside_after != inside_at_origin[ray_of_hit]
        t = np.full(n_rays, np.inf)
        leaf = np.full(n_rays, -1, np.int32)
        face = np.full(n_rays, -1, np.int32)
        hit_index = np.flatnonzero(changed)
        rays_hit, first = np.unique(ray_of_hit[hit_index], return_index=True)
        t[rays_hit] = hits.t[hit_index[first]]
        leaf[rays_hit] = hits.mesh_id[hit_index[first]]
        face[rays_hit] = hits.face_id[hit_index[first]]
        return t, leaf, (face, placed)

    # ---------------------------------------------------------------- JSON
    def to_json(self) -> str:
        """The tree as JSON (meshes inline as vertex and face lists)."""

        def encode(node: Node) -> Dict[str, Any]:
            out: Dict[str, Any] = {"name": node.name} if node.name else {}
            if isinstance(node, Primitive):
                out["primitive"] = node.kind
                if node.kind == "mesh":
                    out["vertices"] = node.mesh().vertices.tolist()
                    out["faces"] = node.mesh().faces.tolist()
                else:
                    out["params"] = node.params
            elif isinstance(node, Transform):
                out.update(transform=node.matrix.tolist(), child=encode(node.child))
            else:
                assert isinstance(node, Operation)
                out.update(op=node.op, children=[encode(c) for c in node.operands])
            return out

        return json.dumps(encode(self.root))

    @classmethod
    def from_json(cls, text: str) -> "Tree":
        """The tree written by :meth:`to_json`."""

        def decode(d: Dict[str, Any]) -> Node:
            name = d.get("name")
            if "primitive" in d:
                if d["primitive"] == "mesh":
                    return Primitive(
                        mesh=Mesh(np.asarray(d["vertices"], float), np.asarray(d["faces"], np.int32)), name=name
                    )
                return Primitive(d["primitive"], name=name, **d["params"])
            if "transform" in d:
                return Transform(d["transform"], decode(d["child"]), name=name)
            return Operation(d["op"], *(decode(c) for c in d["children"]), name=name)

        return cls(decode(json.loads(text)))

    def save(self, path: PathLike) -> None:
        """Write :meth:`to_json` to the file ``path`` (replaced only once complete)."""
        write_bytes(path, self.to_json().encode())

    @classmethod
    def load(cls, path: PathLike) -> "Tree":
        """The tree saved by :meth:`save` in the file ``path``."""
        with open(path) as f:
            return cls.from_json(f.read())


def _faces_of(value: Any) -> int:
    """The faces a cached result holds (exact solids and meshes; 0 for other results)."""
    return int(getattr(value, "n_faces", 0))
