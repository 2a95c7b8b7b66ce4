"""Plots of runs: trace plots of recorded trajectories in the arena, in the manner of the paper's figure 2, and
goals per run of several groups of runs, in the manner of its figure 3."""
from __future__ import annotations

from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")  # files only: no display is needed or used
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

from hk_common.task import TaskConfig  # noqa: E402

from .config import SimConfig  # noqa: E402


def draw_arena(ax, cfg: SimConfig, task: TaskConfig | None = None) -> None:
    """Walls, obstacles and the task's numbered goals with their reach circles on ``ax`` (x right, y up, m)."""
    half, t = cfg.arena_size / 2, cfg.wall_thickness
    ax.add_patch(Rectangle((-half - t, -half - t), 2 * (half + t), 2 * (half + t), fill=False, lw=2 * t * 10,
                           ec="0.35"))
    for cx, cy, sx, sy in cfg.obstacle_boxes:
        ax.add_patch(Rectangle((cx - sx / 2, cy - sy / 2), sx, sy, color="0.55"))
    for i, (gx, gy) in enumerate(task.goal_points if task else []):
        ax.add_patch(Circle((gx, gy), task.reach_radius, fill=False, ls=":", ec="k", lw=0.8))
        ax.plot(gx, gy, "ko", ms=7)
        ax.annotate(str(i), (gx, gy), xytext=(6, 6), textcoords="offset points", fontsize=10, weight="bold")
    lim = half + t + 0.5
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("x / m")
    ax.set_ylabel("y / m")


def draw_trace(ax, xy: np.ndarray, color="tab:blue", label: str | None = None) -> None:
    """The path (N x 2) as a line, start marked by a square and end by a triangle."""
    xy = np.asarray(xy, dtype=float)
    if len(xy) == 0:
        return
    ax.plot(xy[:, 0], xy[:, 1], "-", color=color, lw=0.7, alpha=0.85, label=label)
    ax.plot(*xy[0], "s", color=color, ms=6)
    ax.plot(*xy[-1], "^", color=color, ms=7)


def plot_traces(path, cfg: SimConfig, traces: Sequence[tuple[str, np.ndarray]], task: TaskConfig | None = None,
                suptitle: str | None = None) -> None:
    """Write a PNG with one panel per (title, N x 2 positions) trace, side by side."""
    n = max(1, len(traces))
    fig, axes = plt.subplots(1, n, figsize=(4.6 * n, 4.8), squeeze=False)
    for ax, (title, xy) in zip(axes[0], traces):
        draw_arena(ax, cfg, task)
        draw_trace(ax, xy)
        ax.set_title(title, fontsize=10)
    if suptitle:
        fig.suptitle(suptitle)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_goals(path, groups: Sequence[tuple[str, np.ndarray]], title: str,
               reference: dict[str, float] | None = None, reference_label: str = "paper") -> None:
    """Write a PNG with a box plot of each (label, goals per run) group, every run a dot; ``reference`` marks a
    published figure for a label by a red bar."""
    fig, ax = plt.subplots(figsize=(7, 4.2))
    ax.boxplot([g for _, g in groups], tick_labels=[label for label, _ in groups], showfliers=False)
    rng = np.random.default_rng(0)                 # the dots' jitter only
    for i, (_, g) in enumerate(groups, 1):
        ax.plot(i + rng.uniform(-0.12, 0.12, len(g)), g, "o", ms=4, alpha=0.7, color="tab:blue")
    marked = False
    for i, (label, _) in enumerate(groups, 1):
        if reference and label in reference:
            ax.plot(i, reference[label], "r_", ms=22, mew=2, label=None if marked else reference_label)
            marked = True
    ax.set_ylabel("goals visited in 10 min")
    ax.set_title(title, fontsize=10)
    if marked:
        ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
