"""Exact geometry on CGAL (GPL-3.0-or-later): this module and ``shapekit._cgal`` link CGAL's
Polygon Mesh Processing and Nef packages; the rest of shapekit does not.

Boolean operations (``union``, ``difference``, ``intersection``, ``symmetric_difference``) of
closed triangle meshes on the exact kernel, by corefinement (fast) or Nef polyhedra (general),
``engine="auto"`` taking corefinement and falling back to Nef where it refuses;
:class:`ExactSolid` keeps exact coordinates between chained operations; :func:`repair`;
the exact self-intersection test; and :class:`Tree`, a CSG tree that caches every subtree's
result under a hash of its content and re-evaluates only what an edit changed.

In a build without CGAL (``-DSHAPEKIT_WITH_CGAL=OFF``) the module imports, and every function
here that computes raises :class:`shapekit.errors.CGALUnavailableError`.
"""

from __future__ import annotations

import hashlib
import json
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _checks
from ._optional import cgal
from ._progress import operation
from ._types import ProgressCallback
from .mesh import Mesh, as_mesh, mesh_arguments

ENGINES = ("auto", "corefine", "nef")


@mesh_arguments("mesh")
def self_intersections(mesh: Mesh) -> np.ndarray:
    """Pairs of triangles that intersect other than along a shared edge or vertex.

    CGAL PMP's box-intersection filter with exact predicates. Returns a (k, 2) int32 array of
    face indices, each row ascending, rows sorted; empty for a mesh free of self-intersections.
    Triangle meshes only (ValueError naming the first polygon otherwise); faces are those of
    ``mesh`` (a non-manifold input's split faces touch their neighbours only at split vertices,
    which counts as an intersection where they meet at a single point)."""
    return cgal("shapekit.csg.self_intersections").self_intersecting_face_pairs(
        mesh.vertices, mesh.face_offsets, mesh.face_indices
    )


def _engine(engine: str) -> str:
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")
    return engine


def _triangle_mesh(mesh: Any, name: str) -> Mesh:
    mesh = as_mesh(mesh, name=name)
    if not mesh.is_triangle_mesh:
        raise ValueError(f"{name} is not a triangle mesh; triangulate it first (shapekit.repair.triangulate)")
    return mesh


