"""The batch runner: the cores of one experiment wired in one process. Imports no rclpy.

It steps exactly the dataflow of the lock-step graph: the referee follows the pose of step k (as the simulator's
node does); H2 sees the observation and the active goal of step k and picks b_k; the
pre-processing divides x^R_k by b_{k-1}; H1 maps x^C_k to y^C_k; the post-processing sends b_k y^C_k; the
simulator steps. So the same seed and configuration give the same numbers in both.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from hk_common.paradigms import PARADIGMS
from hk_common.seeding import derive_rng, derive_seed
from hk_common.task import GoalReferee
from hk_h1.controllers import CONTROLLERS
from hk_h2.goal_controller import Decision, GoalController
from hk_h2.qlearning import load_tables
from hk_prepost.framework import Framework
from hk_sim.engines import simulator

from .params import ExperimentConfig
from .results import summarize, trace_columns, trace_row, write_run_dir


def make_framework(cfg: ExperimentConfig) -> Framework:
    """The run's H1 controller (one sensor per motor, seeded from the run) in its pre-/post-processing."""
    n = len(cfg.motors)
    return Framework(CONTROLLERS[cfg.h1_controller](n, n, derive_rng(cfg.seed, "h1"), cfg.h1), cfg.prepost.make(n),
                     cfg.prepost.make_hold())


class Run:
    """The cores of one experiment, wired as the lock-step graph wires its nodes. ``step()`` advances one
    control step and returns the trace row of that step."""

    def __init__(self, cfg: ExperimentConfig):
        self.cfg = cfg
        self.sim = simulator(cfg.sim, cfg.task.goal_points)
        self.referee = GoalReferee(cfg.task, cfg.sim.control_dt)
        tables = load_tables(cfg.q_table_in, len(cfg.task.goal_points)) if cfg.q_table_in else None
        self.h2 = GoalController(cfg.h2, cfg.task, cfg.motors, cfg.sim.control_dt, derive_rng(cfg.seed, "h2"),
                                 tables)
        self.framework = make_framework(cfg) if PARADIGMS[cfg.paradigm].framework else None
        self.obs = self.sim.reset(derive_seed(cfg.seed, "sim"))
        self.referee.follow(self.obs.step, self.obs.pose)        # (every observation is refereed when it comes)

    def step(self, b=None) -> list[float]:
        """One control step; ``b`` given (the framework's paradigms only) is used in place of H2's decision, which
        is how the Gymnasium environment (hk_bringup.env) puts its agent in H2's place."""
        obs, active = self.obs, self.referee.active
        if b is None:
            decision: Decision = self.h2.step(obs.step, obs.pose, obs.wheel, active)
            b, command = decision.b, decision.motors
        elif self.framework is None:
            raise ValueError(f"paradigm {self.cfg.paradigm} has no framework: there is no b to set")
        if self.framework is None:
            b = np.ones(len(self.cfg.motors))
        else:
            self.framework.prepost.request(b)
            command = self.framework.step(obs.wheel)
            b = self.framework.prepost.b
        self.obs = self.sim.step(command)
        self.referee.follow(self.obs.step, self.obs.pose)
        return trace_row(obs.step, obs.pose_values(), obs.wheel, command, b, active)

    def close(self) -> None:
        self.sim.close()


def run_batch(cfg: ExperimentConfig, run_dir: Path | None = None,
              progress: Callable[[int, int, dict], None] | None = None, progress_every: int = 600) -> dict:
    """Run the whole schedule in this process; write the run directory if given; return the summary.

    Interrupted (KeyboardInterrupt), it still writes what it has, marked ``complete: false``, then re-raises.
    """
    t0 = time.perf_counter()
    run = Run(cfg)
    rows, complete = [], False
    try:
        for k in range(cfg.steps):
            rows.append(run.step())
            if progress and (k + 1) % progress_every == 0:
                progress(k + 1, cfg.steps, run.referee.reached)
        complete = True
    finally:
        run.close()
        trace = np.array(rows, dtype=float).reshape(-1, len(trace_columns(cfg.motors)))
        summary = summarize(cfg, trace, time.perf_counter() - t0, complete, "batch")
        if run_dir is not None:
            write_run_dir(Path(run_dir), cfg, trace, summary, run.h2.tables,
                          h1=run.framework.controller if run.framework else None)
    return summary
