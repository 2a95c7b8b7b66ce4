"""The goal task's referee: which goal is active and how many goals were reached in each test window, from the
robot's pose alone (docs/experiment.md, H2). Imports no rclpy.

H2 follows the task with it to know its goal; the graph's supervisor runs one of its own on the recorded poses, so
that the goals a run reports do not depend on what the H2 node (the project's or a user's) says about itself.
"""
from __future__ import annotations

import math

from .goals import GoalSequence
from .schedule import Schedule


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
