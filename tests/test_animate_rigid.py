"""Rigid bodies: mass properties, torque-free rotation, contacts."""

import numpy as np
import pytest

import shapekit
from shapekit import animate, primitives


def test_mass_properties_of_a_box_and_a_sphere():
    a, b, c = 1.0, 2.0, 3.0
    props = animate.mass_properties(primitives.box((a, b, c), center=(1, -2, 0.5)), mass=6.0)
    assert props.volume == pytest.approx(6.0) and props.mass == pytest.approx(6.0)
    np.testing.assert_allclose(props.center, [1, -2, 0.5], atol=1e-12)
    np.testing.assert_allclose(
        props.inertia, 6.0 / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b]), atol=1e-12
    )
    ball = animate.mass_properties(primitives.icosphere(5, 2.0), density=1.0)
    assert ball.volume == pytest.approx(4 / 3 * np.pi * 8, rel=1e-3)
    np.testing.assert_allclose(ball.inertia, 0.4 * ball.mass * 4 * np.eye(3), rtol=2e-3, atol=1e-9)
    with pytest.raises(ValueError, match="closed and wound outward"):
        animate.mass_properties(shapekit.Mesh(primitives.box().vertices, primitives.box().faces[:, ::-1]))


def body_frame_omega(body):
    return body.rotation().T @ body.angular_velocity


def test_free_symmetric_top_precesses_at_the_analytic_rate():
    # I1 = I2 != I3: in the body frame omega turns about the symmetry axis at (I3 - I1) / I1 * w3.
    top = animate.RigidBody(primitives.box((1.0, 1.0, 3.0)), mass=2.0, angular_velocity=[0.3, 0.0, 2.0])
    i1, i3 = top.inertia[0, 0], top.inertia[2, 2]
    rate = (i3 - i1) / i1 * 2.0
    l0, e0 = top.angular_momentum.copy(), top.kinetic_energy()
    dt, n = 1e-3, 2000
    top.step(dt, n)
    w = body_frame_omega(top)
    turned = np.angle(np.exp(1j * (np.arctan2(w[1], w[0]) - rate * dt * n)))  # wrapped difference
    assert abs(turned) < 2e-2
    assert w[2] == pytest.approx(2.0, rel=1e-3)
    np.testing.assert_allclose(top.angular_momentum, l0, atol=1e-14)  # kept exactly
    assert top.kinetic_energy() == pytest.approx(e0, rel=1e-3)


def test_spin_about_the_intermediate_axis_flips_the_others_do_not():
    box = primitives.box((1.0, 2.0, 3.0))  # I_x > I_y > I_z: y is the intermediate axis
    flips = {}
    for axis in range(3):
        w = np.full(3, 0.01)
        w[axis] = 3.0
        body = animate.RigidBody(box, angular_velocity=w)
        signs = []
        for _ in range(40):
            body.step(5e-3, 50)
            signs.append(np.sign(body_frame_omega(body)[axis]))
        flips[axis] = len(set(signs)) > 1
    assert flips == {0: False, 1: True, 2: False}


def test_box_dropped_flat_bounces_without_turning():
    floor = shapekit.RayScene(shapekit.Mesh([[-5, -5, 0], [5, -5, 0], [5, 5, 0], [-5, 5, 0]], [[0, 1, 2, 3]]))
    cube = primitives.box(0.5, center=(0, 0, 1.25))
    body = animate.RigidBody(cube, gravity=animate.STANDARD_GRAVITY, colliders=floor, restitution=0.8)
    lowest = []
    for _ in range(1200):
        body.step(1e-3)
        lowest.append(body.mesh().vertices[:, 2].min())
    lowest = np.array(lowest)
    assert lowest.min() > -1e-6  # never through the floor
    assert body.contacts >= 1
    np.testing.assert_allclose(body.angular_momentum, 0.0, atol=1e-9)
    second = lowest[500:].max()  # rebound of the bottom face from its 1 m drop
    assert second == pytest.approx(0.64, rel=2e-2)


def test_tumbling_box_loses_energy_on_impact():
    floor = shapekit.RayScene(shapekit.Mesh([[-5, -5, 0], [5, -5, 0], [5, 5, 0], [-5, 5, 0]], [[0, 1, 2, 3]]))
    tilt = animate.quaternion_from_axis_angle([1, 1, 0], 0.5)
    body = animate.RigidBody(
        primitives.box(0.5),
        position=[0, 0, 1.0],
        orientation=tilt,
        gravity=animate.STANDARD_GRAVITY,
        colliders=floor,
        restitution=0.5,
        friction=0.5,
    )
    e0 = body.energy()
    body.step(1e-3, 1500)
    assert body.contacts >= 1
    assert body.energy() < e0
    assert body.mesh().vertices[:, 2].min() > -1e-6


# ---------------------------------------------------------------------------------- body-body
def _pair(u1, u2, m1=1.0, m2=1.0, e1=1.0, e2=1.0):
    """A small cube flying along x at a larger one: its leading face lies inside the other's,
    so the contact is a face on a face, along x through both centres (no torque)."""
    a = animate.RigidBody(primitives.box(0.4), mass=m1, position=[-0.6, 0, 0], velocity=[u1, 0, 0], restitution=e1)
    b = animate.RigidBody(primitives.box(0.6), mass=m2, position=[0.6, 0, 0], velocity=[u2, 0, 0], restitution=e2)
    return a, b, animate.RigidWorld([a, b])


