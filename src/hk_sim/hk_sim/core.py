"""The simulator's step, written once for every engine (hk_sim.engines): the commands checked, the defect switched
on and off with the body's physical part, the commands' and readings' gains and the sensor noise applied, the
observation made. An engine's world supplies only what it does in its own physics: actuate, degrade, read.
Imports no rclpy and no engine.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .defects import HEALTHY
from .noise import ColouredNoise


class CommandError(ValueError):
    """A motor command vector has the wrong length or non-finite entries."""


@dataclass(frozen=True)
class Observation:
    """What the robot senses after a control step (``step`` counts control steps since reset)."""
    step: int
    time: float              # simulated time in s
    wheel: np.ndarray        # x^R: one sensor per motor (Nimm4: wheel rate / wheel_speed; hexapod: joint angle /
                             # its range), with noise and the defect applied
    pose: np.ndarray         # x, y in m, yaw in rad (world frame, exact)
    velocity: np.ndarray     # vx, vy in m/s (world frame), yaw rate in rad/s (exact)
    contact: bool            # the robot touches a wall or an obstacle
    defect: bool             # the defect is in force
    joints: tuple = ((), (), ())    # each motor's joint position (rad), velocity (rad/s) and motor torque (N m):
                                    # the truth, before the defect and the noise

    def pose_values(self) -> list[float]:
        """The entries of the pose topic after its step: time, x, y, yaw, vx, vy, yaw rate, contact, defect."""
        return [self.time, *self.pose, *self.velocity, float(self.contact), float(self.defect)]


def check_commands(commands, motors) -> list[float]:
    """The commands, one per motor (named ``motors``), as floats clipped to [-1, 1]; CommandError if malformed.
    (Plain floats: this runs at every control step and numpy costs more than it saves on a few numbers.)"""
    n = len(motors)
    try:
        values = [float(v) for v in commands]
    except (TypeError, ValueError):
        raise CommandError(f"expected {n} numeric motor commands, got {commands!r}") from None
    if len(values) != n:
        raise CommandError(f"expected {n} motor commands ({', '.join(motors)}), got {len(values)}")
    if not all(map(math.isfinite, values)):
        raise CommandError(f"motor commands must be finite, got {values}")
    return [min(1.0, max(-1.0, v)) for v in values]


class SimulatorCore:
    """The step of a simulated world. A subclass sets ``cfg``, ``motors`` and ``fault``, ends its reset with
    ``_started(seed)``, and gives ``_actuate(commands)`` (one control step of its physics), ``_degrade(fault)`` (the
    defect's physical part, or HEALTHY to undo it) and ``_observe(defect)``, which reads its body and passes the raw
    sensor values through ``_sensed``."""
    _degraded = False
    noise = None                    # (until the first reset)
    step_count = 0

    def step(self, commands) -> Observation:
        """Apply motor commands in [-1, 1] (clipped; in the body's motor order, Nimm4: FL, FR, RL, RR) for one
        control step. From defect_time the defect acts (hk_sim.defects): on the commands, the readings, the
        noise, and once, as it starts, on the body."""
        if self.noise is None:
            raise RuntimeError(f"{type(self).__name__}.step: reset(seed) it first")
        cmd = check_commands(commands, self.motors)
        defect = self._defect_active()
        if defect != self._degraded:            # the body as the defect leaves it, or (defect_time moved) back
            self._degrade(self.fault if defect else HEALTHY)
            self._degraded = defect
        self._actuate([c * g for c, g in zip(cmd, self.fault.command_gain)] if defect else cmd)
        self.step_count += 1
        return self._observe(defect)

    @property
    def time(self) -> float:
        return self.step_count * self.cfg.control_dt

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _started(self, seed: int) -> Observation:
        """The end of an engine's reset: the step count and the defect as at the start, the noise seeded; the
        first observation."""
        cfg = self.cfg
        self.noise = ColouredNoise(len(self.motors), cfg.noise_strength, cfg.noise_tau, np.random.default_rng(seed))
        self.step_count = 0
        self._degraded = False
        return self._observe(self._defect_active())

    def _defect_active(self) -> bool:
        return 0.0 <= self.cfg.defect_time <= self.time + 1e-9

    def _sensed(self, raw, defect: bool) -> np.ndarray:
        """x^R from the body's raw sensor values: the defect's reading gains, then the noise (its gain too)."""
        wheel = np.array([v * g for v, g in zip(raw, self.fault.reading_gain)] if defect else raw)
        wheel += self.noise.sample() * self.fault.noise_gain if defect else self.noise.sample()
        return wheel
