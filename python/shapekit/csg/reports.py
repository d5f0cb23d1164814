"""What the exact operations report: the cleaning of a Boolean's rounded output
(:class:`CleanReport`, :class:`CleanOutputWarning`) and :func:`check`'s :class:`SurfaceReport`."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..mesh import Mesh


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


def _cleaned(mesh: Mesh, clean: Sequence[Any]) -> Mesh:
    """Attach the cleaning's report to ``mesh`` and warn if it left anything."""
    report = CleanReport(int(clean[0]), int(clean[1]), int(clean[2]), bool(clean[3]))
    mesh.report = report
    if not report.is_clean:
        kept = [f"{report.remaining} degenerate or sliver triangles"] if report.remaining else []
        kept += ["self-intersections"] if report.self_intersecting else []
        warnings.warn(
            f"the Boolean's output keeps {' and '.join(kept)} that cleaning could not remove"
            " (shapekit.csg.check reports them by face)",
            CleanOutputWarning,
            stacklevel=3,
        )
    return mesh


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
