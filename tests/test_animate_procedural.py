"""Procedural animation: rules and initial conditions driving a simulation."""

import math

import numpy as np
import pytest

from shapekit import animate


def test_rules_run_in_order_from_the_initial_conditions():
    # Two rules: a constant acceleration kicks the velocity, then a drift moves the position.
    def kick(state, t, dt):
        return {"v": state["v"] + dt * np.array([0.0, 0.0, -10.0])}

    def drift(state, t, dt):
        state["x"] += dt * state["v"]  # in place

    p = animate.Procedure({"x": [[0.0, 0.0, 0.0]], "v": [[1.0, 0.0, 5.0]]}, [kick, drift])
    path = p.run(0.1, 10, "x")
    k = np.arange(1, 11)
    np.testing.assert_allclose(path[:, 0, 2], 5 * 0.1 * k - 10 * 0.01 * k * (k + 1) / 2, atol=1e-12)
    np.testing.assert_allclose(path[:, 0, 0], 0.1 * k, atol=1e-12)
    assert p.time == pytest.approx(1.0)
    both = p.run(0.1, 4, ["x", "v"], record_every=2)
    assert both["x"].shape == (2, 1, 3) and both["v"].shape == (2, 1, 3)


def test_rule_errors_are_named():
    with pytest.raises(KeyError, match="'y'"):
        animate.Procedure({"x": [0.0]}, lambda s, t, dt: {"y": 1.0}).step(0.1)
    with pytest.raises(KeyError, match="cannot record 'z'"):
        animate.Procedure({"x": [0.0]}, lambda s, t, dt: None).run(0.1, 1, "z")
    with pytest.raises(ValueError, match="rules"):
        animate.Procedure({"x": [0.0]}, [])


def test_ripple_standing_mode_follows_its_discrete_frequency():
    rows, cols, p, q = 21, 31, 2, 3
    i, j = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    mode = np.sin(p * np.pi * i / (rows - 1)) * np.sin(q * np.pi * j / (cols - 1))
    speed, spacing, dt = 1.5, 0.1, 0.02
    sim = animate.ripple(rows, cols, spacing=spacing, speed=speed, height=mode)
    heights = sim.run(dt, 400, "height")
    theta = animate.ripple_mode_angle(rows, cols, p, q, speed, spacing, dt)
    n = np.arange(1, 401)
    amplitude = np.cos((n + 0.5) * theta) / np.cos(theta / 2)
    np.testing.assert_allclose(heights, amplitude[:, None, None] * mode, atol=1e-9)
    # and the discrete frequency is the continuum's c pi sqrt(p^2/X^2 + q^2/Y^2) to O(h^2)
    omega = speed * np.pi * math.hypot(p / ((rows - 1) * spacing), q / ((cols - 1) * spacing))
    assert theta / dt == pytest.approx(omega, rel=1e-2)


def test_ripple_damping_loses_energy_and_unstable_steps_are_refused():
    rows = cols = 15
    bump = np.zeros((rows, cols))
    bump[7, 7] = 1.0
    sim = animate.ripple(rows, cols, speed=1.0, damping=0.5, height=bump)
    sim.step(0.1, 300)
    assert np.abs(sim.state["height"]).max() < 0.05
    with pytest.raises(ValueError, match="unstable"):
        animate.ripple(rows, cols, speed=1.0).step(1.0)
