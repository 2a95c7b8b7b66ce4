"""The wheel contact solve on its own: the motor holds its rate up to its limit, friction slips at v = k F within
its box, and the friction directions are ODE's; and the model in a world: one contact per wheel, and the forces its
written-out algebra applies equal those computed the long way from Bullet's forward kinematics."""
import math

import numpy as np
import pytest

from hk_common.config import build
from hk_sim import bullet
from hk_sim.bodies.nimm4 import Nimm4
from hk_sim.bodies.wheels import _merged, friction_directions, solve_wheel
from hk_sim.bullet import p
from hk_sim.config import SimConfig
from hk_sim.world import Simulator

DT, K, TMAX = 0.01, 0.01, 1.5
WHEEL_INERTIA = Nimm4.WHEEL_INERTIA
R = 1.0 / 6.0           # a floor contact: the contact point moves backwards at r per rad/s of forward spin


def test_floor_friction_box_is_along_the_world_axes():
    t1, t2 = friction_directions((0.0, 0.0, 1.0))
    assert t1 == pytest.approx((0.0, -1.0, 0.0)) and t2 == pytest.approx((1.0, 0.0, 0.0))


@pytest.mark.parametrize("n", [(1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.6, 0.0, 0.8), (0.3, -0.5, math.sqrt(0.66))])
def test_friction_directions_are_orthonormal_and_tangent(n):
    t1, t2 = friction_directions(n)
    for a, b, want in [(t1, t1, 1.0), (t2, t2, 1.0), (t1, t2, 0.0), (t1, n, 0.0), (t2, n, 0.0)]:
        assert sum(x * y for x, y in zip(a, b)) == pytest.approx(want, abs=1e-12)


def test_motor_holds_its_target_while_the_torque_suffices():
    # The wheel spins 0.1 rad/s below its target, the contact point slips 0.01 m/s forwards.
    f1, f2, torque = solve_wheel(0.0, 0.01, 0.0, -R, 0.1, K, cap=100.0, max_torque=TMAX, dt=DT, inertia=WHEEL_INERTIA)
    slip_after = 0.01 - 0.1 * R                        # the contact point's velocity once the wheel is at target
    assert f1 == 0.0 and f2 == pytest.approx(-slip_after / K)
    assert torque == pytest.approx(WHEEL_INERTIA * 0.1 / DT - f2 * -R)
    assert abs(torque) <= TMAX


def test_motor_at_its_limit_leaves_the_rest_of_the_rate_to_the_contact():
    # A large rate error: the motor gives exactly its limit, and spin and friction settle consistently.
    f1, f2, torque = solve_wheel(0.0, 0.0, 0.0, -R, 10.0, K, cap=100.0, max_torque=TMAX, dt=DT, inertia=WHEEL_INERTIA)
    assert torque == TMAX
    dq = f2 * K / R                                    # from F = -(v + dq g) / k with v = 0, g = -R
    assert WHEEL_INERTIA * dq / DT == pytest.approx(TMAX + f2 * -R)
    assert 0.0 < dq < 10.0


def test_friction_is_capped_per_direction_and_then_the_spin_runs_free():
    f1, f2, torque = solve_wheel(0.5, 0.0, 0.0, -R, 10.0, K, cap=2.0, max_torque=TMAX, dt=DT, inertia=WHEEL_INERTIA)
    assert f1 == -2.0 and f2 == 2.0 and torque == TMAX         # both components at their cap (a box, not a cone)
    assert math.hypot(f1, f2) > 2.0


def _point(link, other, fn, point, normal=(0.0, 0.0, 1.0)):
    """A contact point as pybullet's getContactPoints reports it (the fields the model reads)."""
    return (0, 1, other, link, -1, point, point, normal, 0.0, fn, 0.0, (0, 0, 0), 0.0, (0, 0, 0))


def test_merged_leaves_out_unloaded_points_and_weighs_several_into_one():
    contacts = [_point(0, 0, 0.0, (9.0, 9.0, 9.0)),                       # a stale manifold point: no load
                _point(0, 0, 3.0, (1.0, 0.0, 0.0)), _point(1, 0, 2.0, (0.0, 2.0, 0.0)),
                _point(0, 0, 1.0, (2.0, 0.0, 0.0), (0.0, 0.6, 0.8))]     # a second loaded point of wheel 0
    merged = _merged(contacts)
    assert [m[0] for m in merged] == [0, 1]
    (_, point, normal, fn), (_, point1, normal1, fn1) = merged
    assert fn == 4.0 and point == pytest.approx((1.25, 0.0, 0.0))
    assert normal == pytest.approx(np.array([0.0, 0.6, 3.8]) / math.hypot(0.6, 3.8))
    assert (point1, normal1, fn1) == ((0.0, 2.0, 0.0), (0.0, 0.0, 1.0), 2.0)
    assert _merged(contacts[1:3]) == [(0, (1.0, 0.0, 0.0), (0.0, 0.0, 1.0), 3.0), (1, (0.0, 2.0, 0.0),
                                                                                (0.0, 0.0, 1.0), 2.0)]


