#!/usr/bin/env python3
"""Plots of a run from its bag alone: the trace in the arena (figure 2 style) and, over time, the wheel rates x^R,
the factors b and the active goal.

    python scripts/plot_bag.py RUN_DIR/bag [--config RUN_DIR/config.yaml] [--out DIR]

The arena is drawn from the config (default: config.yaml next to the bag; the paper's arena without one).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from hk_bringup.bag import BagError, read_arrays
from hk_bringup.params import load_experiment
from hk_common.config import ConfigError
from hk_common.schedule import Schedule
from hk_common.topics import topic_table
from hk_sim.trace import plot_traces, plt


def by_step(rows) -> np.ndarray:
    """Rows ordered by step, one per step (data only)."""
    return np.array(sorted({int(d[0]): d for _, d in rows}.values()))


def mark_stages(axes, schedule: Schedule, steps: int, dt: float) -> None:
    """A dotted line where each stage of the run begins, named on the top panel; the test windows shaded."""
    top = axes[0].get_xaxis_transform()
    previous = None
    for k in range(steps):
        stage = schedule.stage(k)
        if stage != previous:
            for ax in axes:
                ax.axvline(k * dt, color="0.5", ls=":", lw=0.8)
            axes[0].text(k * dt, 1.02, stage, transform=top, fontsize=7, rotation=20, ha="left", va="bottom")
            previous = stage
    for a, b in schedule.windows.values():
        if a < steps:
            for ax in axes:
                ax.axvspan(a * dt, min(b, steps) * dt, color="tab:green", alpha=0.07)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bag", type=Path)
    ap.add_argument("--config", type=Path)
    ap.add_argument("--out", type=Path)
    args = ap.parse_args(argv)
    out = args.out or args.bag.parent / "bag_plots"
    config = args.config or (args.bag.parent / "config.yaml")
    try:
        cfg = load_experiment(config if config.exists() else None)
        layouts = topic_table(cfg.motors)
        arrays, _ = read_arrays(args.bag, layouts)
    except (BagError, ConfigError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if "pose" not in arrays:
        print(f"error: {args.bag} holds no pose messages", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    pose = by_step(arrays["pose"])
    xy = pose[:, [layouts["pose"].index("x"), layouts["pose"].index("y")]]
    plot_traces(out / "trace.png", cfg.sim, [(f"{args.bag.parent.name}: {len(pose)} steps", xy)], cfg.task)
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    wheel = by_step(arrays.get("wheel_velocities", []))
    if len(wheel):
        axes[0].plot(wheel[:, 0] * cfg.sim.control_dt, wheel[:, 1:], lw=0.6)
        axes[0].legend(layouts["wheel_velocities"][1:], fontsize=7, ncol=4)
    axes[0].set_ylabel("x^R (rate / 15)")
    b = by_step(arrays.get("b", []))
    if len(b):
        axes[1].plot(b[:, 0] * cfg.sim.control_dt, b[:, 1:], lw=0.6)
        axes[1].legend(layouts["b"][1:], fontsize=7, ncol=4)
    axes[1].set_ylabel("b")
    task = by_step(arrays.get("task", []))
    if len(task):
        axes[2].step(task[:, 0] * cfg.sim.control_dt, task[:, layouts["task"].index("active_goal")], where="post")
    axes[2].set_ylabel("active goal")
    axes[2].set_xlabel("simulated time / s")
    mark_stages(axes, Schedule(cfg.task, cfg.sim.control_dt), len(pose), cfg.sim.control_dt)
    fig.tight_layout()
    fig.savefig(out / "timeline.png", dpi=100)
    plt.close(fig)
    print(f"wrote {out}/trace.png and timeline.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
