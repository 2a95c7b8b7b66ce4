"""The wheel contact solve on its own: the motor holds its rate up to its limit, friction slips at v = k F within
its box, and the friction directions are ODE's."""
import math

import pytest

from hk_sim.contact import WHEEL_INERTIA, friction_directions, solve_wheel

DT, K, TMAX = 0.01, 0.01, 1.5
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
    f1, f2, torque = solve_wheel(0.0, 0.01, 0.0, -R, 0.1, K, cap=100.0, max_torque=TMAX, dt=DT)
    slip_after = 0.01 - 0.1 * R                        # the contact point's velocity once the wheel is at target
    assert f1 == 0.0 and f2 == pytest.approx(-slip_after / K)
    assert torque == pytest.approx(WHEEL_INERTIA * 0.1 / DT - f2 * -R)
    assert abs(torque) <= TMAX


def test_motor_at_its_limit_leaves_the_rest_of_the_rate_to_the_contact():
    # A large rate error: the motor gives exactly its limit, and spin and friction settle consistently.
    f1, f2, torque = solve_wheel(0.0, 0.0, 0.0, -R, 10.0, K, cap=100.0, max_torque=TMAX, dt=DT)
    assert torque == TMAX
    dq = f2 * K / R                                    # from F = -(v + dq g) / k with v = 0, g = -R
    assert WHEEL_INERTIA * dq / DT == pytest.approx(TMAX + f2 * -R)
    assert 0.0 < dq < 10.0


def test_friction_is_capped_per_direction_and_then_the_spin_runs_free():
    f1, f2, torque = solve_wheel(0.5, 0.0, 0.0, -R, 10.0, K, cap=2.0, max_torque=TMAX, dt=DT)
    assert f1 == -2.0 and f2 == 2.0 and torque == TMAX         # both components at their cap (a box, not a cone)
    assert math.hypot(f1, f2) > 2.0
