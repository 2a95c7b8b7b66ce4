"""Configuration of the pre-/post-processing stage."""
from __future__ import annotations

from dataclasses import dataclass

from hk_common.config import ConfigError, param
from hk_common.topics import WHEELS

from .framework import PrePost


@dataclass(frozen=True)
class PrePostConfig:
    motors: int = param(len(WHEELS), "number of motors k (one factor b each)", lo=1, hi=1000)
    sensor_map: tuple[int, ...] = param((), "motor index of each sensor (l >= k entries); empty: one sensor "
                                          "per motor, in order", lo=0)
    initial_b: tuple[float, ...] = param((), "factors b in force before H2's first message; empty: all 1",
                                         lo=0.0, lo_open=True)

    def validate(self) -> None:
        if any(v >= self.motors for v in self.sensor_map):
            raise ConfigError(f"'sensor_map' entries must be motor indices 0..{self.motors - 1}")
        if self.sensor_map and len(self.sensor_map) < self.motors:
            raise ConfigError(f"'sensor_map' must have at least {self.motors} entries")
        if self.initial_b and len(self.initial_b) != self.motors:
            raise ConfigError(f"'initial_b' must have {self.motors} entries")

    def make(self) -> PrePost:
        return PrePost(self.motors, self.sensor_map or None, self.initial_b or None)
