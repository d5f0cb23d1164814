"""Physically based animation: forces, integrators, collisions, mass-spring cloth."""

import math

import numpy as np
import pytest

import shapekit
from shapekit import animate
from shapekit.reference.animation import particle_accelerations, particle_steps


def random_system(integrator="semi-implicit-euler", seed=0):
    rng = np.random.default_rng(seed)
    n = 40
    x = rng.normal(size=(n, 3))
    v = rng.normal(size=(n, 3))
    springs = np.array([[i, (i * 7 + 3) % n] for i in range(n) if i != (i * 7 + 3) % n])
    fixed = np.zeros(n, bool)
    fixed[[0, 5]] = True
    return animate.ParticleSystem(
        x,
        v,
        rng.uniform(0.5, 2.0, n),
        fixed=fixed,
        gravity=[0.1, -0.3, -9.8],
        drag=0.2,
        springs=springs,
        rest_lengths=rng.uniform(0.5, 1.5, len(springs)),
        stiffness=rng.uniform(1, 20, len(springs)),
        damping=0.3,
        attractors=[[3.0, 0.0, 0.0], [-2.0, 1.0, 4.0]],
        attractor_strengths=[2.0, 0.5],
        integrator=integrator,
    )


def test_accelerations_match_numpy_reference():
    s = random_system()
    external = np.random.default_rng(1).normal(size=(s.n_particles, 3))
    np.testing.assert_allclose(
        s.accelerations(external),
        particle_accelerations(s, s.positions, s.velocities, external),
        rtol=1e-11,
        atol=1e-11,
    )
    assert np.all(s.accelerations()[s.fixed] == 0)


@pytest.mark.parametrize("integrator", animate.INTEGRATORS)
def test_integrators_match_numpy_reference(integrator):
    s = random_system(integrator)
    x, v = particle_steps(s, 1e-3, 25)
    s.step(1e-3, 25)
    np.testing.assert_allclose(s.positions, x, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(s.velocities, v, rtol=1e-10, atol=1e-10)
    assert s.time == pytest.approx(0.025)


@pytest.mark.parametrize("integrator", animate.INTEGRATORS)
def test_projectile_matches_the_closed_forms(integrator):
    # Constant acceleration: Verlet and RK4 are exact; the Euler methods are off by one step's
    # worth of g dt t / 2, with opposite signs: x_n = x0 + v0 t + g dt^2 n (n -/+ 1) / 2.
    g = np.array([0.0, 0.0, -9.81])
    x0, v0 = np.array([[0.0, 0.0, 10.0]]), np.array([[3.0, 1.0, 5.0]])
    s = animate.ParticleSystem(x0, v0, gravity=g, integrator=integrator)
    dt, n = 0.01, 200
    path = s.run(dt, n)
    k = np.arange(1, n + 1)[:, None]
    shift = {"euler": -1, "semi-implicit-euler": 1}.get(integrator, 0)
    expected = x0 + v0 * k * dt + g * dt * dt * k * (k + shift) / 2
    np.testing.assert_allclose(path[:, 0], expected, atol=1e-10)
    np.testing.assert_allclose(s.velocities[0], v0[0] + g * n * dt, atol=1e-10)


def oscillator(integrator, amplitude=0.2, k=4.0, m=1.0):
    # A particle on a spring of rest length 1 to an anchor at the origin, moving along x.
    return animate.ParticleSystem(
        [[0, 0, 0], [1 + amplitude, 0, 0]],
        masses=[1.0, m],
        fixed=[True, False],
        springs=[[0, 1]],
        rest_lengths=[1.0],
        stiffness=k,
        integrator=integrator,
    )


def test_explicit_euler_gains_energy_by_its_known_factor():
    # For the linear oscillator explicit Euler multiplies the energy by exactly 1 + (w dt)^2 a step.
    s = oscillator("euler")
    dt, n = 0.01, 500
    e0 = s.energy()
    s.step(dt, n)
    assert s.energy() / e0 == pytest.approx((1 + 4.0 * dt * dt) ** n, rel=1e-9)


def test_rk4_follows_the_analytic_oscillation_and_symplectic_methods_keep_energy():
    w = 2.0
    dt, n = 0.01, 1000
    s = oscillator("rk4")
    path = s.run(dt, n)
    t = dt * np.arange(1, n + 1)
    np.testing.assert_allclose(path[:, 1, 0], 1 + 0.2 * np.cos(w * t), atol=1e-7)
    for integrator in ("semi-implicit-euler", "verlet"):
        s = oscillator(integrator)
        e0 = s.energy()
        energies = []
        for _ in range(100):
            s.step(dt, 100)
            energies.append(s.energy())
        # bounded, O((w dt)) relative wobble, no drift over 10 000 steps
        assert np.max(np.abs(np.array(energies) / e0 - 1)) < 0.02
        assert abs(energies[-1] / e0 - 1) < 0.02


def orbit(integrator):
    # A circular orbit of radius 1 about G M = 1: speed 1, period 2 pi.
    return animate.ParticleSystem(
        [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]], attractors=[[0, 0, 0]], attractor_strengths=[1.0], integrator=integrator
    )


