"""Behavioural animation: flocking agents (boids). Exported through :mod:`shapekit.animate`."""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

from . import _checks, _core

__all__ = ["Flock"]


class Flock:
    """Autonomous agents that steer themselves from what they see around them.

    ``positions`` and ``velocities`` (n, 3) in m and m/s. Each agent looks at the others within
    ``radius`` (m): it moves away from those closer than ``separation_radius`` (the sum of
    (x_i - x_j)/|x_i - x_j|², weight ``separation``), matches their mean velocity (weight
    ``alignment``) and heads for their centre (weight ``cohesion``). ``obstacles``, a
    :class:`shapekit.RayScene`, are seen by a ray of ``lookahead`` metres along the velocity
    and turned away from with strength ``avoidance`` (1 - hit distance / lookahead), sideways
    along the surface normal (towards a fixed side when heading straight in). ``bounds`` (lower, upper corners) pull wandering agents back by
    ``bounds_weight`` per metre outside. The steering (m/s²) is clamped to ``max_force``, the
    speed to [``min_speed``, ``max_speed``]. Neighbours come from a uniform grid in C++,
    O(n k) per step for k neighbours, not O(n²)."""

    def __init__(
        self,
        positions: Any,
        velocities: Any,
        *,
        radius: float = 1.0,
        separation_radius: float = 0.5,
        separation: float = 1.0,
        alignment: float = 1.0,
        cohesion: float = 1.0,
        max_force: float = np.inf,
        min_speed: float = 0.0,
        max_speed: float = np.inf,
        obstacles: Any = None,
        lookahead: float = 1.0,
        avoidance: float = 0.0,
        bounds: Optional[Any] = None,
        bounds_weight: float = 1.0,
    ) -> None:
        self.positions = np.array(positions, dtype=float)
        self.velocities = np.array(velocities, dtype=float)
        for name, a in (("positions", self.positions), ("velocities", self.velocities)):
            if a.ndim != 2 or a.shape[1] != 3:
                raise ValueError(f"{name} must have shape (n, 3), got {a.shape}")
        if self.velocities.shape != self.positions.shape:
            raise ValueError(f"{len(self.positions)} positions but {len(self.velocities)} velocities")
        if obstacles is not None and not hasattr(obstacles, "_scene"):
            raise TypeError(f"obstacles must be a shapekit.RayScene, got {type(obstacles).__name__}")
        self.obstacles = obstacles
        self.rules = dict(
            radius=float(radius),
            separation_radius=float(separation_radius),
            separation=float(separation),
            alignment=float(alignment),
            cohesion=float(cohesion),
            max_force=min(float(max_force), 1e300),
            min_speed=float(min_speed),
            max_speed=min(float(max_speed), 1e300),
            lookahead=float(lookahead),
            avoidance=float(avoidance),
            bounds_weight=float(bounds_weight),
        )
        self.bounds = None
        if bounds is not None:
            lo, hi = (np.asarray(b, dtype=float).reshape(3) for b in bounds)
            self.bounds = (lo, hi)
        self.time = 0.0
        self.steering()  # validates the rules now rather than at the first step

    def _call(self, dt: float, n_steps: int, record_every: int, steering_only: bool) -> Any:
        r = self.rules
        scene = None if self.obstacles is None else self.obstacles._scene
        lo, hi = (None, None) if self.bounds is None else self.bounds
        return _core.animation.flock_simulate(
            self.positions,
            self.velocities,
            r["radius"],
            r["separation_radius"],
            r["separation"],
            r["alignment"],
            r["cohesion"],
            r["max_force"],
            r["min_speed"],
            r["max_speed"],
            scene,
            r["lookahead"],
            r["avoidance"],
            lo,
            hi,
            r["bounds_weight"],
            dt,
            n_steps,
            record_every,
            steering_only,
        )

    def steering(self) -> np.ndarray:
        """The steering accelerations (n, 3) in m/s² of the current state."""
        result = self._call(1.0, 0, 1, True)[0]
        return _checks.animate.flock_steering(result, self)

    def step(self, dt: float, n_steps: int = 1, *, record_every: int = 0) -> Optional[np.ndarray]:
        """Advance ``n_steps`` steps of ``dt`` seconds; with ``record_every`` = k > 0 returns
        the positions after every k-th step, (n_steps // k, n, 3)."""
        if int(n_steps) < 0:
            raise ValueError(f"n_steps must be >= 0, got {n_steps}")
        x, v, trajectory = self._call(float(dt), int(n_steps), max(1, int(record_every)), False)
        self.positions, self.velocities = x, v
        self.time += float(dt) * int(n_steps)
        return trajectory if record_every > 0 else None

    def run(self, dt: float, n_steps: int, *, record_every: int = 1) -> np.ndarray:
        """:meth:`step`, returning the recorded positions."""
        trajectory = self.step(dt, n_steps, record_every=max(1, int(record_every)))
        assert trajectory is not None  # recorded: record_every >= 1
        return trajectory

    def polarization(self) -> float:
        """|mean of the unit velocities|: 1 when all agents head the same way, near 0 when
        headings are random."""
        speed = np.linalg.norm(self.velocities, axis=1, keepdims=True)
        return float(np.linalg.norm(np.mean(self.velocities / np.where(speed > 0, speed, 1.0), axis=0)))
