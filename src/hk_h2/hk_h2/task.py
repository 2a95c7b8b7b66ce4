"""The goal task (docs/experiment.md, H2): goals in serial order, reached within a radius, the angle H2 steers by,
its states and reward, and the referee that follows the task from the robot's pose alone.

H2 follows the task with a GoalReferee to know its goal; the graph's supervisor runs one of its own on the
recorded poses, so that the goals a run reports do not depend on what the H2 node (the project's or a user's)
says about itself. Imports no rclpy."""
from __future__ import annotations

import math

import numpy as np

from .schedule import Schedule


def sign(v: float) -> float:
    """sign with sign(0) = +1, as in LpzRobots' controller_misc."""
    return -1.0 if v < 0 else 1.0


def goal_in_robot_frame(pose, goal) -> tuple[float, float]:
    """(forward, right) components in m of the vector from the robot to ``goal``; right is positive."""
    x, y, yaw = pose
    dx, dy = goal[0] - x, goal[1] - y
    c, s = math.cos(yaw), math.sin(yaw)
    return c * dx + s * dy, s * dx - c * dy


def motion_angle(forward: float, right: float, wheel0: float) -> float:
    """Angle in degrees between the direction of motion and the goal, in (-180, 180]; negative = left.

    The direction of motion is forward or backward by the sign of wheel 0's velocity. For a goal behind the
    direction of motion the authors' code maps a0 <= 0 to -180 - a0; we map a0 < 0 so that a goal straight
    behind is +180, inside the range that code itself states.
    """
    s_f = sign(forward)
    if forward == 0.0:
        a0 = 0.0 if right == 0.0 else math.copysign(90.0, right)
    else:
        a0 = s_f * math.degrees(math.atan(right / forward))
    if sign(wheel0) == s_f:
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


class GoalSequence:
    """Goals visited in serial order 0, 1, 2, ..., 0; the active one advances when reached or when forced."""

    def __init__(self, goals, reach_radius: float):
        self.goals = np.asarray(goals, dtype=float).reshape(-1, 2)
        self.reach_radius = reach_radius
        self.active = 0

    def distance(self, pose) -> float:
        gx, gy = self.goals[self.active]
        return math.hypot(gx - pose[0], gy - pose[1])

    def advance(self) -> None:
        self.active = (self.active + 1) % len(self.goals)


class GoalReferee:
    """Goals in serial order, reached within ``reach_radius``; while training the goal also advances every
    ``training_goal_period`` seconds. Fed one pose per control step, in step order."""

    def __init__(self, cfg, dt: float):
        self.schedule, self.dt = Schedule(cfg, dt), dt
        self.task = GoalSequence(cfg.goals, cfg.reach_radius)
        self.training_goal_period = cfg.training_goal_period
        self.goal_since = 0
        self.reached = {"normal": 0, "defect": 0, "other": 0}
        self.distance = math.nan

    def configure(self, cfg) -> None:
        """Take a run-time change of the reach radius or the training goal period."""
        self.task.reach_radius = cfg.reach_radius
        self.training_goal_period = cfg.training_goal_period

    def follow(self, step: int, pose) -> None:
        """The robot is at ``pose`` (x, y, ...) at control step ``step``."""
        forced = (self.schedule.training(step)
                  and (step - self.goal_since) * self.dt >= self.training_goal_period)
        self.distance = self.task.distance(pose)
        if self.distance < self.task.reach_radius:
            self.reached[self.schedule.window(step) or "other"] += 1
        elif not forced:
            return
        self.task.advance()
        self.goal_since = step