class ExactSolid:
    """A solid with exact coordinates (CGAL Epeck), kept in C++ between Boolean operations;
    coordinates are rounded to float64 only by :meth:`to_mesh`.

    ``ExactSolid(mesh)`` checks the mesh (closed, consistently oriented, no degenerate faces,
    no self-intersections, bounds a volume, outward: ValueError naming the check and faces);
    ``check=False`` skips the checks for meshes known to be valid. Operators ``| - & ^`` and
    :meth:`boolean` return new solids; the solid is immutable."""

    __slots__ = ("_solid",)

    def __init__(self, mesh: Optional[Mesh] = None, *, check: bool = True, name: str = "operand"):
        if mesh is None:
            self._solid = cgal("shapekit.csg.ExactSolid").ExactSolid()
        else:
            mesh = _triangle_mesh(mesh, name)
            self._solid = cgal("shapekit.csg.ExactSolid").ExactSolid.from_mesh(
                mesh.vertices, mesh.face_offsets, mesh.face_indices, name, check
            )

    @classmethod
    def _wrap(cls, solid) -> "ExactSolid":
        out = cls.__new__(cls)
        out._solid = solid
        return out

    def boolean(self, other: "ExactSolid", op: str, engine: str = "auto") -> "ExactSolid":
        """``self op other`` for op in union, difference, intersection, symmetric_difference."""
        if not isinstance(other, ExactSolid):
            other = ExactSolid(other, name="operand b")
        return ExactSolid._wrap(self._solid.boolean(other._solid, op, _engine(engine)))

    def transformed(self, matrix: Any) -> "ExactSolid":
        """The solid moved by an affine 4x4 ``matrix``, applied exactly to the exact points; a
        mirroring matrix reverses the faces."""
        return ExactSolid._wrap(self._solid.transformed(np.ascontiguousarray(matrix, dtype=float)))

    def __or__(self, other):
        return self.boolean(other, "union")

    def __sub__(self, other):
        return self.boolean(other, "difference")

    def __and__(self, other):
        return self.boolean(other, "intersection")

    def __xor__(self, other):
        return self.boolean(other, "symmetric_difference")

    def to_mesh(self) -> Mesh:
        """The boundary as a triangle Mesh, coordinates rounded to float64 and cleaned as :func:`union`
        describes. Where the solid touches
        itself (a non-manifold Nef result, or the two halves of a symmetric difference by
        corefinement, which keep separate vertices) the Mesh splits the shared vertices. Its
        ``report`` is the cleaning's :class:`CleanReport`."""
        points, (offsets, indices), clean = self._solid.to_arrays()
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the split of a touching result is expected
            mesh = Mesh._from_arrays(points, offsets, indices)
        return _cleaned(mesh, clean)

    @property
    def volume(self) -> float:
        """The enclosed volume, summed exactly and rounded once (length units cubed)."""
        return self._solid.volume()

    @property
    def n_faces(self) -> int:
        """Number of boundary triangles."""
        return self._solid.n_faces

    @property
    def is_empty(self) -> bool:
        """True for the empty solid (no triangles)."""
        return self._solid.is_empty

    @property
    def is_manifold(self) -> bool:
        """True when the boundary is one or more closed 2-manifold meshes (else only a Nef polyhedron)."""
        return self._solid.is_manifold

    @property
    def engine(self) -> str:
        """The engine that built this solid: "corefine", "nef", or "input"."""
        return self._solid.engine

    def __repr__(self) -> str:
        return f"ExactSolid({self.n_faces} triangles, volume {self.volume:.6g}, by {self.engine})"


class CleanOutputWarning(UserWarning):
    """A Boolean's output kept degenerate or sliver triangles, or self-intersections, that
    cleaning could not remove (see :func:`union`); its :class:`CleanReport` says how many."""


@dataclass(frozen=True)
class CleanReport:
    """What cleaning a Boolean's rounded output did (``mesh.report`` of the result):
    ``collapses`` and ``flips`` made, ``remaining`` degenerate or sliver triangles it could not
    remove, and ``self_intersecting`` (True if the final test still found self-intersections;
    not tested with ``check=False``). ``is_clean`` when neither is left."""

    collapses: int
    flips: int
    remaining: int
    self_intersecting: bool

    @property
    def is_clean(self) -> bool:
        """No degenerate, sliver or intersecting triangles left."""
        return self.remaining == 0 and not self.self_intersecting


def _cleaned(mesh: Mesh, clean) -> Mesh:
    """Attach the cleaning's report to ``mesh`` and warn if it left anything."""
    import warnings

    report = CleanReport(*(int(x) for x in clean[:3]), bool(clean[3]))
    mesh.report = report
    if not report.is_clean:
        warnings.warn(
            f"the Boolean's output keeps {report.remaining} degenerate or sliver triangles"
            + (" and self-intersections" if report.self_intersecting else "")
            + " that cleaning could not remove (shapekit.csg.check reports them by face)",
            CleanOutputWarning,
            stacklevel=3,
        )
    return mesh


