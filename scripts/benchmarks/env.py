"""The Gymnasium environment against the batch runner."""
from __future__ import annotations

import statistics

import numpy as np

from .common import bench, timed


@bench
def env(args) -> dict:
    """Control steps per second of the Gymnasium environment (hk/GoalEnv-v0, the agent's b every 0.2 s) against
    the batch runner with the paper's H2, interleaved, the same configuration and number of control steps."""
    from hk_bringup.batch import Run
    from hk_bringup.env import GoalEnv
    from hk_bringup.params import load_experiment
    cfg = load_experiment(None)
    env = GoalEnv(cfg, window="run")
    decisions = args.steps // cfg.h2.tick_steps
    steps = round(cfg.task.h1_only_end / cfg.sim.control_dt) + decisions * cfg.h2.tick_steps
    b = np.array([0.7, 1.0])

    def batch():
        run = Run(cfg)
        for _ in range(steps):
            run.step()
        run.close()

    def gym_env():
        env.reset(seed=1)                     # the H1-only minute, as the batch runner's first 600 steps
        for _ in range(decisions):
            env.step(b)
    times = {"batch": [], "env": []}
    for _ in range(args.repeats):
        for name, fn in (("batch", batch), ("env", gym_env)):
            times[name].append(timed(fn, 1))
    env.close()
    batch_rate, env_rate = (steps / statistics.median(times[k]) for k in ("batch", "env"))
    return {"batch_steps_per_s": batch_rate, "env_control_steps_per_s": env_rate,
            "env_decisions_per_s": env_rate / cfg.h2.tick_steps, "env_vs_batch": env_rate / batch_rate,
            "target": "env within 10 % of the batch runner"}
