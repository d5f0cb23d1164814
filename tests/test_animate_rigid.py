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
    np.testing.assert_allclose(props.inertia, 6.0 / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b]),
                               atol=1e-12)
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
    turned = np.angle(np.exp(1j * (np.arctan2(w[1], w[0]) - rate * dt * n)))   # wrapped difference
    assert abs(turned) < 2e-2
    assert w[2] == pytest.approx(2.0, rel=1e-3)
    np.testing.assert_allclose(top.angular_momentum, l0, atol=1e-14)   # kept exactly
    assert top.kinetic_energy() == pytest.approx(e0, rel=1e-3)


def test_spin_about_the_intermediate_axis_flips_the_others_do_not():
    box = primitives.box((1.0, 2.0, 3.0))       # I_x > I_y > I_z: y is the intermediate axis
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
    assert lowest.min() > -1e-6                      # never through the floor
    assert body.contacts >= 1
    np.testing.assert_allclose(body.angular_momentum, 0.0, atol=1e-9)
    second = lowest[500:].max()                     # rebound of the bottom face from its 1 m drop
    assert second == pytest.approx(0.64, rel=2e-2)


def test_tumbling_box_loses_energy_on_impact():
    floor = shapekit.RayScene(shapekit.Mesh([[-5, -5, 0], [5, -5, 0], [5, 5, 0], [-5, 5, 0]], [[0, 1, 2, 3]]))
    tilt = animate.quaternion_from_axis_angle([1, 1, 0], 0.5)
    body = animate.RigidBody(primitives.box(0.5), position=[0, 0, 1.0], orientation=tilt,
                             gravity=animate.STANDARD_GRAVITY, colliders=floor, restitution=0.5, friction=0.5)
    e0 = body.energy()
    body.step(1e-3, 1500)
    assert body.contacts >= 1
    assert body.energy() < e0
    assert body.mesh().vertices[:, 2].min() > -1e-6