def test_orbits_energy_and_angular_momentum():
    n = 2000
    dt = 2 * math.pi / n
    s = orbit("rk4")
    s.step(dt, n)
    np.testing.assert_allclose(s.positions[0], [1, 0, 0], atol=1e-9)
    for integrator in ("semi-implicit-euler", "verlet"):
        s = orbit(integrator)
        l0 = np.cross(s.positions[0], s.velocities[0])
        e0 = s.energy()
        s.step(dt, 5 * n)
        # central force: both conserve angular momentum to rounding, and energy stays close
        np.testing.assert_allclose(np.cross(s.positions[0], s.velocities[0]), l0, atol=1e-10)
        assert abs(s.energy() - e0) < 5e-3
    s = orbit("euler")
    s.step(2 * math.pi / 200, 200)
    assert np.linalg.norm(s.positions[0]) > 1.05 and s.energy() > -0.5 + 0.01  # spirals outwards


@pytest.mark.parametrize("integrator", animate.INTEGRATORS)
def test_internal_forces_keep_momentum(integrator):
    rng = np.random.default_rng(3)
    x = rng.normal(size=(12, 3))
    springs = np.array([[i, j] for i in range(12) for j in range(i + 1, 12) if (i + j) % 3 == 0])
    s = animate.ParticleSystem(
        x,
        rng.normal(size=(12, 3)),
        rng.uniform(1, 3, 12),
        springs=springs,
        stiffness=30.0,
        damping=0.5,
        integrator=integrator,
    )
    p0 = s.momentum()
    s.step(1e-3, 2000)
    np.testing.assert_allclose(s.momentum(), p0, atol=1e-10)


def ground(size=10.0):
    return shapekit.Mesh([[-size, -size, 0], [size, -size, 0], [size, size, 0], [-size, size, 0]], [[0, 1, 2, 3]])


def test_ball_bounces_to_restitution_squared_height():
    scene = shapekit.RayScene(ground())
    e = 0.8
    s = animate.ParticleSystem(
        [[0.0, 0.0, 1.0]], gravity=animate.STANDARD_GRAVITY, colliders=scene, restitution=e, integrator="verlet"
    )
    dt = 1e-4
    path = s.run(dt, 12000)[:, 0, 2]
    assert path.min() > -1e-9
    fall = math.sqrt(2 / 9.80665)
    first = round(fall / dt)
    assert path[first - 20 : first + 20].min() < 2e-3  # lands when free fall says
    second_peak = path[first + 50 : first + int(2.2 * e * fall / dt)].max()
    assert second_peak == pytest.approx(e * e, rel=5e-3)  # rebounds to e^2 of the height
    assert s.collisions >= 2


def test_fast_particles_do_not_tunnel_through_a_thin_open_surface():
    scene = shapekit.RayScene(ground())
    rng = np.random.default_rng(5)
    x = np.column_stack([rng.uniform(-1, 1, 50), rng.uniform(-1, 1, 50), rng.uniform(0.1, 1, 50)])
    v = np.column_stack([rng.normal(size=50), rng.normal(size=50), -rng.uniform(200, 1000, 50)])
    s = animate.ParticleSystem(x, v, colliders=scene, restitution=0.5)
    path = s.run(0.01, 20)  # each step travels metres, the plane has no thickness
    assert np.all(path[..., 2] > -1e-9)
    assert s.collisions >= 50
    # restitution: normal speed scaled by e, tangential kept without friction
    np.testing.assert_allclose(s.velocities[:, 2], -0.5 * v[:, 2], rtol=1e-9)
    np.testing.assert_allclose(s.velocities[:, :2], v[:, :2], rtol=1e-12)


def test_friction_and_restitution_zero_make_a_particle_stick():
    scene = shapekit.RayScene(ground())
    s = animate.ParticleSystem(
        [[0.0, 0.0, 0.5]],
        [[2.0, 0.0, -1.0]],
        gravity=animate.STANDARD_GRAVITY,
        colliders=scene,
        restitution=0.0,
        friction=1.0,
    )
    s.step(1e-3, 2000)
    np.testing.assert_allclose(s.velocities[0], 0.0, atol=1e-6)
    assert 0.0 < s.positions[0, 2] < 1e-5


