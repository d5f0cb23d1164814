"""Checks of :mod:`shapekit.csg` against :mod:`shapekit.reference.csg`: a Boolean's result is
right where, at sample points, inside the result is the operation applied to inside the
operands."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..checked import is_checked, verify
from ..reference import csg as _reference

if TYPE_CHECKING:
    from ..mesh import Mesh


def boolean(op: str, a: Mesh, b: Mesh, result: Mesh) -> Mesh:
    """The Boolean ``op`` of ``a`` and ``b`` (``"union"``, ...) against sampled point membership."""
    return verify(
        f"csg.{op}",
        result,
        lambda: None,
        lambda got, _: _reference.membership_differences(
            op,
            (a.vertices, a.faces),
            (b.vertices, b.faces),
            (got.vertices, got.faces if got.n_faces else np.zeros((0, 3), int)),
        ),
        "csg.faces",
        is_checked() and a.n_faces + b.n_faces + result.n_faces,
    )
