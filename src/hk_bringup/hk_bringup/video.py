"""A run directory (config.yaml + trajectory.csv) rendered to a video with hk_view.video, captioned with what the
run was doing at each moment."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from hk_common.config import ConfigError
from hk_common.schedule import Schedule
from hk_view.video import render_video

from .bag import BAG_FILE
from .graph import load_run_config
from .results import columns, read_trace


def make_video(run_dir: Path, out: Path, speed: float = 10.0, start: float = 0.0, end: float | None = None,
               size: int = 720) -> int:
    if not (run_dir / "config.yaml").is_file() and (run_dir / BAG_FILE).is_file():
        raise ConfigError(f"{run_dir} is a run's bag folder: give its run directory, {run_dir.parent}")
    cfg = load_run_config(run_dir / "config.yaml")
    trace = read_trace(run_dir / "trajectory.csv")
    t = columns(trace, "time")[:, 0]
    steps = columns(trace, "step")[:, 0].astype(int)
    goal = columns(trace, "active_goal")[:, 0].astype(int)
    reached = np.r_[0, np.cumsum(np.diff(goal) != 0)]          # a goal reached is the active goal moving on
    shown = (t >= start) & (t <= (end if end is not None else t.max() if len(t) else 0))
    schedule = Schedule(cfg.task, cfg.sim.control_dt)
    title = (f"{cfg.sim.robot}, paradigm {cfg.paradigm}, seed {cfg.seed}"
             + (f", H1 {cfg.h1_controller}" if cfg.h1_controller != "homeokinetic" else ""))
    t, steps, goal, reached = t[shown], steps[shown], goal[shown], reached[shown]

    def caption(k: int) -> tuple[str, str]:
        return title, (f"t = {t[k]:6.1f} s  {schedule.stage(steps[k])}   goal {goal[k]} active, "
                       f"{reached[k]} reached since the start")

    return render_video(out, cfg.sim, cfg.task, columns(trace[shown], "x", "y", "yaw"), goal, caption,
                        speed=speed, size=size)