def _boolean(op: str, meshes: Sequence[Mesh], engine: str, check: bool, progress: Optional[ProgressCallback]) -> Mesh:
    if len(meshes) < 2:
        raise ValueError(f"{op} needs at least two meshes, got {len(meshes)}")
    names = ["operand a", "operand b"] + [f"operand {i}" for i in range(2, len(meshes))]
    meshes = [_triangle_mesh(m, n) for m, n in zip(meshes, names)]
    engine = _engine(engine)
    with operation(progress) as stages:
        if len(meshes) == 2:
            a, b = meshes
            stages.stage(0.0, 0.9)  # the checks, the corefinement and the cleaning; then the Mesh
            points, (offsets, indices), clean = cgal(f"shapekit.csg.{op}").boolean(
                a.vertices,
                a.face_offsets,
                a.face_indices,
                b.vertices,
                b.face_offsets,
                b.face_indices,
                op,
                engine,
                check,
            )
            stages.stage(0.9, 1.0)
            import warnings

            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # a non-manifold (touching) result is split, as documented
                mesh = Mesh._from_arrays(points, offsets, indices)
            return _checks.csg.boolean(op, a, b, _cleaned(mesh, clean))
        # Many operands: fold left, exact between steps (no rounding, no re-checking results).
        steps = len(meshes) - 1
        solid = ExactSolid(meshes[0], check=check, name=names[0])
        for i, (mesh, name) in enumerate(zip(meshes[1:], names[1:])):
            stages.stage(0.9 * i / steps, 0.9 * (i + 1) / steps)
            solid = solid.boolean(ExactSolid(mesh, check=check, name=name), op, engine)
        stages.stage(0.9, 1.0)
        return solid.to_mesh()


def union(*meshes: Mesh, engine: str = "auto", check: bool = True, progress: Optional[ProgressCallback] = None) -> Mesh:
    """A ∪ B (∪ C ...) of closed triangle meshes, as a new triangle Mesh.

    Exact (CGAL's exact kernel), rounded to float64 at the end. ``engine``: "corefine" (PMP
    corefinement; refuses results that are not 2-manifold), "nef" (Nef polyhedra, regularised;
    any closed operands, non-manifold results split by the Mesh) or "auto" (corefinement,
    falling back to Nef). Each operand is checked first (``check=False`` skips the costly
    checks but still refuses open, degenerate and flat operands, which crash CGAL): closed,
    consistently oriented, no degenerate faces, no self-intersections, bounds a volume,
    outward; ValueError names the operand, the check and its faces ("operand b is not closed:
    3 boundary edges (faces 0, 4, 7)"). More than two operands fold left keeping exact
    coordinates between steps. The output is clean: once rounded to float64, each closed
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
    from this thread at most every 0.1 s during corefinement (the checks and the Nef engine
    report no fractions); returning False cancels with :class:`shapekit.errors.Cancelled`."""
    return _boolean("union", meshes, engine, check, progress)


def difference(
    *meshes: Mesh, engine: str = "auto", check: bool = True, progress: Optional[ProgressCallback] = None
) -> Mesh:
    """A − B (− C ...), as :func:`union`."""
    return _boolean("difference", meshes, engine, check, progress)


def intersection(
    *meshes: Mesh, engine: str = "auto", check: bool = True, progress: Optional[ProgressCallback] = None
) -> Mesh:
    """A ∩ B (∩ C ...), as :func:`union`."""
    return _boolean("intersection", meshes, engine, check, progress)


def symmetric_difference(
    *meshes: Mesh, engine: str = "auto", check: bool = True, progress: Optional[ProgressCallback] = None
) -> Mesh:
    """A △ B = (A − B) ∪ (B − A), as :func:`union`. The two halves touch along the operands'
    intersection curves, so the boundary is not a 2-manifold there: corefinement returns them
    as two closed shells with separate vertices (each closed and manifold, touching along the
    curves); Nef returns one surface whose touching vertices the Mesh splits."""
    return _boolean("symmetric_difference", meshes, engine, check, progress)


#: The sliver tolerance relative to the bounding-box diagonal (see :func:`check`).
SLIVER_TOLERANCE = 1e-10


@dataclass(frozen=True)
class SurfaceReport:
    """What :func:`check` found, by face index: ``degenerate_faces`` (three collinear corners,
    an exact predicate), ``sliver_faces`` (not degenerate, but an edge or the height over the
    longest edge shorter than ``tolerance``, in length units), ``self_intersections`` ((k, 2)
    face pairs as :func:`self_intersections`), and the same three for the coordinates rounded
    to float32 as binary STL stores them (``float32_...``; there two corners may coincide,
    which welding on load would merge). Face arrays are int32, ascending."""

    tolerance: float
    degenerate_faces: np.ndarray
    sliver_faces: np.ndarray
    self_intersections: np.ndarray
    float32_degenerate_faces: np.ndarray
    float32_sliver_faces: np.ndarray
    float32_self_intersections: np.ndarray

    @property
    def is_clean(self) -> bool:
        """No degenerate or sliver faces and no self-intersections, as float64 and as float32."""
        return all(
            len(a) == 0
            for a in (
                self.degenerate_faces,
                self.sliver_faces,
                self.self_intersections,
                self.float32_degenerate_faces,
                self.float32_sliver_faces,
                self.float32_self_intersections,
            )
        )


