"""Behavioural animation: boids against the brute-force reference and their known invariants."""

import numpy as np
import pytest

import shapekit
from shapekit import animate, primitives
from shapekit.reference.animation import flock_steering


def random_flock(n=300, seed=0, **rules):
    rng = np.random.default_rng(seed)
    return animate.Flock(rng.uniform(-5, 5, (n, 3)), rng.normal(size=(n, 3)), **rules)


@pytest.mark.parametrize(
    "rules",
    [
        dict(radius=1.5, separation_radius=0.7),
        dict(radius=0.8, separation_radius=1.2, separation=2.0, alignment=0.5, cohesion=0.3, max_force=1.5),
        dict(radius=2.0, separation_radius=0.5, bounds=([-3, -3, -3], [3, 3, 3]), bounds_weight=2.0),
    ],
)
def test_steering_matches_brute_force(rules):
    f = random_flock(**rules)
    np.testing.assert_allclose(f.steering(), flock_steering(f), rtol=1e-10, atol=1e-10)


def test_alignment_keeps_momentum_and_aligns():
    # With every agent seeing every other one, alignment's pulls sum to zero: the mean velocity
    # stays, and headings converge.
    f = random_flock(60, radius=100.0, separation=0.0, cohesion=0.0, alignment=1.0)
    mean = f.velocities.mean(axis=0)
    before = f.polarization()
    f.step(0.05, 200)
    np.testing.assert_allclose(f.velocities.mean(axis=0), mean, atol=1e-12)
    assert before < 0.5 and f.polarization() > 0.999


def test_cohesion_centroid_moves_with_the_mean_velocity():
    f = random_flock(60, radius=100.0, separation=0.0, alignment=0.0, cohesion=0.5)
    c0, mean = f.positions.mean(axis=0), f.velocities.mean(axis=0)
    f.step(0.01, 300)
    np.testing.assert_allclose(f.positions.mean(axis=0), c0 + 3.0 * mean, atol=1e-10)


def pair_distances(x):
    d = np.linalg.norm(x[:, None] - x[None], axis=2)
    np.fill_diagonal(d, np.inf)
    return d


def test_separation_spreads_a_crowd():
    rng = np.random.default_rng(2)
    f = animate.Flock(
        rng.uniform(-0.5, 0.5, (80, 3)),
        np.zeros((80, 3)),
        radius=1.0,
        separation_radius=1.0,
        separation=1.0,
        alignment=0.0,
        cohesion=0.0,
        max_speed=1.0,
    )
    closest = pair_distances(f.positions).min()
    f.step(0.02, 200)
    assert pair_distances(f.positions).min() > 3 * closest


def test_agents_avoid_an_obstacle_in_their_way():
    wall = primitives.box((1.0, 6.0, 6.0), center=(5.0, 0.0, 0.0))
    scene = shapekit.RayScene(wall)
    rng = np.random.default_rng(4)
    start = np.column_stack([np.zeros(40), rng.uniform(-1.5, 1.5, 40), rng.uniform(-1.5, 1.5, 40)])
    heading = np.tile([1.0, 0.0, 0.0], (40, 1))
    rules = dict(radius=0.5, separation_radius=0.3, alignment=0.0, cohesion=0.0, min_speed=1.0, max_speed=1.0)
    blind = animate.Flock(start, heading, **rules)
    seeing = animate.Flock(start, heading, obstacles=scene, lookahead=3.0, avoidance=8.0, **rules)
    inside_blind = scene.contains(blind.run(0.05, 200).reshape(-1, 3)).any()
    path = seeing.run(0.05, 200)
    assert inside_blind  # flying straight, they hit the wall
    assert not scene.contains(path.reshape(-1, 3)).any()
    np.testing.assert_allclose(np.linalg.norm(seeing.velocities, axis=1), 1.0)


def test_agents_on_the_lowest_cell_boundary_see_their_neighbours():
    # The lowest agent's cell comes out of (z - (z - radius)) / radius, which rounds below 1 for
    # z = -5, radius = 0.3; its neighbours lie in the cells above it.
    x = np.array([[0.0, 0.0, -5.0], [0.1, 0.1, -4.75], [0.2, -0.1, -4.72], [5.0, 5.0, 5.0]])
    f = animate.Flock(x, np.ones((4, 3)), radius=0.3, separation_radius=0.3)
    np.testing.assert_allclose(f.steering(), flock_steering(f), rtol=1e-12, atol=1e-12)
    rng = np.random.default_rng(7)
    big = animate.Flock(rng.uniform(-5, 5, (4000, 3)), rng.normal(size=(4000, 3)), radius=0.3, separation_radius=0.15)
    np.testing.assert_allclose(big.steering(), flock_steering(big), rtol=1e-10, atol=1e-10)


def test_large_flock_runs_on_the_grid():
    # 20 000 agents: a brute-force step would compare 4e8 pairs; the grid sees only neighbours.
    f = random_flock(20000, seed=7, radius=0.3, separation_radius=0.15, max_speed=2.0)
    f.step(0.05, 3)
    assert np.isfinite(f.positions).all()
    sub = animate.Flock(f.positions[:500], f.velocities[:500], radius=0.3, separation_radius=0.15)
    np.testing.assert_allclose(sub.steering(), flock_steering(sub), rtol=1e-10, atol=1e-10)


def test_bad_rules_are_named():
    with pytest.raises(ValueError, match="radius must be positive"):
        random_flock(10, radius=0.0)
    with pytest.raises(ValueError, match="min_speed exceeds max_speed"):
        random_flock(10, min_speed=2.0, max_speed=1.0)
    with pytest.raises(ValueError, match="velocities"):
        animate.Flock(np.zeros((3, 3)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="cohesion must be >= 0"):
        random_flock(10, cohesion=-1.0)
