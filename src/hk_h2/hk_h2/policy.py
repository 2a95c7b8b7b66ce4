"""A learned continuous H2: b for the left and the right wheels from what the robot senses of the active goal.
Imports no rclpy.

The observation is the same in the Gymnasium environment (hk_bringup.env) and in the graph's H2 node
(paradigm c), so a policy trained in the one runs unchanged in the other:

    goal_angle     the paper's goal angle (hk_h2.task.motion_angle) / 180, in (-1, 1]; negative = left
    goal_distance  planar distance to the active goal in m
    wheel_*        the wheel velocity sensors x^R, one per motor

``LinearPolicy`` maps features of it linearly to (b_left, b_right), clipped to the configured range of b; it is
saved as JSON (no pickle).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hk_common.config import ConfigError
from hk_common.inputs import load_json_file

from .task import goal_in_robot_frame, motion_angle, motion_direction

# The policy shipped with the package: trained by scripts/train_h2.py (see its "trained" entry).
SHIPPED_POLICY = Path(__file__).with_name("policies") / "linear_sides.json"


def observation_labels(motors) -> tuple[str, ...]:
    return ("goal_angle", "goal_distance", *(f"wheel_{m}" for m in motors))


def observation(pose, wheel, goal, motion_sensor: int = 0) -> np.ndarray:
    """The observation of a robot at ``pose`` (x, y, yaw) with wheel sensors ``wheel`` towards ``goal`` (the goal
    angle from the direction of motion that sensor ``motion_sensor`` tells: hk_h2.task.motion_direction)."""
    forward, right = goal_in_robot_frame(pose, goal)
    alpha = motion_angle(forward, right, motion_direction(wheel, motion_sensor))
    return np.array([alpha / 180.0, math.hypot(forward, right), *wheel], dtype=float)


# Features of an observation: the angle split by side (so that one weight per side can slow the wheels on the
# goal's side, as the steering rule does), the distance capped at 10 m, the mean wheel speed, and a constant.
FEATURES = ("angle_left", "angle_right", "distance", "speed", "bias")


def features(obs: np.ndarray) -> np.ndarray:
    a = obs[0]
    return np.array([max(0.0, -a), max(0.0, a), min(obs[1], 10.0) / 10.0, float(np.mean(np.abs(obs[2:]))), 1.0])


@dataclass
class LinearPolicy:
    """(b_left, b_right) = clip(weights @ features(obs), b_low, b_high); weights of shape (2, len(FEATURES))."""
    weights: np.ndarray
    b_low: float
    b_high: float
    trained: dict | None = None       # how it was made (scripts/train_h2.py)

    def __post_init__(self):
        self.weights = np.asarray(self.weights, dtype=float)
        if self.weights.shape != (2, len(FEATURES)) or not np.all(np.isfinite(self.weights)):
            raise ConfigError(f"a linear policy has finite weights of shape (2, {len(FEATURES)}) for the features "
                              f"{FEATURES}, got {self.weights.tolist()}")
        if not 0 < self.b_low < self.b_high:
            raise ConfigError(f"a policy's b range must satisfy 0 < b_low < b_high, got {self.b_low}, {self.b_high}")

    @classmethod
    def steering_rule(cls, b_low: float, b_high: float) -> LinearPolicy:
        """The steering rule's shape (paradigm s): full speed ahead, the goal's side slowed with its angle."""
        return cls.mirrored([-2.0, 0.0, 0.0, 0.0, 1.0], b_low, b_high)

    @classmethod
    def mirrored(cls, theta, b_low: float, b_high: float) -> LinearPolicy:
        """The left-right symmetric policy of one weight per feature: the right side's weights are the left's
        with the two angle features swapped (what the left does for a goal on the left, the right does for a
        goal on the right)."""
        left = np.asarray(theta, dtype=float)
        right = left[[1, 0, *range(2, len(FEATURES))]]
        return cls(np.stack([left, right]), b_low, b_high)

    def act(self, obs: np.ndarray) -> np.ndarray:
        """(b_left, b_right) for one observation."""
        return np.clip(self.weights @ features(obs), self.b_low, self.b_high)

    def save(self, path: Path) -> None:
        doc = {"kind": "linear", "features": list(FEATURES), "weights": self.weights.tolist(),
               "b_low": self.b_low, "b_high": self.b_high, "trained": self.trained or {}}
        Path(path).write_text(json.dumps(doc, indent=1) + "\n")

    @classmethod
    def load(cls, path: Path | str) -> LinearPolicy:
        """ConfigError naming the file if it is not a linear policy of these features."""
        doc = load_json_file(path, "policy file")
        try:
            if not isinstance(doc, dict):
                raise ConfigError("not a JSON object")
            if doc.get("kind") != "linear" or tuple(doc.get("features", ())) != FEATURES:
                raise ConfigError(f"not a linear policy over the features {FEATURES}")
            return cls(doc["weights"], float(doc["b_low"]), float(doc["b_high"]), doc.get("trained"))
        except (OSError, ValueError, KeyError, TypeError) as err:
            raise ConfigError(f"policy file {path}: {err}") from None
