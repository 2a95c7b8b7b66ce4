"""The neural pre- and post-processing framework of the paper (equations 1 and 2). Imports no rclpy.

    y^R_i = b_i y^C_i              post-processing, one b_i > 0 per actuator
    x^C_j = x^R_j / b_{map(j)}     pre-processing; sensors tied to one motor share its b

It sits between robot and controller the way an LpzRobots wiring does, so it wraps any controller of the
hk_h1 interface. Timing (docs/experiment.md, H1): within one step the sensors are divided by the b in force before
the step; a b requested during the step takes effect for that step's motor command.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


class FactorError(ValueError):
    """A vector of factors b is of the wrong length, not finite or not positive."""


def check_factors(b, motors: int) -> np.ndarray:
    b = np.asarray(b, dtype=float)
    if b.shape != (motors,):
        raise FactorError(f"expected {motors} factors b (one per motor), got shape {b.shape}")
    if not all(0.0 < v < math.inf for v in b.tolist()):     # (a few numbers, each step: quicker than numpy's)
        raise FactorError(f"factors b must be positive and finite, got {b.tolist()}")
    return b


def identity_map(motors: int) -> tuple[int, ...]:
    return tuple(range(motors))


def check_sensor_map(sensor_map: Sequence[int], motors: int) -> np.ndarray:
    """Validate a sensor-to-motor map: entry j names the motor whose b scales sensor j."""
    m = np.asarray(sensor_map)
    if m.ndim != 1 or m.size < motors or not np.issubdtype(m.dtype, np.integer):
        raise FactorError(f"sensor map must list at least {motors} integer motor indices, got {list(sensor_map)}")
    if np.any(m < 0) or np.any(m >= motors):
        raise FactorError(f"sensor map entries must be motor indices 0..{motors - 1}, got {m.tolist()}")
    return m


def preprocess(x_robot, b: np.ndarray, sensor_map: np.ndarray) -> np.ndarray:
    """x^C = x^R / b[map]: equation (2)."""
    x = np.asarray(x_robot, dtype=float)
    if x.shape != sensor_map.shape:
        raise ValueError(f"expected {sensor_map.size} sensor values, got shape {x.shape}")
    return x / b[sensor_map]


def postprocess(y_controller, b: np.ndarray) -> np.ndarray:
    """y^R = b * y^C: equation (1)."""
    y = np.asarray(y_controller, dtype=float)
    if y.shape != b.shape:
        raise ValueError(f"expected {b.size} motor values, got shape {y.shape}")
    return b * y


class PrePost:
    """The factors b with the authors' timing: ``request`` a new b at any time; ``pre`` uses the b in force,
    ``post`` puts a requested b in force, then scales."""

    def __init__(self, motors: int, sensor_map: Sequence[int] | None = None, b=None):
        self.motors = motors
        self.sensor_map = check_sensor_map(identity_map(motors) if sensor_map is None else sensor_map, motors)
        self.b = check_factors(np.ones(motors) if b is None else b, motors)
        self._pending: np.ndarray | None = None

    @property
    def sensors(self) -> int:
        return self.sensor_map.size

    def request(self, b) -> None:
        """Ask for new factors; a bad b raises FactorError and the b in force (and any valid request) stays."""
        self._pending = check_factors(b, self.motors)

    def pre(self, x_robot) -> np.ndarray:
        return preprocess(x_robot, self.b, self.sensor_map)

    def post(self, y_controller) -> np.ndarray:
        if self._pending is not None:
            self.b, self._pending = self._pending, None
        return postprocess(y_controller, self.b)


class Framework:
    """A controller wrapped by the pre-/post-processing: robot-side x^R -> y^R, controller sees only x^C -> y^C;
    with a learning ``hold`` (hk_prepost.hold) the controller learns only where the hold lets it."""

    def __init__(self, controller, prepost: PrePost, hold=None):
        if controller.sensors != prepost.sensors or controller.motors != prepost.motors:
            raise FactorError(f"controller is {controller.sensors} -> {controller.motors}, framework is "
                              f"{prepost.sensors} -> {prepost.motors}")
        self.controller, self.prepost, self.hold = controller, prepost, hold
        self.x_c = np.zeros(prepost.sensors)
        self.y_c = np.zeros(prepost.motors)

    def step(self, x_robot) -> np.ndarray:
        learn = self.hold is None or self.hold.learns(self.prepost.b)     # (the b the sensors are divided by)
        self.x_c = self.prepost.pre(x_robot)
        self.y_c = (self.controller.step if learn else self.controller.step_no_learning)(self.x_c)
        return self.prepost.post(self.y_c)
