"""A run directory (config.yaml + trajectory.csv) rendered to a video with hk_sim.video."""
from __future__ import annotations

from pathlib import Path

from hk_sim.video import render_video

from .params import load_experiment
from .results import columns, read_trace


def make_video(run_dir: Path, out: Path, speed: float = 10.0, start: float = 0.0, end: float | None = None) -> int:
    cfg = load_experiment(run_dir / "config.yaml")
    trace = read_trace(run_dir / "trajectory.csv")
    t = columns(trace, "time")[:, 0]
    part = trace[(t >= start) & (t <= (end if end is not None else t.max() if len(t) else 0))]
    return render_video(out, cfg.sim, cfg.task, columns(part, "x", "y", "yaw"), columns(part, "active_goal")[:, 0],
                        speed=speed,
                        title=f"{cfg.paradigm}, seed {cfg.seed}" + (f", H1 {cfg.h1_controller}"
                                                                   if cfg.h1_controller != "homeokinetic" else ""))
