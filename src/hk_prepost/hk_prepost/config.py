"""Configuration of the pre-/post-processing stage."""
from __future__ import annotations

from dataclasses import dataclass

from hk_common.config import ConfigError, param

from .framework import PrePost
from .hold import LearningHold


@dataclass(frozen=True)
class PrePostConfig:
    sensor_map: tuple[int, ...] = param((), "motor index of each sensor (l >= k entries); empty: one sensor "
                                          "per motor, in order", lo=0, read_only=True)
    initial_b: tuple[float, ...] = param((), "factors b in force before H2's first message; empty: all 1",
                                         lo=0.0, lo_open=True, read_only=True)
    learning_hold: int = param(0, "H1 acts without learning for this many steps after b changes (0: it learns every "
                               "step, the paper's framework; hk_prepost.hold, docs/generality.md)", lo=0, hi=1000,
                               read_only=True)

    def make(self, motors: int) -> PrePost:
        """The stage for a robot with ``motors`` motors (one factor b each); ConfigError if this configuration
        does not fit it."""
        if any(v >= motors for v in self.sensor_map):
            raise ConfigError(f"'sensor_map' entries must be motor indices 0..{motors - 1}")
        if self.sensor_map and len(self.sensor_map) < motors:
            raise ConfigError(f"'sensor_map' must have at least {motors} entries")
        if self.initial_b and len(self.initial_b) != motors:
            raise ConfigError(f"'initial_b' must have {motors} entries")
        return PrePost(motors, self.sensor_map or None, self.initial_b or None)

    def make_hold(self) -> LearningHold | None:
        """The learning hold, or None in the paper's framework (no hold)."""
        return LearningHold(self.learning_hold) if self.learning_hold else None