@mesh_arguments("mesh")
def check(mesh: Mesh, name: str = "mesh", *, strict: bool = True, tolerance: float = SLIVER_TOLERANCE) -> SurfaceReport:
    """Check ``mesh`` and report its degenerate and sliver faces and self-intersections.

    With ``strict`` (the default) the Boolean operations' input checks run first and the first
    that fails raises ValueError naming it and its faces (see :func:`union`); ``strict=False``
    only reports. Returns a :class:`SurfaceReport`; the sliver tolerance is ``tolerance`` times
    the bounding-box diagonal. Triangle meshes only (ValueError naming the first polygon).
    Exact predicates on float64 and on the float32-rounded coordinates, O(n log n)."""
    mesh = _triangle_mesh(mesh, name)
    if strict:
        ExactSolid(mesh, name=name)
    size, as_double, as_float = cgal("shapekit.csg.check").inspect_surface(
        mesh.vertices, mesh.face_offsets, mesh.face_indices, float(tolerance)
    )
    return SurfaceReport(size, *as_double, *as_float)


@mesh_arguments("mesh")
def repair(mesh: Mesh, *, stitch: bool = True, orient: bool = True, remove_self_intersections: bool = True) -> Mesh:
    """The opt-in repair before a Boolean, through CGAL PMP: ``stitch`` merges boundary edges
    that coincide (a mesh whose faces do not share vertices), ``remove_self_intersections``
    remeshes locally and fills holes around crossing faces (CGAL's experimental repair),
    ``orient`` winds every shell so the mesh bounds a volume (outward, nested shells
    alternating). Returns a new triangle Mesh; ValueError names a step that fails."""
    mesh = _triangle_mesh(mesh, "mesh")
    points, (offsets, indices) = cgal("shapekit.csg.repair").repair_for_boolean(
        mesh.vertices, mesh.face_offsets, mesh.face_indices, stitch, orient, remove_self_intersections
    )
    return Mesh._from_arrays(points, offsets, indices)


def cgal_version() -> str:
    """The CGAL version the extension was built with."""
    return cgal("shapekit.csg.cgal_version").cgal_version()


# ---------------------------------------------------------------------------------- CSG tree

_OPERATORS = ("union", "difference", "intersection", "symmetric_difference")


class Node:
    """A node of a CSG tree, identified by the hash of its content (``key``), so equal subtrees
    share cached results. The key is taken from the content as it is now: a leaf mesh edited in
    place gets a new key, and the results cached for the old one are not used for it. Combine
    nodes with ``| - & ^`` and place them with :meth:`transformed`. An optional ``name`` (not
    part of the content) lets :meth:`Tree.replace` find the node."""

    __slots__ = ("name",)

    @property
    def key(self) -> str:
        """The content hash (SHA-1 hex) of this node and everything below it."""
        return self._combine([c.key for c in self.children()])

    def _combine(self, child_keys: Sequence[str]) -> str:
        raise NotImplementedError

    def __or__(self, other):
        return Operation("union", self, other)

    def __sub__(self, other):
        return Operation("difference", self, other)

    def __and__(self, other):
        return Operation("intersection", self, other)

    def __xor__(self, other):
        return Operation("symmetric_difference", self, other)

    def transformed(self, matrix: Any) -> "Transform":
        """This node placed by an affine 4x4 ``matrix`` (a new Transform node)."""
        return Transform(matrix, self)

    def children(self) -> Tuple["Node", ...]:
        """The child nodes, left to right (none for a leaf)."""
        return ()

    def with_children(self, children: Sequence["Node"]) -> "Node":
        """A node like this one over other children (how edits rebuild the path to the root)."""
        return self


