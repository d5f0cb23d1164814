"""The nodes of a CSG tree: leaves (:class:`Primitive`), placements (:class:`Transform`) and
Boolean operations (:class:`Operation`), each identified by a hash of its content."""

from __future__ import annotations

import hashlib
import json
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .. import primitives
from ..mesh import Mesh

_OPERATORS = ("union", "difference", "intersection", "symmetric_difference")


class Node:
    """A node of a CSG tree, identified by the hash of its content (``key``), so equal subtrees
    share cached results. The key is taken from the content as it is now: a leaf mesh edited in
    place gets a new key, and the results cached for the old one are not used for it. Combine
    nodes with ``| - & ^`` and place them with :meth:`transformed`. An optional ``name`` (not
    part of the content) lets :meth:`Tree.replace` find the node."""

    __slots__ = ("name",)
    name: Optional[str]

    @property
    def key(self) -> str:
        """The content hash (SHA-1 hex) of this node and everything below it."""
        return self._combine([c.key for c in self.children()])

    def _combine(self, child_keys: Sequence[str]) -> str:
        raise NotImplementedError

    def __or__(self, other: Node) -> Operation:
        return Operation("union", self, other)

    def __sub__(self, other: Node) -> Operation:
        return Operation("difference", self, other)

    def __and__(self, other: Node) -> Operation:
        return Operation("intersection", self, other)

    def __xor__(self, other: Node) -> Operation:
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
    _mesh: Optional[Mesh]
    _built_key: Optional[str]  # the digest of the mesh as built from the parameters
    _params_key: Optional[str]  # None for a mesh leaf
    params: Dict[str, Any]

    def __init__(
        self, kind: str = "mesh", *, mesh: Optional[Mesh] = None, name: Optional[str] = None, **params: Any
    ) -> None:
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
            assert self._params_key is not None  # only a parameter leaf is built lazily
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
            self._mesh = getattr(primitives, self.kind)(**self.params)
            self._built_key = _mesh_digest(self._mesh)
        return self._mesh

    def __repr__(self) -> str:
        return f"Primitive({self.kind!r}{', name=' + repr(self.name) if self.name else ''})"


class Transform(Node):
    """An inner node placing its child by an affine 4x4 matrix (column-vector convention)."""

    __slots__ = ("child", "matrix")

    def __init__(self, matrix: Any, child: Node, name: Optional[str] = None) -> None:
        self.matrix = np.array(matrix, dtype=float)
        if self.matrix.shape != (4, 4) or not np.array_equal(self.matrix[3], [0, 0, 0, 1]):
            raise ValueError(f"Transform needs an affine 4x4 matrix (last row 0 0 0 1), got shape {self.matrix.shape}")
        self.matrix.setflags(write=False)
        self.child, self.name = child, name

    def _combine(self, child_keys: Sequence[str]) -> str:
        return _digest(b"transform", self.matrix.tobytes(), child_keys[0].encode())

    def children(self) -> Tuple[Node, ...]:
        return (self.child,)

    def with_children(self, children: Sequence[Node]) -> Node:
        return Transform(self.matrix, children[0], self.name)


class Operation(Node):
    """An inner node: ``op`` (union, difference, intersection, symmetric_difference) folded left
    over two or more children."""

    __slots__ = ("op", "operands")

    def __init__(self, op: str, *operands: Node, name: Optional[str] = None) -> None:
        if op not in _OPERATORS:
            raise ValueError(f"op must be one of {_OPERATORS}, got {op!r}")
        if len(operands) < 2 or not all(isinstance(c, Node) for c in operands):
            raise ValueError(f"{op} needs at least two child nodes")
        self.op, self.operands, self.name = op, tuple(operands), name

    def _combine(self, child_keys: Sequence[str]) -> str:
        return _digest(b"operation", self.op.encode(), *(k.encode() for k in child_keys))

    def children(self) -> Tuple[Node, ...]:
        return self.operands

    def with_children(self, children: Sequence[Node]) -> Node:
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
