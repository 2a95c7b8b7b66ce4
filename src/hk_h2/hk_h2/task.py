"""The task as H2 sees it (docs/experiment.md, H2): the angle to a goal it steers by, its states and its reward.
(Which goal is active, and which are reached, the referee says: hk_common.task.) Imports no rclpy."""
from __future__ import annotations

import math


def sign(v: float) -> float:
    """sign with sign(0) = +1, as in LpzRobots' controller_misc."""
    return -1.0 if v < 0 else 1.0


def goal_in_robot_frame(pose, goal) -> tuple[float, float]:
    """(forward, right) components in m of the vector from the robot to ``goal``; right is positive."""
    x, y, yaw = pose
    dx, dy = goal[0] - x, goal[1] - y
    c, s = math.cos(yaw), math.sin(yaw)
    return c * dx + s * dy, s * dx - c * dy


def motion_direction(sensors, motion_sensor: int) -> float:
    """What tells forward from backward motion by its sign: sensor ``motion_sensor``, or +1 for a robot that only
    moves forward (motion_sensor -1)."""
    return sensors[motion_sensor] if motion_sensor >= 0 else 1.0


def motion_angle(forward: float, right: float, direction: float) -> float:
    """Angle in degrees between the direction of motion and the goal, in (-180, 180]; negative = left.

    The direction of motion is forward or backward by the sign of ``direction`` (the authors': wheel 0's
    velocity; H2's motion_sensor). For a goal behind the
    direction of motion the authors' code maps a0 <= 0 to -180 - a0; we map a0 < 0 so that a goal straight
    behind is +180, inside the range that code itself states.
    """
    s_f = sign(forward)
    if forward == 0.0:
        a0 = 0.0 if right == 0.0 else math.copysign(90.0, right)
    else:
        a0 = s_f * math.degrees(math.atan(right / forward))
    if sign(direction) == s_f:
        return a0
    return -180.0 - a0 if a0 < 0 else 180.0 - a0


def angle_state(alpha: float, threshold: float) -> int:
    """0 = goal left (alpha < -threshold), 2 = goal right (alpha > threshold), 1 = in front."""
    if alpha < -threshold:
        return 0
    if alpha > threshold:
        return 2
    return 1


def angle_reward(alpha: float, alpha_old: float, on_target: float, drift: float) -> float:
    """+1 for keeping the goal within +-on_target degrees; -1 for drifting further off beyond +-drift."""
    r = 1.0 if abs(alpha) < on_target and abs(alpha_old) < on_target else 0.0
    if alpha > drift and alpha > alpha_old:
        r -= 1.0
    if alpha < -drift and alpha < alpha_old:
        r -= 1.0
    return r
