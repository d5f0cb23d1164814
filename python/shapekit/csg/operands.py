"""The engines, the operands' argument checks and the extension's CSG bindings, shared by the
Boolean operations, the surface checks and the tree."""

from __future__ import annotations

import hashlib
from types import ModuleType
from typing import Any, Optional

import numpy as np

from .._optional import cgal
from ..mesh import Mesh, as_mesh

ENGINES = ("auto", "corefine", "nef")
SELF_INTERSECTING = ("refuse", "autorefine")


def _engine(engine: str) -> str:
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")
    return engine


def _self_intersecting(mode: str) -> str:
    if mode not in SELF_INTERSECTING:
        raise ValueError(f"self_intersecting must be one of {SELF_INTERSECTING}, got {mode!r}")
    return mode


def _triangle_mesh(mesh: Any, name: str) -> Mesh:
    converted = as_mesh(mesh, name=name)
    if not converted.is_triangle_mesh:
        raise ValueError(f"{name} is not a triangle mesh; triangulate it first (shapekit.repair.triangulate)")
    return converted


def _cgal_csg(operation: str) -> ModuleType:
    """The extension's CSG bindings (shapekit._cgal.csg); CGALUnavailableError naming ``operation``
    (as "shapekit.csg.union") where the build has no CGAL."""
    module: ModuleType = cgal(operation).csg
    return module


# A mesh that passed the operand checks (closed, oriented, no degenerate faces or
# self-intersections, bounds a volume, outward), or is a checked Boolean's clean result, keeps
# a digest of its points: a later Boolean skips the costly checks while the points are unchanged
# (the faces change only by assignment, which drops the record). Hashing costs about 1 ms per
# 40k vertices, the checks it saves about 1 ms per 1k faces; each call hashes an operand once.
def _points_digest(mesh: Mesh) -> bytes:
    return hashlib.blake2b(np.ascontiguousarray(mesh.vertices).data, digest_size=16).digest()


def _known_valid(mesh: Mesh, digest: Optional[bytes]) -> bool:
    """Whether ``mesh`` passed the operand checks with the points of ``digest`` (None: unknown)."""
    return digest is not None and mesh._valid_operand == digest


def _record_valid(mesh: Mesh, digest: Optional[bytes]) -> None:
    """Record that ``mesh`` passed the operand checks with the points of ``digest`` (None: nothing)."""
    if digest is not None:
        mesh._valid_operand = digest