def test_cloth_springs_on_a_grid_have_the_counted_sets():
    r, c = 6, 9
    sets = animate.cloth_springs(animate.grid_mesh(r, c))
    assert len(sets["structural"]) == r * (c - 1) + c * (r - 1)
    assert len(sets["shear"]) == 2 * (r - 1) * (c - 1)
    assert len(sets["bend"]) == r * (c - 2) + c * (r - 2)
    np.testing.assert_array_equal(
        np.abs(sets["bend"][:, 1] - sets["bend"][:, 0]) % c == 0,
        np.abs(sets["bend"][:, 1] - sets["bend"][:, 0]) == 2 * c,
    )


def test_hanging_cloth_reaches_static_equilibrium():
    rows = cols = 8
    grid = animate.grid_mesh(rows, cols, (1.0, 1.0))
    corners = [(rows - 1) * cols, rows * cols - 1]  # the two corners at +y
    s = animate.cloth(grid, mass=2.0, stiffness=100.0, damping=0.5, fixed=corners, drag=0.05, gravity=[0.0, -9.81, 0.0])
    s.step(2e-3, 6000)
    free = ~s.fixed
    assert np.abs(s.velocities[free]).max() < 1e-3
    assert np.abs(s.accelerations()[free]).max() < 1e-2
    # The springs carry the whole weight to the pins: the cloth pulls them down by its weight.
    pins_only = animate.ParticleSystem(
        s.positions, masses=s.masses, springs=s.springs, rest_lengths=s.rest_lengths, stiffness=s.stiffness
    )
    pull = (pins_only.accelerations() * s.masses[:, None])[s.fixed].sum(axis=0)
    np.testing.assert_allclose(pull, [0.0, -2.0 * (rows * cols - 2) / (rows * cols) * 9.81, 0.0], atol=2e-3)


def test_cloth_drapes_over_a_sphere_without_passing_through():
    scene = shapekit.RayScene()
    scene.add_sphere(0.5)
    grid = animate.grid_mesh(12, 12, (1.6, 1.6), center=(0, 0, 0.6))
    s = animate.cloth(
        grid,
        mass=1.0,
        stiffness=20.0,
        damping=0.05,
        gravity=animate.STANDARD_GRAVITY,
        colliders=scene,
        restitution=0.0,
        friction=0.3,
    )
    path = s.run(1e-3, 1500, record_every=50)
    radius = np.linalg.norm(path, axis=2)
    assert radius.min() > 0.5 - 1e-5
    assert s.positions[:, 2].min() < 0.3  # the overhanging edges sagged


def test_bad_input_names_what_is_wrong():
    with pytest.raises(ValueError, match="spring 1 joins particles"):
        animate.ParticleSystem(np.zeros((3, 3)), springs=[[0, 1], [1, 3]])
    with pytest.raises(ValueError, match="mass of particle 1"):
        animate.ParticleSystem(np.zeros((2, 3)), masses=[1.0, -1.0]).step(0.1)
    with pytest.raises(ValueError, match="integrator"):
        animate.ParticleSystem(np.zeros((2, 3)), integrator="leapfrog")
    with pytest.raises(ValueError, match="dt must be positive"):
        animate.ParticleSystem(np.zeros((2, 3))).step(0.0)
    with pytest.raises(ValueError, match="position of entry 1"):
        animate.ParticleSystem([[0, 0, 0], [np.nan, 0, 0]]).step(0.1)
    with pytest.raises(TypeError, match="RayScene"):
        animate.ParticleSystem(np.zeros((2, 3)), colliders=ground())


def test_checked_mode_compares_with_the_reference():
    s = random_system()
    with shapekit.checked():
        s.accelerations()


def test_particles_with_a_radius_rest_that_far_from_the_surface():
    scene = shapekit.RayScene(ground())
    rng = np.random.default_rng(8)
    x = np.column_stack([rng.uniform(-1, 1, 30), rng.uniform(-1, 1, 30), rng.uniform(0.3, 1.0, 30)])
    s = animate.ParticleSystem(x, gravity=animate.STANDARD_GRAVITY, colliders=scene, restitution=0.0, radius=0.1)
    path = s.run(1e-3, 1500)
    assert path[..., 2].min() > 0.1 - 1e-9
    np.testing.assert_allclose(s.positions[:, 2], 0.1, atol=1e-4)
    sphere = shapekit.RayScene()
    sphere.add_sphere(0.5)
    grid = animate.grid_mesh(10, 10, (1.4, 1.4), center=(0, 0, 0.7))
    sheet = animate.cloth(
        grid,
        mass=1.0,
        stiffness=20.0,
        damping=0.05,
        gravity=animate.STANDARD_GRAVITY,
        colliders=sphere,
        restitution=0.0,
        friction=0.3,
        radius=0.05,
    )
    path = sheet.run(1e-3, 800, record_every=20)
    assert np.linalg.norm(path, axis=2).min() > 0.55 - 1e-6
    with pytest.raises(ValueError, match="radius"):
        animate.ParticleSystem(x, radius=-1.0)
