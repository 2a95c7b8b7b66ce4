#!/usr/bin/env python3
"""Plots of a run from its bag alone: the trace in the arena (figure 2 style) and, over time, the wheel rates x^R,
the factors b and the active goal; with ``--scene-at T`` also scene.png, the view of the Foxglove layout
(docs/foxglove_layout.json) at simulated time T drawn with matplotlib from the run's scene messages (scene.mcap,
beside the bag): the arena from above, beside x^R, b and the goals over the minute before.

    .venv/bin/python scripts/plot_bag.py RUN_DIR/bag [--config RUN_DIR/config.yaml] [--out DIR] [--scene-at T]

The arena is drawn from the config (default: config.yaml next to the bag; the paper's arena without one).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from hk_bringup.bag import BagError, read_arrays
from hk_bringup.params import load_experiment
from hk_bringup.recorder import SCENE_FILE
from hk_common.config import ConfigError
from hk_common.schedule import Schedule
from hk_sim.trace import plot_traces, plt
from hk_view.picture import draw_scene, scene_at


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
    ap.add_argument("--scene-at", type=float, metavar="T", help="also scene.png: the Foxglove view at T s")
    args = ap.parse_args(argv)
    out = args.out or args.bag.parent / "bag_plots"
    config = args.config or (args.bag.parent / "config.yaml")
    try:
        cfg = load_experiment(config if config.exists() else None)
        layouts = cfg.topics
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
    if args.scene_at is not None:
        return scene_picture(args.bag, out / "scene.png", args.scene_at, cfg.sim.control_dt, layouts, arrays)
    return 0


def scene_picture(bag: Path, path: Path, at: float, dt: float, layouts, arrays) -> int:
    """scene.png: the scene at simulated time ``at`` beside the plots of the minute before it."""
    poses = {int(d[0]): t for t, d in arrays["pose"] if d[0] * dt <= at + 1e-9}     # step -> its log time
    scene = bag.parent / SCENE_FILE
    if not scene.is_file():
        print(f"error: no {scene} (a run whose recorder was killed has none)", file=sys.stderr)
        return 2
    entities, tf = scene_at(scene, poses[max(poses)], "/hk") if poses else ({}, None)
    if tf is None:
        print(f"error: {scene} holds no scene at or before {at:g} s", file=sys.stderr)
        return 2
    t_end = max(poses) * dt
    fig = plt.figure(figsize=(11, 5.4))
    grid = fig.add_gridspec(3, 2, width_ratios=(1.25, 1))
    draw_scene(fig.add_subplot(grid[:, 0]), entities, tf)
    for row, (topic, title) in enumerate((("wheel_velocities", "x^R"), ("b", "b"), ("task", "goals reached"))):
        ax = fig.add_subplot(grid[row, 1])
        data = by_step(arrays.get(topic, []))
        if len(data):
            data = data[(data[:, 0] * dt <= t_end) & (data[:, 0] * dt > t_end - 60.0)]
        names = layouts[topic][1:]
        for i, name in enumerate(names):
            if len(data) and (topic != "task" or name.startswith("reached")):
                ax.plot(data[:, 0] * dt, data[:, i + 1], lw=0.8, label=name)
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=7, loc="upper left", ncol=4)
        ax.tick_params(labelsize=7)
    fig.axes[-1].set_xlabel("simulated time / s")
    fig.suptitle(f"{bag.parent.name} at t = {t_end:.1f} s: the Foxglove layout's view, drawn with matplotlib from "
                 f"the run's scene messages", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
