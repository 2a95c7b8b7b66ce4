"""The robot bridge's conversions and limits, without ROS: joint order, signs, units, each command interface, the
defect, the refusals of bad input, and the parameters' checks."""
import math

import numpy as np
import pytest

from hk_common.config import ConfigError, build
from hk_robot.bridge import (
    BadInput,
    Limiter,
    PoseDifferencer,
    Wheels,
    bridge_fault,
    forward_values,
    pose_from_odometry,
    twist,
    with_gains,
)
from hk_robot.config import BridgeParams
from hk_sim.config import SimConfig

JOINTS = ("fl_joint", "fr_joint", "rl_joint", "rr_joint")
MOTORS = ("fl", "fr", "rl", "rr")


def test_a_reading_follows_the_joint_names_not_their_order_with_signs_and_units():
    wheels = Wheels(JOINTS, (1.0, -1.0, 1.0, -1.0), max_rate=10.0, ignored=("caster",))
    names = ["rr_joint", "caster", "fl_joint", "rl_joint", "fr_joint"]
    x = wheels.reading(names, [4.0, 99.0, 1.0, 3.0, 2.0])
    assert np.array_equal(x, [0.1, -0.2, 0.3, -0.4])       # fl, fr, rl, rr; right wheels mounted mirrored


@pytest.mark.parametrize("names, velocities, reason", [
    (["fl_joint", "fr_joint", "rl_joint"], [0.0, 0.0, 0.0], "no velocity of joint(s) ['rr_joint']"),
    ([*JOINTS, "arm"], [0.0] * 5, "unknown joint(s) ['arm']"),
    (list(JOINTS), [0.0, 0.0, 0.0], "4 joint names but 3 velocities"),
    (list(JOINTS), [0.0, math.nan, 0.0, 0.0], "not a number"),
    (list(JOINTS), [0.0, math.inf, 0.0, 0.0], "not a number"),
])
def test_a_bad_joint_state_is_refused_with_its_reason(names, velocities, reason):
    with pytest.raises(BadInput) as err:
        Wheels(JOINTS, (), 15.0).reading(names, velocities)
    assert reason in str(err.value)


def test_a_motor_over_several_joints_drives_them_alike_and_reads_their_mean():
    wheels = Wheels(JOINTS, (1.0, -1.0, 1.0, -1.0), max_rate=10.0, motor_of=(0, 1, 0, 1))   # left, right sides
    assert np.array_equal(wheels.reading(list(JOINTS), [1.0, -2.0, 3.0, -4.0]), [0.2, 0.3])
    assert np.array_equal(wheels.rates([0.5, -1.0]), [5.0, 10.0, 5.0, 10.0])
    p = params(motors=["l", "r"], joint_motors=["l", "r", "l", "r"])
    assert Wheels.of(p).motor_of.tolist() == [0, 1, 0, 1]


def test_a_command_is_a_wheel_rate_with_the_joints_sign_and_the_defect_inverts_one_motor():
    wheels = Wheels(JOINTS, (1.0, -1.0, 1.0, -1.0), max_rate=15.0)
    assert np.array_equal(wheels.rates([1.0, 1.0, -0.5, 0.0]), [15.0, -15.0, -7.5, -0.0])
    gains = bridge_fault(SimConfig(defect_time=0.0)).command_gain                # the paper's: motor 1 inverted
    assert np.array_equal(with_gains([0.5, 0.5, 0.5, 0.5], gains, True), [0.5, -0.5, 0.5, 0.5])
    assert np.array_equal(with_gains([0.5, 0.5, 0.5, 0.5], gains, False), [0.5, 0.5, 0.5, 0.5])


@pytest.mark.parametrize("defect, command, reading", [("invert_side", (1, -1, 1, -1), (1, -1, 1, -1)),
                                                       ("encoder_scaled", (1, 1, 1, 1), (1, 0.5, 1, 1)),
                                                       ("encoder_stuck", (1, 1, 1, 1), (1, 0, 1, 1))])
def test_the_bridge_forwards_the_defects_of_wiring_and_encoders(defect, command, reading):
    f = bridge_fault(SimConfig(defect=defect))
    assert (f.command_gain, f.reading_gain) == (command, reading)


@pytest.mark.parametrize("defect", ["stuck_wheel", "weak_motor", "floor_friction", "heavy_chassis", "sensor_noise"])
def test_the_bridge_refuses_a_defect_of_the_robots_physics_naming_what_it_can_do(defect):
    with pytest.raises(ConfigError, match=f"'defect' = '{defect}' is not in what the bridge forwards: it can give "
                                          "invert, invert_side, encoder_scaled, encoder_stuck; give this one to the "
                                          "robot"):
        bridge_fault(SimConfig(defect=defect))