def _forces_by_forward_kinematics(sim):
    """The forces the model must apply now, computed the long way: the wheels' states from Bullet's forward
    kinematics, the friction directions and dot products in full."""
    c, robot, contacts = sim.client, sim.robot, sim.body.contacts
    joints = list(range(contacts.wheels))
    links = p.getLinkStates(robot, joints, computeLinkVelocity=1, computeForwardKinematics=1, physicsClientId=c)
    rates = [s[1] for s in p.getJointStates(robot, joints, physicsClientId=c)]
    base, orn = p.getBasePositionAndOrientation(robot, physicsClientId=c)
    v, w = p.getBaseVelocity(robot, physicsClientId=c)
    axle = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)[:, 1]
    forces = []
    for link, point, n, fn in _merged(p.getContactPoints(bodyA=robot, physicsClientId=c)):
        centre, vel, omega = (links[link][0], links[link][6], links[link][7]) if link >= 0 else (base, v, w)
        d = np.subtract(point, centre)
        u = np.add(vel, np.cross(omega, d))
        t1, t2 = map(np.array, friction_directions(n))
        if link >= 0:
            g = np.cross(axle, d)
            f1, f2, _ = solve_wheel(u @ t1, u @ t2, g @ t1, g @ t2, contacts.targets[link] - rates[link],
                                    contacts.wheel.slip, contacts.wheel.mu * fn, contacts.max_torques[link],
                                    contacts.dt, contacts.inertia)
        else:
            cap = contacts.body.mu * fn
            f1, f2 = (float(np.clip(-(u @ t) / contacts.body.slip, -cap, cap)) for t in (t1, t2))
        forces.append((link, f1 * t1 + f2 * t2))
    return forces


def test_the_forces_equal_those_from_bullets_forward_kinematics_on_the_floor_and_at_a_wall(monkeypatch):
    applied = []
    real = p.applyExternalForce

    def spy(robot, link, force, point, frame, physicsClientId):
        applied.append((link, force))
        real(robot, link, force, point, frame, physicsClientId=physicsClientId)
    with Simulator(build(SimConfig, {"start_x": 14.0, "start_yaw": math.radians(40), "noise_strength": 0.0})) as sim:
        sim.reset(0)
        kinds = set()
        for _ in range(40):                              # on the floor, then into the wall at an angle
            sim.step([0.6, 0.6, 0.6, 0.6])
            want = _forces_by_forward_kinematics(sim)
            monkeypatch.setattr(bullet.p, "applyExternalForce", spy)
            applied.clear()
            sim.body.contacts.apply()
            monkeypatch.setattr(bullet.p, "applyExternalForce", real)
            assert [link for link, _ in applied] == [link for link, _ in want]
            for (_, got), (_, force) in zip(applied, want):
                assert np.allclose(got, force, rtol=1e-9, atol=1e-9)
            kinds |= {(link >= 0, n == (0.0, 0.0, 1.0))
                      for link, _, n, _ in _merged(p.getContactPoints(bodyA=sim.robot, physicsClientId=sim.client))}
            p.stepSimulation(physicsClientId=sim.client)
        assert kinds == {(True, True), (True, False), (False, False)}   # wheels on the floor and at the wall, the
        #                                                                   chassis at the wall


def test_a_rolling_wheel_keeps_one_contact_point_as_in_ode():
    """At Bullet's default contact breaking threshold a rolling wheel drags stale points along; the Nimm4 keeps
    one point per wheel on the floor, as ODE's sphere-plane collision gives."""
    with Simulator(build(SimConfig, {"obstacles_on": False})) as sim:
        sim.reset(0)
        for _ in range(100):
            sim.step([0.9, 0.5, 0.9, 0.5])
            points = p.getContactPoints(bodyA=sim.robot, physicsClientId=sim.client)
            assert sorted(cp[3] for cp in points) == [0, 1, 2, 3]