def _digest(*parts: bytes) -> str:
    h = hashlib.sha1()
    for p in parts:
        h.update(p)
        h.update(b"|")
    return h.hexdigest()


def _mesh_digest(mesh: Mesh) -> str:
    return _digest(
        b"mesh",
        np.ascontiguousarray(mesh.vertices).tobytes(),
        np.ascontiguousarray(mesh.face_indices).tobytes(),
        np.ascontiguousarray(mesh.face_offsets).tobytes(),
    )


class Primitive(Node):
    """A leaf: a shapekit.primitives solid by ``kind`` ("box", "icosphere", "uv_sphere",
    "cylinder", "cone", "torus", "extrude", "revolve") and its keyword parameters (including
    ``resolution`` and ``transform``), or any closed triangle ``mesh``."""

    __slots__ = ("_built_key", "_mesh", "_params_key", "kind", "params")

    def __init__(self, kind: str = "mesh", *, mesh: Optional[Mesh] = None, name: Optional[str] = None, **params):
        from . import primitives

        self.name = name
        self.kind = kind
        self.params = {
            k: (np.asarray(v, float).tolist() if isinstance(v, (np.ndarray, list, tuple)) else v)
            for k, v in params.items()
        }
        if kind == "mesh":
            if mesh is None:
                raise ValueError("Primitive('mesh') needs mesh=")
            self._mesh = mesh
            self._params_key = self._built_key = None
        else:
            if not hasattr(primitives, kind) or kind.startswith("_"):
                raise ValueError(f"unknown primitive kind {kind!r}")
            self._mesh = self._built_key = None
            self._params_key = _digest(b"primitive", kind.encode(), json.dumps(self.params, sort_keys=True).encode())

    def _combine(self, child_keys: Sequence[str]) -> str:
        # A built primitive's mesh may have been edited in place: then its arrays are the content.
        # O(vertices + corners) hashing, once per evaluation (Tree keeps the keys of one pass).
        if self._mesh is None:
            return self._params_key
        arrays = _mesh_digest(self._mesh)
        if self._params_key is None:
            return arrays
        if arrays == self._built_key:
            return self._params_key
        return _digest(self._params_key.encode(), arrays.encode())

    def mesh(self) -> Mesh:
        """The leaf's solid as a triangle Mesh."""
        if self._mesh is None:
            from . import primitives

            self._mesh = getattr(primitives, self.kind)(**self.params)
            self._built_key = _mesh_digest(self._mesh)
        return self._mesh

    def __repr__(self) -> str:
        return f"Primitive({self.kind!r}{', name=' + repr(self.name) if self.name else ''})"


class Transform(Node):
    """An inner node placing its child by an affine 4x4 matrix (column-vector convention)."""

    __slots__ = ("child", "matrix")

    def __init__(self, matrix: Any, child: Node, name: Optional[str] = None):
        self.matrix = np.array(matrix, dtype=float)
        if self.matrix.shape != (4, 4) or not np.array_equal(self.matrix[3], [0, 0, 0, 1]):
            raise ValueError(f"Transform needs an affine 4x4 matrix (last row 0 0 0 1), got shape {self.matrix.shape}")
        self.matrix.setflags(write=False)
        self.child, self.name = child, name

    def _combine(self, child_keys: Sequence[str]) -> str:
        return _digest(b"transform", self.matrix.tobytes(), child_keys[0].encode())

    def children(self):
        return (self.child,)

    def with_children(self, children):
        return Transform(self.matrix, children[0], self.name)