def test_the_limiter_clamps_the_rate_and_the_acceleration_but_stops_at_once():
    limit = Limiter(2, max_rate=10.0, max_accel=20.0)
    assert np.allclose(limit([50.0, -3.0], 0.1), [2.0, -2.0])          # 20 rad/s^2 for 0.1 s
    for _ in range(10):
        out = limit([50.0, -3.0], 0.1)
    assert np.allclose(out, [10.0, -3.0])                             # held at max_rate
    assert np.array_equal(limit.stop(), [0.0, 0.0])
    assert np.allclose(limit([10.0, 10.0], 0.05), [1.0, 1.0])         # and starts again from zero


def test_each_command_interface_gets_its_own_layout():
    rates = [1.0, 2.0, 3.0, 4.0]                                      # fl, fr, rl, rr
    order = ["fl_joint", "rl_joint", "fr_joint", "rr_joint"]          # a controller's left-then-right list
    assert forward_values(rates, JOINTS, order) == [1.0, 3.0, 2.0, 4.0]
    v, w = twist(rates, MOTORS, radius=0.5, separation=1.0)
    assert (v, w) == (0.5 * (2.0 + 3.0) / 2, 0.5 * (3.0 - 2.0) / 1.0)  # left mean 2, right mean 3
    assert twist([1.0, 1.0], ("l", "r"), 0.1, 0.4) == (0.1, 0.0)


def test_an_odometry_twist_is_turned_into_the_arenas_frame():
    yaw = math.pi / 2
    pose = pose_from_odometry((1.0, 2.0), (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)), (1.0, 0.0),
                              (0.0, 0.0, 0.3))
    assert (pose.x, pose.y) == (1.0, 2.0) and math.isclose(pose.yaw, yaw)
    assert math.isclose(pose.vx, 0.0, abs_tol=1e-12) and math.isclose(pose.vy, 1.0) and pose.yaw_rate == 0.3
    with pytest.raises(BadInput, match="not a number"):
        pose_from_odometry((math.nan, 0.0), (0.0, 0.0, 0.0, 1.0), (0.0, 0.0), (0.0, 0.0, 0.0))


def test_a_pose_source_without_velocities_gets_them_from_successive_poses():
    differ = PoseDifferencer()
    quat = (0.0, 0.0, math.sin(0.05), math.cos(0.05))                 # yaw 0.1
    assert differ(10.0, (0.0, 0.0), (0.0, 0.0, 0.0, 1.0)).values() == [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    pose = differ(10.5, (1.0, -0.5), quat)
    assert np.allclose(pose.values(), [1.0, -0.5, 0.1, 2.0, -1.0, 0.2])


def params(**values):
    return build(BridgeParams, {"motors": list(MOTORS), "joints": list(JOINTS), **values}, "hk_sim")


@pytest.mark.parametrize("values, reason", [
    ({"joints": ["a", "b"]}, "'joints' must name one joint per motor (4: fl, fr, rl, rr)"),
    ({"motors": ["l", "r"], "joint_motors": ["l", "r", "l"]}, "'joint_motors' must name one motor per joint (4)"),
    ({"motors": ["l", "r"], "joint_motors": ["l", "l", "l", "l"]}, "'joint_motors' must name each motor (l, r)"),
    ({"motors": ["l", "r"], "joint_motors": ["l", "r", "x", "r"]}, "'joint_motors' must name each motor (l, r)"),
    ({"joints": ["a", "a", "b", "c"]}, "'joints' must not name one entry twice"),
    ({"signs": [1.0, -1.0]}, "'signs' must have one entry per joint (4)"),
    ({"signs": [1.0, 2.0, 1.0, 1.0]}, "'signs' must be 1.0 or -1.0 each"),
    ({"command_joints": ["fl_joint", "fr_joint", "rl_joint", "nope"]}, "'command_joints' must name the joints"),
    ({"ignored_joints": ["fl_joint"]}, "'ignored_joints' names wheel joints: ['fl_joint']"),
    ({"command_interface": "cmd_vel", "motors": ["a", "b", "c", "d"]}, "cmd_vel needs each motor's side"),
    ({"command_interface": "torque"}, "'command_interface' = 'torque' is not one of forward, cmd_vel, joint_state"),
    ({"watchdog_s": 0.0}, "'watchdog_s' = 0.0 is out of range"),
    ({"sensor_qos": "fast"}, "'sensor_qos' = 'fast' is not one of reliable, sensor_data"),
])
def test_the_bridges_parameters_are_checked(values, reason):
    with pytest.raises(ConfigError) as err:
        params(**values)
    assert reason in str(err.value)


def test_good_parameters_pass():
    p = params(signs=[1.0, -1.0, 1.0, -1.0], command_joints=["fl_joint", "rl_joint", "fr_joint", "rr_joint"])
    assert p.joints == JOINTS and p.command_interface == "forward"
