"""The :class:`Camera`: view, projection and viewport matrices, projection of points, vanishing points and
the classic one-, two- and three-point set-ups (conventions in :mod:`shapekit.rendering`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from .. import _core, transform

MAX_IMAGE_SIZE = 16384


def _vec3(value: Any, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (3,):
        raise ValueError(f"{name} must have shape (3,), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    return arr


def _size(value: Any, name: str) -> int:
    if isinstance(value, bool) or int(value) != value:
        raise ValueError(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if not 1 <= v <= MAX_IMAGE_SIZE:
        raise ValueError(f"{name} must be between 1 and {MAX_IMAGE_SIZE} pixels, got {v}")
    return v


_MAX_DEPTH_RATIO = 1e12


@dataclass
class Camera:
    """A pinhole (perspective) or orthographic camera and its image.

    ``position`` (the eye), ``target`` (the point looked at) and ``up`` are world-space
    3-vectors. ``fov_y`` is the full vertical field of view in **radians** (as
    :func:`shapekit.transform.perspective`); set ``ortho_height`` (the full height of the
    view window in world units, width = height * aspect) for an orthographic camera instead.
    ``near`` and ``far`` are distances along the view direction with ``0 < near < far``.
    ``width`` x ``height`` is the image size in pixels (1 .. 16384 each).

    Invalid cameras raise ValueError: near <= 0 or far <= near, far / near above 1e12, a zero-size image, eye ==
    target, ``up`` parallel to the view direction, non-finite values.
    """

    position: Any = (0.0, 0.0, 3.0)
    target: Any = (0.0, 0.0, 0.0)
    up: Any = (0.0, 1.0, 0.0)
    fov_y: float = math.radians(45.0)
    near: float = 0.1
    far: float = 100.0
    width: int = 256
    height: int = 256
    ortho_height: Optional[float] = None

    def __post_init__(self) -> None:
        self.position = _vec3(self.position, "position")
        self.target = _vec3(self.target, "target")
        self.up = _vec3(self.up, "up")
        self.width = _size(self.width, "width")
        self.height = _size(self.height, "height")
        self.near, self.far = float(self.near), float(self.far)
        if not (math.isfinite(self.near) and math.isfinite(self.far)) or not 0.0 < self.near < self.far:
            raise ValueError(f"Camera: need 0 < near < far, got near={self.near}, far={self.far}")
        if self.far / self.near > _MAX_DEPTH_RATIO:
            # The projection's depth terms scale with near / far: beyond this every depth rounds
            # to one value (or underflows) and the image is silently wrong.
            raise ValueError(
                f"Camera: far / near = {self.far / self.near:.3g} exceeds {_MAX_DEPTH_RATIO:.0e}, "
                f"which leaves no depth resolution; raise near (got near={self.near}, far={self.far})"
            )
        if self.ortho_height is not None:
            self.ortho_height = float(self.ortho_height)
            if not (math.isfinite(self.ortho_height) and self.ortho_height > 0):
                raise ValueError(f"Camera: ortho_height must be positive, got {self.ortho_height}")
        else:
            self.fov_y = float(self.fov_y)
            if not 0.0 < self.fov_y < math.pi:
                raise ValueError(f"Camera: fov_y must be in (0, pi) radians, got {self.fov_y}")
        _ = self.view_matrix  # validates eye != target and up not parallel to the view direction

    # ------------------------------------------------------------------ matrices
    @property
    def orthographic(self) -> bool:
        return self.ortho_height is not None

    @property
    def aspect(self) -> float:
        return self.width / self.height

    @property
    def forward(self) -> np.ndarray:
        """Unit view direction (target - position)."""
        d = np.asarray(self.target - self.position, dtype=np.float64)
        unit: np.ndarray = d / np.linalg.norm(d)
        return unit

    @property
    def view_matrix(self) -> np.ndarray:
        """(4, 4) world -> camera (``transform.look_at``)."""
        return transform.look_at(self.position, self.target, self.up)

    @property
    def projection_matrix(self) -> np.ndarray:
        """(4, 4) camera -> clip space (OpenGL)."""
        if self.ortho_height is not None:  # orthographic
            top = self.ortho_height / 2.0
            right = top * self.aspect
            return transform.orthographic(-right, right, -top, top, self.near, self.far)
        return transform.perspective(self.fov_y, self.aspect, self.near, self.far)

    @property
    def viewport_matrix(self) -> np.ndarray:
        """(4, 4) NDC -> pixels (x right, y down, depth [0, 1]); see ``transform.viewport``."""
        return transform.viewport(self.width, self.height)

    @property
    def clip_matrix(self) -> np.ndarray:
        """(4, 4) world -> clip space: ``projection_matrix @ view_matrix``."""
        matrix: np.ndarray = self.projection_matrix @ self.view_matrix
        return matrix

    def to_clip(self, points: Any) -> np.ndarray:
        """(n, 4) homogeneous clip coordinates of (n, 3) world points."""
        pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
        return _core.render.world_to_clip(pts, np.ascontiguousarray(self.clip_matrix))

    def project(self, points: Any) -> np.ndarray:
        """(n, 3) float64 ``(x_px, y_px, z_ndc)`` of (n, 3) world points.

        ``x_px``, ``y_px`` are pixel coordinates (``floor`` gives the column and row, row 0 at
        the top), ``z_ndc`` the depth the z-buffer stores (-1 on the near plane, +1 on the
        far plane). Points on or behind the eye plane (w <= 0) give NaN rows."""
        clip = self.to_clip(points)
        w = clip[:, 3]
        out = np.full((len(clip), 3), np.nan)
        ok = w > 0
        ndc = clip[ok, :3] / w[ok, None]
        out[ok, 0] = (ndc[:, 0] + 1.0) * (0.5 * self.width)
        out[ok, 1] = (1.0 - ndc[:, 1]) * (0.5 * self.height)
        out[ok, 2] = ndc[:, 2]
        return out

    def linear_depth(self, depth: Any) -> np.ndarray:
        """Distances along the view axis of NDC depths (``inf`` stays ``inf``)."""
        z = np.asarray(depth, dtype=np.float64)
        n, f = self.near, self.far
        with np.errstate(divide="ignore", invalid="ignore"):
            if self.orthographic:
                out = (z * (f - n) + (f + n)) / 2.0
            else:
                out = 2.0 * f * n / ((f + n) - z * (f - n))
        return np.where(np.isinf(z), np.inf, out)

    def vanishing_point(self, direction: Any) -> Optional[np.ndarray]:
        """Pixel ``(x, y)`` where image lines of world direction ``direction`` meet, or None.

        It is the projection of the point at infinity ``(d, 0)``; lines parallel to the image
        plane (and every line under an orthographic camera) have none."""
        d = _vec3(direction, "direction")
        if self.orthographic:
            return None
        clip = self.clip_matrix @ np.append(d, 0.0)
        if abs(clip[3]) < 1e-12 * np.linalg.norm(clip):
            return None
        ndc = clip[:3] / clip[3]
        return np.array([(ndc[0] + 1.0) * 0.5 * self.width, (1.0 - ndc[1]) * 0.5 * self.height])

    def principal_vanishing_points(self, tol: float = 1e-9) -> int:
        """How many of the x, y, z axes the image plane cuts: 1, 2 or 3 point perspective.

        The image plane is perpendicular to the view direction ``d``; it cuts axis ``e_i``
        iff ``d . e_i != 0``, and exactly those axis directions get a finite vanishing point."""
        return int(np.sum(np.abs(self.forward) > tol))

    # ------------------------------------------------------------------ classic set-ups
    @classmethod
    def one_point(cls, target: Any = (0.0, 0.0, 0.0), distance: float = 3.0, axis: int = 2, **kwargs: Any) -> "Camera":
        """One-point perspective: the view direction is the principal axis ``axis`` (-axis).

        The image plane is parallel to the other two axes and cuts only ``axis``: lines along
        ``axis`` converge to one vanishing point (the image centre), the others stay parallel."""
        t = _vec3(target, "target")
        d = np.zeros(3)
        d[axis] = 1.0
        up = np.array([0.0, 0.0, 1.0]) if axis == 1 else np.array([0.0, 1.0, 0.0])
        return cls(position=t + distance * d, target=t, up=up, **kwargs)

    @classmethod
    def two_point(
        cls, target: Any = (0.0, 0.0, 0.0), distance: float = 3.0, azimuth: float = math.radians(30.0), **kwargs: Any
    ) -> "Camera":
        """Two-point perspective: a horizontal view direction at ``azimuth`` (radians, not a
        multiple of pi/2) from the +z axis about the vertical y axis.

        The image plane is vertical and cuts x and z: lines along x and along z converge to
        two vanishing points on the horizon; vertical (y) lines stay parallel."""
        if abs(math.sin(azimuth)) < 1e-9 or abs(math.cos(azimuth)) < 1e-9:
            raise ValueError("two_point: azimuth must not be a multiple of pi/2 (that is one-point perspective)")
        t = _vec3(target, "target")
        d = np.array([math.sin(azimuth), 0.0, math.cos(azimuth)])
        return cls(position=t + distance * d, target=t, up=(0.0, 1.0, 0.0), **kwargs)

    @classmethod
    def three_point(
        cls,
        target: Any = (0.0, 0.0, 0.0),
        distance: float = 3.0,
        azimuth: float = math.radians(30.0),
        elevation: float = math.radians(30.0),
        **kwargs: Any,
    ) -> "Camera":
        """Three-point perspective: the eye is raised by ``elevation`` (radians, 0 < |e| < pi/2)
        above the horizontal direction at ``azimuth``; the view direction has three non-zero
        components, so the image plane cuts all three axes and each gets a vanishing point."""
        if abs(math.sin(azimuth)) < 1e-9 or abs(math.cos(azimuth)) < 1e-9:
            raise ValueError("three_point: azimuth must not be a multiple of pi/2")
        if not 1e-9 < abs(elevation) < math.pi / 2 - 1e-9:
            raise ValueError("three_point: elevation must be strictly between 0 and pi/2 in magnitude")
        t = _vec3(target, "target")
        ce = math.cos(elevation)
        d = np.array([ce * math.sin(azimuth), math.sin(elevation), ce * math.cos(azimuth)])
        return cls(position=t + distance * d, target=t, up=(0.0, 1.0, 0.0), **kwargs)

    @classmethod
    def framing(cls, vertices: Any, direction: Any = (1.0, 0.8, 1.6), **kwargs: Any) -> "Camera":
        """A perspective camera looking at the bounding sphere of ``vertices`` from ``direction``."""
        v = np.asarray(vertices, dtype=np.float64)
        centre = (v.min(0) + v.max(0)) / 2.0
        radius = float(np.linalg.norm(v - centre, axis=1).max()) or 1.0
        fov = kwargs.pop("fov_y", math.radians(40.0))
        dist = radius / math.sin(fov / 2.0) * 1.05
        d = _vec3(direction, "direction")
        d = d / np.linalg.norm(d)
        up = kwargs.pop("up", (0.0, 1.0, 0.0))
        return cls(
            position=centre + dist * d,
            target=centre,
            up=up,
            fov_y=fov,
            near=kwargs.pop("near", max(dist - 2 * radius, dist * 1e-3)),
            far=kwargs.pop("far", dist + 2 * radius),
            **kwargs,
        )
