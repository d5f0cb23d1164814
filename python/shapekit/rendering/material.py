""":class:`Material`: how a surface reflects light (its colour, the Phong coefficients, the highlight
model and its opacity), taken by :func:`render_mesh`, :func:`render_volume` and
:func:`render_points`."""

from __future__ import annotations

import dataclasses
from typing import Any, Optional

from .._types import ArrayLike, SpecularModel


@dataclasses.dataclass(frozen=True)
class Material:
    """A surface's reflection: ``color`` the base RGB in [0, 1] (or 0..255), ``ambient``,
    ``diffuse`` and ``specular`` the Phong coefficients (>= 0), ``shininess`` the highlight's
    exponent, ``specular_model`` ``"blinn"`` (half vector) or ``"phong"`` (reflection vector),
    and ``opacity`` a number, one value per face or one per vertex in [0, 1] (the A-buffer
    blends it; the other algorithms draw opaque surfaces)."""

    color: ArrayLike = (0.8, 0.8, 0.8)
    ambient: float = 0.15
    diffuse: float = 0.85
    specular: float = 0.0
    shininess: float = 32.0
    specular_model: SpecularModel = "blinn"
    opacity: ArrayLike = 1.0


def material_from(function: str, material: Optional[Material], **loose: Any) -> Material:
    """The Material a renderer draws with: ``material``, or one built from the loose keywords
    given (not None; the rest keep Material's defaults). TypeError when both are given, naming
    the loose keywords, or when ``material`` is not a Material."""
    given = {name: value for name, value in loose.items() if value is not None}
    if material is None:
        return Material(**given)
    if not isinstance(material, Material):
        raise TypeError(f"{function}: material must be a shapekit.rendering.Material, got {type(material).__name__}")
    if given:
        raise TypeError(
            f"{function}: pass either material= or the keywords {', '.join(sorted(given))}, not both "
            f"(dataclasses.replace(material, {next(iter(sorted(given)))}=...) changes one field of a Material)"
        )
    return material
