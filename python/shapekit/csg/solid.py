"""The exact solid: CGAL Epeck coordinates kept in C++ between Boolean operations."""

from __future__ import annotations

import warnings
from typing import Any, Optional

import numpy as np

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


class ExactSolid:
    """A solid with exact coordinates (CGAL Epeck), kept in C++ between Boolean operations;
    coordinates are rounded to float64 only by :meth:`to_mesh`.

    ``ExactSolid(mesh)`` checks the mesh (closed, consistently oriented, no degenerate faces,
    no self-intersections, bounds a volume, outward: ValueError naming the check and faces);
    ``check=False`` skips the checks for meshes known to be valid; ``self_intersecting`` as in
    :func:`union` ("autorefine": the solid is the union of the mesh's shells). Operators ``| - & ^`` and
    :meth:`boolean` return new solids; the solid is immutable."""

    __slots__ = ("_solid",)

    def __init__(
        self,
        mesh: Optional[Mesh] = None,
        *,
        check: bool = True,
        name: str = "operand",
        self_intersecting: str = "refuse",
    ):
        if mesh is None:
            self._solid = _cgal_csg("shapekit.csg.ExactSolid").ExactSolid()
        else:
            mesh = _triangle_mesh(mesh, name)
            digest = _points_digest(mesh) if check else None
            known_valid = _known_valid(mesh, digest)
            self._solid = _cgal_csg("shapekit.csg.ExactSolid").ExactSolid.from_mesh(
                mesh.vertices,
                mesh.face_offsets,
                mesh.face_indices,
                name,
                check and not known_valid,
                _self_intersecting(self_intersecting),
            )
            if self_intersecting == "refuse":  # an autorefined mesh was not valid as given
                _record_valid(mesh, digest)

    @classmethod
    def _wrap(cls, solid: Any) -> "ExactSolid":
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

    def __or__(self, other: Any) -> "ExactSolid":
        return self.boolean(other, "union")

    def __sub__(self, other: Any) -> "ExactSolid":
        return self.boolean(other, "difference")

    def __and__(self, other: Any) -> "ExactSolid":
        return self.boolean(other, "intersection")

    def __xor__(self, other: Any) -> "ExactSolid":
        return self.boolean(other, "symmetric_difference")

    def to_mesh(self) -> Mesh:
        """The boundary as a triangle Mesh, coordinates rounded to float64 and cleaned as :func:`union`
        describes. Where the solid touches
        itself (a non-manifold Nef result, or the two halves of a symmetric difference by
        corefinement, which keep separate vertices) the Mesh splits the shared vertices. Its
        ``report`` is the cleaning's :class:`CleanReport`."""
        return _mesh_of(self._solid.to_arrays(True))

    @property
    def volume(self) -> float:
        """The enclosed volume, summed exactly and rounded once (length units cubed)."""
        return float(self._solid.volume())

    @property
    def n_faces(self) -> int:
        """Number of boundary triangles."""
        return int(self._solid.n_faces)

    @property
    def is_empty(self) -> bool:
        """True for the empty solid (no triangles)."""
        return bool(self._solid.is_empty)

    @property
    def is_manifold(self) -> bool:
        """True when the boundary is one or more closed 2-manifold meshes (else only a Nef polyhedron)."""
        return bool(self._solid.is_manifold)

    @property
    def engine(self) -> str:
        """The engine that built this solid: "corefine", "nef", or "input"."""
        return str(self._solid.engine)

    def __repr__(self) -> str:
        return f"ExactSolid({self.n_faces} triangles, volume {self.volume:.6g}, by {self.engine})"


def _mesh_of(arrays: Any) -> Mesh:
    """The Mesh of a solid's rounded and cleaned arrays (``to_arrays``, ``ExactOutside.arrays_of``)."""
    points, (offsets, indices), clean = arrays
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the split of a touching result is expected
        mesh = Mesh._from_arrays(points, offsets, indices)
    return _cleaned(mesh, clean)
