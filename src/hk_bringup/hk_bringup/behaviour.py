"""What H2's actions did to the body in a run, measured on its trajectory: for each action of paradigm p, the share
of the steps it was in force, the left/right ratio it asked of the wheels and the one they turned at, and the turn
it gave (scripts/generality.py, scripts/robots.py)."""
from __future__ import annotations

import numpy as np

from hk_common.topics import sides
from hk_h2.goal_controller import action_b

from .results import COLUMN, motor_columns

ACTIONS = ("left", "straight", "right")


def side_ratio(values: np.ndarray, motors) -> np.ndarray:
    """|mean of the left side| / |mean of the right side| of each row (a motor per column)."""
    left, right = sides(motors)
    return np.abs(values[:, left].mean(axis=1)) / np.maximum(np.abs(values[:, right].mean(axis=1)), 1e-9)


def action_effects(trace: np.ndarray, cfg) -> dict:
    """share_<action>, command_ratio_<action> and left_right_<action> (medians of side_ratio of y^R and of x^R
    while it was in force) and yaw_<action> (mean yaw rate in rad/s, positive a turn to the left of the motion,
    whose direction is the sign of the wheels' mean) for each action; NaN for an action never taken."""
    wheel, factors = motor_columns(trace, "wheel"), motor_columns(trace, "b")
    direction = np.where(wheel.mean(axis=1) >= 0, 1.0, -1.0)
    yaw = trace[:, COLUMN["yaw_rate"]] * direction
    asked, turned = side_ratio(motor_columns(trace, "cmd"), cfg.motors), side_ratio(wheel, cfg.motors)
    row = {}
    for name, b in zip(ACTIONS, action_b(cfg.h2.b_actions, cfg.motors)):
        taken = np.all(factors == b, axis=1)
        row[f"share_{name}"] = taken.mean()
        for key, values in (("command_ratio", asked), ("left_right", turned)):
            row[f"{key}_{name}"] = float(np.median(values[taken])) if taken.any() else np.nan
        row[f"yaw_{name}"] = float(yaw[taken].mean()) if taken.any() else np.nan
    return row
