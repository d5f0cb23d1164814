"""Procedural animation: rules and initial conditions run as a simulation.

Exported through :mod:`shapekit.animate`.
"""

from __future__ import annotations

from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

__all__ = ["Procedure", "ripple", "ripple_mode_angle"]

Rule = Callable[[Dict[str, np.ndarray], float, float], Optional[Mapping[str, Any]]]


class Procedure:
    """An animation driven by rules, not keys: the state (``initial``, a mapping of names to
    arrays, copied) is advanced by calling every rule in ``rules`` once per step as
    ``rule(state, t, dt)``; a rule returns a mapping of the entries it changes (merged into the
    state before the next rule runs) or None after editing the arrays in place. Rules work on
    whole arrays, so a step costs what the rules' numpy operations cost."""

    def __init__(self, initial: Mapping[str, Any], rules: Union[Rule, Sequence[Rule]]) -> None:
        if not isinstance(initial, Mapping) or not initial:
            raise ValueError("initial must be a non-empty mapping of names to arrays")
        self.state: Dict[str, np.ndarray] = {str(k): np.array(v, dtype=float) for k, v in initial.items()}
        self.rules = [rules] if callable(rules) else list(rules)
        if not self.rules or not all(callable(r) for r in self.rules):
            raise ValueError("rules must be a callable or a non-empty sequence of callables")
        self.time = 0.0

    def step(self, dt: float, n_steps: int = 1) -> "Procedure":
        """Advance ``n_steps`` steps of ``dt`` (the rules' time unit, usually seconds)."""
        dt = float(dt)
        if not dt > 0 or int(n_steps) < 0:
            raise ValueError(f"dt must be positive and n_steps >= 0, got {dt!r} and {n_steps!r}")
        for _ in range(int(n_steps)):
            for rule in self.rules:
                changed = rule(self.state, self.time, dt)
                if changed:
                    for name, value in changed.items():
                        if name not in self.state:
                            raise KeyError(
                                f"rule {getattr(rule, '__name__', rule)!r} set {name!r}, which the "
                                f"state does not have (it has {sorted(self.state)})"
                            )
                        self.state[name] = np.asarray(value, dtype=float)
            self.time += dt
        return self

    def run(
        self, dt: float, n_steps: int, record: Union[str, Sequence[str]], *, record_every: int = 1
    ) -> Union[np.ndarray, Dict[str, np.ndarray]]:
        """Advance ``n_steps`` steps, recording the state entries ``record`` after every
        ``record_every``-th step: one array (n_steps // record_every, ...) per name (a dict for
        several names, the array for one)."""
        names = [record] if isinstance(record, str) else list(record)
        for name in names:
            if name not in self.state:
                raise KeyError(f"cannot record {name!r}: the state has {sorted(self.state)}")
        every = max(1, int(record_every))
        frames: Dict[str, List[np.ndarray]] = {name: [] for name in names}
        for _ in range(int(n_steps) // every):
            self.step(dt, every)
            for name in names:
                frames[name].append(self.state[name].copy())
        out = {name: np.array(v) for name, v in frames.items()}
        return out[names[0]] if isinstance(record, str) else out


def ripple(
    rows: int,
    columns: int,
    *,
    spacing: float = 1.0,
    speed: float = 1.0,
    damping: float = 0.0,
    height: Any = None,
    velocity: Any = None,
) -> Procedure:
    """A procedural water surface: heights on a rows x columns grid (``spacing`` m apart) obey
    the wave equation h_tt = c² ∇² h - damping h_t with wave ``speed`` c (m/s), edges held at
    zero, stepped by central differences in time and space (leapfrog; stable while
    c dt / spacing <= 1/√2). ``height`` and ``velocity`` (rows, columns) are the initial
    conditions (zero when None). The state holds "height" and "velocity"; the mesh of a state is
    :func:`shapekit.animate.grid_mesh` with z = height."""
    rows, columns = int(rows), int(columns)
    if rows < 3 or columns < 3:
        raise ValueError(f"a ripple grid needs at least 3 x 3 points, got {rows} x {columns}")
    h0 = np.zeros((rows, columns)) if height is None else np.array(height, dtype=float)
    v0 = np.zeros((rows, columns)) if velocity is None else np.array(velocity, dtype=float)
    for name, a in (("height", h0), ("velocity", v0)):
        if a.shape != (rows, columns):
            raise ValueError(f"{name} must have shape ({rows}, {columns}), got {a.shape}")
    spacing, speed, damping = float(spacing), float(speed), float(damping)
    if not spacing > 0 or not speed > 0 or damping < 0:
        raise ValueError("spacing and speed must be positive and damping >= 0")

    def laplacian(h: np.ndarray) -> np.ndarray:
        out = np.zeros_like(h)
        out[1:-1, 1:-1] = (h[2:, 1:-1] + h[:-2, 1:-1] + h[1:-1, 2:] + h[1:-1, :-2] - 4 * h[1:-1, 1:-1]) / spacing**2
        return out

    def wave(state: Dict[str, np.ndarray], t: float, dt: float) -> Dict[str, np.ndarray]:
        if speed * dt / spacing > 1 / np.sqrt(2) + 1e-12:
            raise ValueError(f"dt = {dt} is unstable for the ripple: c dt / spacing must be <= 1/sqrt(2)")
        h, v = state["height"], state["velocity"]
        # Leapfrog in kick-drift form: v at half steps, h at whole steps (the damping implicit).
        v = (v + dt * speed**2 * laplacian(h)) / (1.0 + damping * dt)
        v[[0, -1], :] = 0.0
        v[:, [0, -1]] = 0.0
        return {"velocity": v, "height": h + dt * v}

    start = {"height": h0, "velocity": v0}
    return Procedure(start, wave)


def ripple_mode_angle(rows: int, columns: int, p: int, q: int, speed: float, spacing: float, dt: float) -> float:
    """The phase advanced per step by the standing mode sin(p π i/(rows-1)) sin(q π j/(columns-1))
    under :func:`ripple`'s scheme without damping: started at rest (the velocity being the one
    half a step before), its amplitude after n steps is cos((n + ½) θ) / cos(θ / 2) times the
    initial one, with cos θ = 1 - 2 r² (sin²(p π/(2 (rows-1))) + sin²(q π/(2 (columns-1)))) and
    r = c dt / spacing; θ / dt tends to the continuum's angular frequency c π √(p²/X² + q²/Y²)."""
    r = speed * dt / spacing
    s = np.sin(p * np.pi / (2 * (rows - 1))) ** 2 + np.sin(q * np.pi / (2 * (columns - 1))) ** 2
    return float(np.arccos(1 - 2 * r * r * s))
