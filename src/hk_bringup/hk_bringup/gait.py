"""How a body walks under its H1 with b held fixed per side: speed, turn rate, heading drift. Imports no rclpy.

The run's simulator and H1 controller in the pre-/post-processing, with b set per side (hk_h2.goal_controller's
side_b), no H2 and no goals: what scripts/hexapod.py measures and the tests check (docs/hexapod.md).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hk_common.seeding import derive_seed
from hk_h2.goal_controller import side_b
from hk_sim.world import Simulator

from .batch import make_framework
from .params import ExperimentConfig


@dataclass(frozen=True)
class Walk:
    """A walk's poses (x, y, yaw per control step, yaw unwrapped) and its figures over the measured part."""
    poses: np.ndarray
    dt: float
    body_length: float

    @property
    def duration(self) -> float:
        return (len(self.poses) - 1) * self.dt

    @property
    def distance(self) -> float:
        """Straight-line distance from the first to the last pose, m."""
        return float(np.hypot(*(self.poses[-1, :2] - self.poses[0, :2])))

    @property
    def speed(self) -> float:
        """Net progress, m/s: the distance over the duration."""
        return self.distance / self.duration

    @property
    def body_lengths_per_s(self) -> float:
        return self.speed / self.body_length

    @property
    def turn_rate(self) -> float:
        """Mean yaw rate in rad/s; positive: to the left."""
        return float(self.poses[-1, 2] - self.poses[0, 2]) / self.duration

    def heading_drift(self, window_s: float = 10.0) -> float:
        """The largest change of heading over any ``window_s`` seconds of the walk, in rad (absolute)."""
        n = round(window_s / self.dt)
        yaw = self.poses[:, 2]
        return float(np.max(np.abs(yaw[n:] - yaw[:-n])))


def walk(cfg: ExperimentConfig, b_sides=(1.0, 1.0), seconds: float = 30.0, settle_s: float = 5.0,
         defect: bool = False) -> Walk:
    """Walk for ``settle_s`` + ``seconds`` with b = (b_left, b_right) from the start (with the defect in force
    from the start if ``defect``); the Walk covers the last ``seconds``. Seeded by the configuration's seed."""
    sim_cfg = cfg.with_changes(sim={"defect_time": 0.0 if defect else -1.0}).sim
    dt = sim_cfg.control_dt
    framework = make_framework(cfg)
    framework.prepost.request(side_b(b_sides, cfg.motors))
    settle, total = round(settle_s / dt), round((settle_s + seconds) / dt)
    poses = []
    with Simulator(sim_cfg) as sim:
        length = sim.body_class.LENGTH
        obs = sim.reset(derive_seed(cfg.seed, "sim"))
        for k in range(total):
            obs = sim.step(framework.step(obs.wheel))
            if k + 1 >= settle:
                poses.append(obs.pose.copy())
    poses = np.array(poses)
    poses[:, 2] = np.unwrap(poses[:, 2])
    return Walk(poses, dt, length)
