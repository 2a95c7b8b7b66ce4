"""The goal task the whole graph shares (docs/experiment.md, H2): goals in serial order, reached within a radius,
on the run's schedule; and the referee that follows it from the robot's pose alone. Imports no rclpy.

The simulator's node runs the referee and publishes the active goal and the counts on the ``task`` topic; H2 steers
to the goal named there, and the goals a run reports come from the same referee, whatever H2 says of itself.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .config import ConfigError, param
from .schedule import Schedule, check_schedule

# The paper's goals, visited in this order: (-10,-10), (10,10), (10,-10), (-10,10): a diagonal, a side, a diagonal,
# a side.
PAPER_GOALS = (-10.0, -10.0, 10.0, 10.0, 10.0, -10.0, -10.0, 10.0)


@dataclass(frozen=True)
class TaskConfig:
    """Set once, under ``/**`` in a parameters file: every node that needs the task gets the same."""
    goals: tuple[float, ...] = param(PAPER_GOALS, "goal positions x0, y0, x1, y1, ... in m", multiple_of=2,
                                     read_only=True)
    reach_radius: float = param(1.8, "a goal is reached within this planar distance in m", lo=0.0, lo_open=True)
    training_goal_period: float = param(50.0, "during training the goal also advances after this many s",
                                        lo=0.0, lo_open=True)
    # The schedule of the run (docs/experiment.md, Timing), in s of simulated time.
    h1_only_end: float = param(60.0, "end of the H1-only phase in s", lo=0.0, read_only=True)
    constant_end: float = param(360.0, "end of learning at the constant rate in s", lo=0.0, read_only=True)
    decay_end: float = param(660.0, "end of the linear decay in s; frozen and greedy after it", lo=0.0,
                             read_only=True)
    test_normal_start: float = param(660.0, "start of the normal test in s", lo=0.0, read_only=True)
    test_normal_end: float = param(1260.0, "end of the normal test in s", lo=0.0, read_only=True)
    test_defect_start: float = param(1360.0, "start of the defective test in s", lo=0.0, read_only=True)
    test_defect_end: float = param(1960.0, "end of the defective test, and of the run, in s", lo=0.0,
                                   read_only=True)

    def validate(self) -> None:
        check_schedule(self)

    @property
    def goal_points(self) -> list[tuple[float, float]]:
        return list(zip(self.goals[0::2], self.goals[1::2]))

    def check_inside(self, half_size: float) -> None:
        """ConfigError if a goal lies outside a square arena of inner half-size ``half_size``."""
        for i, (x, y) in enumerate(self.goal_points):
            if abs(x) >= half_size or abs(y) >= half_size:
                raise ConfigError(f"'goals': goal {i} at ({x:g}, {y:g}) lies outside the arena (inner half-size "
                                  f"{half_size:g} m)")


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

    def __init__(self, cfg: TaskConfig, dt: float):
        self.schedule, self.dt = Schedule(cfg, dt), dt
        self.task = GoalSequence(cfg.goals, cfg.reach_radius)
        self.training_goal_period = cfg.training_goal_period
        self.goal_since = 0
        self.reached = {"normal": 0, "defect": 0, "other": 0}
        self.distance = math.nan

    @property
    def active(self) -> int:
        return self.task.active

    def configure(self, cfg: TaskConfig) -> None:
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

    def values(self) -> list[float]:
        """The entries of the task topic after its step: active goal, counts per window, distance."""
        return [self.task.active, self.reached["normal"], self.reached["defect"], self.reached["other"],
                self.distance]