class Operation(Node):
    """An inner node: ``op`` (union, difference, intersection, symmetric_difference) folded left
    over two or more children."""

    __slots__ = ("op", "operands")

    def __init__(self, op: str, *operands: Node, name: Optional[str] = None):
        if op not in _OPERATORS:
            raise ValueError(f"op must be one of {_OPERATORS}, got {op!r}")
        if len(operands) < 2 or not all(isinstance(c, Node) for c in operands):
            raise ValueError(f"{op} needs at least two child nodes")
        self.op, self.operands, self.name = op, tuple(operands), name

    def _combine(self, child_keys: Sequence[str]) -> str:
        return _digest(b"operation", self.op.encode(), *(k.encode() for k in child_keys))

    def children(self):
        return self.operands

    def with_children(self, children):
        return Operation(self.op, *children, name=self.name)


def Union(*nodes: Node, name: Optional[str] = None) -> Operation:
    """The union node of two or more nodes (also ``a | b``)."""
    return Operation("union", *nodes, name=name)


def Difference(*nodes: Node, name: Optional[str] = None) -> Operation:
    """The first node minus the others (also ``a - b``)."""
    return Operation("difference", *nodes, name=name)


def Intersection(*nodes: Node, name: Optional[str] = None) -> Operation:
    """The intersection node of two or more nodes (also ``a & b``)."""
    return Operation("intersection", *nodes, name=name)


def SymmetricDifference(*nodes: Node, name: Optional[str] = None) -> Operation:
    """The symmetric difference node, folded left (also ``a ^ b``)."""
    return Operation("symmetric_difference", *nodes, name=name)


def _leaves(node: Node, matrix: np.ndarray) -> List[Tuple[Primitive, np.ndarray]]:
    """Every leaf with the product of the transforms above it."""
    if isinstance(node, Primitive):
        return [(node, matrix)]
    if isinstance(node, Transform):
        return _leaves(node.child, matrix @ node.matrix)
    return [leaf for child in node.children() for leaf in _leaves(child, matrix)]