def _step_until_contact(world, dt=1e-3, limit=2000):
    """Steps one at a time; returns the kinetic energy just before the step with the first
    contact (one step of free motion, no energy change: the bodies do not turn before it)."""
    for _ in range(limit):
        before = world.kinetic_energy()
        world.step(dt)
        if world.contacts:
            return before
    raise AssertionError("the bodies never met")


def test_equal_masses_head_on_exchange_velocities_elastically():
    # Newton's cradle in two bodies: with e = 1 and equal masses the velocities swap.
    a, b, world = _pair(2.0, 0.0)
    p0, l0 = world.momentum(), world.angular_momentum()
    e0 = _step_until_contact(world)
    world.step(1e-3, 200)
    assert world.contacts == 1
    np.testing.assert_allclose(world.momentum(), p0, atol=1e-12)
    assert world.kinetic_energy() == pytest.approx(e0, rel=1e-12)
    np.testing.assert_allclose(a.velocity, [0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(b.velocity, [2.0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(world.angular_momentum(), l0, atol=1e-12)
    np.testing.assert_allclose(a.angular_momentum, 0.0, atol=1e-12)
    assert b.position[0] - a.position[0] > 0.5  # apart again, no longer overlapping


@pytest.mark.parametrize("m1, m2", [(1.0, 3.0), (5.0, 1.0)])
def test_unequal_masses_follow_the_one_dimensional_elastic_formulas(m1, m2):
    u1, u2 = 1.5, -0.5
    a, b, world = _pair(u1, u2, m1, m2)
    p0 = world.momentum()
    e0 = _step_until_contact(world)
    v1 = ((m1 - m2) * u1 + 2 * m2 * u2) / (m1 + m2)
    v2 = ((m2 - m1) * u2 + 2 * m1 * u1) / (m1 + m2)
    np.testing.assert_allclose([a.velocity[0], b.velocity[0]], [v1, v2], atol=1e-12)
    np.testing.assert_allclose(world.momentum(), p0, atol=1e-12)
    assert world.kinetic_energy() == pytest.approx(e0, rel=1e-12)


@pytest.mark.parametrize("e", [0.0, 0.5])
def test_restitution_scales_the_separation_speed(e):
    # Newton's law of restitution: the separation speed is e times the approach speed; e = 0
    # leaves both at the centre-of-mass velocity. The energy lost is that of the relative
    # motion times 1 - e^2: (1/2) mu (u1 - u2)^2 (1 - e^2), mu the reduced mass.
    m1, m2, u1, u2 = 2.0, 1.0, 1.0, -1.0
    a, b, world = _pair(u1, u2, m1, m2, e1=e, e2=1.0)  # the pair takes the smaller e
    p0 = world.momentum()
    e0 = _step_until_contact(world)
    world.step(1e-3, 300)
    assert world.contacts == 1
    np.testing.assert_allclose(world.momentum(), p0, atol=1e-12)
    assert b.velocity[0] - a.velocity[0] == pytest.approx(e * (u1 - u2), abs=1e-12)
    reduced = m1 * m2 / (m1 + m2)
    assert e0 - world.kinetic_energy() == pytest.approx(0.5 * reduced * (u1 - u2) ** 2 * (1 - e * e), rel=1e-12)


def test_glancing_hit_on_a_box_keeps_momentum_and_elastic_energy():
    # An off-centre hit sets the struck box turning: energy moves into rotation, the totals stay.
    a = animate.RigidBody(
        primitives.icosphere(2, 0.3), mass=2.0, position=[-1.0, 0.25, 0.05], velocity=[1.5, 0, 0], restitution=1.0
    )
    b = animate.RigidBody(primitives.box((0.4, 0.8, 0.5)), mass=1.0, position=[0.0, -0.1, 0.0], restitution=1.0)
    world = animate.RigidWorld([a, b])
    p0, l0 = world.momentum(), world.angular_momentum()
    e0 = _step_until_contact(world)
    assert world.kinetic_energy() == pytest.approx(e0, rel=1e-12)
    assert np.linalg.norm(b.angular_velocity) > 0.1  # the struck box turns
    world.step(1e-3, 300)
    np.testing.assert_allclose(world.momentum(), p0, atol=1e-12)
    # The impulses keep L exactly; pushing the bodies apart shifts it by second-order amounts.
    np.testing.assert_allclose(world.angular_momentum(), l0, atol=1e-3 * np.linalg.norm(l0))


def test_a_box_dropped_on_a_resting_box_stays_on_top():
    floor = shapekit.RayScene(shapekit.Mesh([[-5, -5, 0], [5, -5, 0], [5, 5, 0], [-5, 5, 0]], [[0, 1, 2, 3]]))
    g = animate.STANDARD_GRAVITY
    low = animate.RigidBody(primitives.box(0.6), position=[0, 0, 0.3], gravity=g, colliders=floor, restitution=0.2)
    high = animate.RigidBody(primitives.box(0.4), position=[0.05, 0, 0.9], gravity=g, colliders=floor, restitution=0.2)
    world = animate.RigidWorld([low, high])
    world.step(1e-3, 600)
    assert world.contacts >= 1
    assert low.mesh().vertices[:, 2].min() > -1e-3
    # The upper box rests on the lower one: its bottom at the lower one's top, 0.6 m up.
    assert high.mesh().vertices[:, 2].min() == pytest.approx(0.6, abs=0.01)
    assert np.linalg.norm(high.velocity) < 0.05
    with pytest.raises(TypeError, match="RigidBody"):
        animate.RigidWorld([low, "box"])
