"""Lights: :class:`DirectionalLight`, :class:`PointLight` and the three-point rig of a camera."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, List, Union

import numpy as np

from .camera import Camera, _vec3


@dataclass
class DirectionalLight:
    """Light travelling along ``direction`` (from the light into the scene), e.g. the sun."""

    direction: Any = (0.0, 0.0, -1.0)
    color: Any = (1.0, 1.0, 1.0)
    intensity: float = 1.0

    def __post_init__(self) -> None:
        d = _vec3(self.direction, "direction")
        if not np.any(d):
            raise ValueError("DirectionalLight: direction must be non-zero")
        self.direction = d / np.linalg.norm(d)
        self.color = _vec3(self.color, "color")

    def to_light(self, points: np.ndarray) -> np.ndarray:
        return np.broadcast_to(-self.direction, points.shape)


@dataclass
class PointLight:
    """Light from ``position`` in all directions, without attenuation."""

    position: Any = (0.0, 0.0, 5.0)
    color: Any = (1.0, 1.0, 1.0)
    intensity: float = 1.0

    def __post_init__(self) -> None:
        self.position = _vec3(self.position, "position")
        self.color = _vec3(self.color, "color")

    def to_light(self, points: np.ndarray) -> np.ndarray:
        v = self.position - points
        n = np.linalg.norm(v, axis=-1, keepdims=True)
        return np.asarray(v / np.where(n > 0, n, 1.0))


Light = Union[DirectionalLight, PointLight]
"""A light the renderers take (``lights=``): a :class:`DirectionalLight` or a :class:`PointLight`."""


def three_point_lights(camera: Camera) -> List[DirectionalLight]:
    """The photographer's three-point rig for ``camera``: a key light from above the camera's
    left shoulder (intensity 0.8), a fill light from its lower right (0.35) and a back light
    from behind the subject (0.45), all directional and white. The default of
    :func:`render_mesh` when it frames the object itself (``camera=None``)."""
    forward = camera.forward
    right = np.cross(forward, camera.up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)

    # A light placed along towards_light, shining back.
    def shining(towards_light: np.ndarray, intensity: float) -> DirectionalLight:
        return DirectionalLight(direction=-np.asarray(towards_light, float), intensity=intensity)

    return [
        shining(-forward - 0.8 * right + 0.9 * up, 0.8),
        shining(-forward + 0.9 * right - 0.3 * up, 0.35),
        shining(forward + 0.6 * up, 0.45),
    ]
