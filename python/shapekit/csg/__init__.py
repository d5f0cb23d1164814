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

# One module per concern, each importing only those before it in this order: operands (engines and
# argument checks), reports, solid (ExactSolid), booleans, surface (check, repair), nodes, tree.
from .booleans import difference, intersection, symmetric_difference, union
from .nodes import Difference, Intersection, Node, Operation, Primitive, SymmetricDifference, Transform, Union
from .operands import ENGINES
from .reports import SLIVER_TOLERANCE, CleanOutputWarning, CleanReport, SurfaceReport
from .solid import ExactSolid
from .surface import cgal_version, check, repair, self_intersections
from .tree import Tree

__all__ = [
    "ENGINES",
    "self_intersections",
    "ExactSolid",
    "CleanOutputWarning",
    "CleanReport",
    "union",
    "difference",
    "intersection",
    "symmetric_difference",
    "SLIVER_TOLERANCE",
    "SurfaceReport",
    "check",
    "repair",
    "cgal_version",
    "Node",
    "Primitive",
    "Transform",
    "Operation",
    "Union",
    "Difference",
    "Intersection",
    "SymmetricDifference",
    "Tree",
]