class Tree:
    """A CSG tree with a result cache and undo.

    ``evaluate(engine)`` computes the root's solid bottom-up; each node's result is cached
    under (engine, the node's content hash), so after an edit only the nodes whose content
    changed — the edited node and its ancestors — are recomputed (``last_evaluations`` counts
    them). Edits (:meth:`replace`) build a new root sharing the unchanged subtrees and push the
    old root on a history that :meth:`undo` pops. Engines: "exact" (CGAL, auto engine, exact
    coordinates kept between nodes), "corefine", "nef", and "levelset" (OpenVDB level sets of
    ``voxel_size``: approximate and fast); :meth:`ray_cast` renders the tree without meshing."""

    def __init__(self, root: Node, cache_size: int = 512):
        if not isinstance(root, Node):
            raise TypeError(f"root must be a csg Node, got {type(root).__name__}")
        self.root = root
        self.history: List[Node] = []
        self._cache: "OrderedDict[tuple, Any]" = OrderedDict()
        self._cache_size = int(cache_size)
        self.last_evaluations = 0
        self._keys: Dict[int, str] = {}

    # ---------------------------------------------------------------- edits
    def find(self, name: str) -> Tuple[int, ...]:
        """The child-index path from the root to the node called ``name`` (KeyError if none)."""

        def search(node, path):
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

        def rebuild(node, rest):
            if not rest:
                return new
            children = list(node.children())
            children[rest[0]] = rebuild(children[rest[0]], rest[1:])
            return node.with_children(children)

        self.history.append(self.root)
        self.root = rebuild(self.root, path)

    def undo(self) -> None:
        """Go back to the tree before the last :meth:`replace` (its results are still cached)."""
        if not self.history:
            raise IndexError("nothing to undo")
        self.root = self.history.pop()

    # ---------------------------------------------------------------- evaluation
    def _key(self, node: Node) -> str:
        """node.key, each node's computed once per evaluation (a leaf's hash reads its arrays)."""
        k = self._keys.get(id(node))
        if k is None:
            k = self._keys[id(node)] = node._combine([self._key(c) for c in node.children()])
        return k

    def _cached(self, key: tuple, compute):
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key]
        value = compute()
        self.last_evaluations += 1
        self._cache[key] = value
        while len(self._cache) > self._cache_size:
            self._cache.popitem(last=False)
        return value

    def _exact(self, node: Node, engine: str) -> ExactSolid:
        def compute():
            if isinstance(node, Primitive):
                return ExactSolid(node.mesh(), name=f"leaf {node.name or node.kind}")
            if isinstance(node, Transform):
                return self._exact(node.child, engine).transformed(node.matrix)
            solids = [self._exact(c, engine) for c in node.operands]
            result = solids[0]
            for s in solids[1:]:
                result = result.boolean(s, node.op, engine)
            return result

        return self._cached((engine, self._key(node)), compute)

    def _levelset(self, node: Node, voxel_size: float, matrix: np.ndarray):
        # Level sets cannot be moved exactly, so transforms are pushed down to the leaves and
        # a node's cache key includes the placement above it.
        from . import volume
        from .transform import apply_to_mesh

        def compute():
            if isinstance(node, Primitive):
                return volume.mesh_to_level_set(apply_to_mesh(matrix, node.mesh()), voxel_size)
            if isinstance(node, Transform):
                return self._levelset(node.child, voxel_size, matrix @ node.matrix)
            grids = [self._levelset(c, voxel_size, matrix) for c in node.operands]
            result = grids[0]
            for g in grids[1:]:
                if node.op == "symmetric_difference":
                    result = (result - g) | (g - result)
                else:
                    result = getattr(result, node.op)(g)
            return result

        return self._cached(("levelset", voxel_size, matrix.tobytes(), self._key(node)), compute)

    def evaluate(self, engine: str = "exact", voxel_size: float = 0.05) -> Mesh:
        """The root's solid as a Mesh. "exact" (= CGAL auto), "corefine", "nef": exact Booleans,
        results kept exact between nodes; "levelset": OpenVDB level sets of ``voxel_size``
        (length units), meshed with quads at the end. Cached as the class describes."""
        self.last_evaluations = 0
        self._keys: Dict[int, str] = {}
        if engine == "levelset":
            return self._levelset(self.root, float(voxel_size), np.eye(4)).to_mesh()
        cgal_engine = {"exact": "auto"}.get(engine, engine)
        _engine(cgal_engine)
        return self._exact(self.root, cgal_engine).to_mesh()

    def exact_solid(self, engine: str = "exact") -> ExactSolid:
        """The root's solid with exact coordinates (cached as :meth:`evaluate`)."""
        self.last_evaluations = 0
        self._keys: Dict[int, str] = {}
        return self._exact(self.root, {"exact": "auto"}.get(engine, engine))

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

    def _ray_cast(self, origins: Any, directions: Any) -> Tuple[np.ndarray, np.ndarray, Tuple[np.ndarray, list]]:
        """:meth:`ray_cast` plus the face of the leaf's (placed) mesh that each ray hits, and
        those placed meshes, for shading."""
        from .rays import RayScene
        from .transform import apply_to_mesh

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

        def solid(node, columns):
            if isinstance(node, Primitive):
                return columns[:, next(counter)]
            if isinstance(node, Transform):
                return solid(node.child, columns)
            values = [solid(c, columns) for c in node.operands]
            result = values[0]
            for v in values[1:]:
                result = {
                    "union": np.logical_or,
                    "intersection": np.logical_and,
                    "difference": lambda a, b: a & ~b,
                    "symmetric_difference": np.logical_xor,
                }[node.op](result, v)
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

        def encode(node):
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
                out.update(op=node.op, children=[encode(c) for c in node.operands])
            return out

        return json.dumps(encode(self.root))

    @classmethod
    def from_json(cls, text: str) -> "Tree":
        """The tree written by :meth:`to_json`."""

        def decode(d):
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

    def save(self, path) -> None:
        """Write :meth:`to_json` to the file ``path`` (replaced only once complete)."""
        from ._files import write_bytes

        write_bytes(path, self.to_json().encode())

    @classmethod
    def load(cls, path) -> "Tree":
        """The tree saved by :meth:`save` in the file ``path``."""
        with open(path) as f:
            return cls.from_json(f.read())
