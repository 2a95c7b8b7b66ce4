"""Trace plots of recorded trajectories in the arena, in the manner of the paper's figure 2."""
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
