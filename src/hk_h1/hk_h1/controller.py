"""The controller interface of the project: a controller knows only x -> y (after LpzRobots' AbstractController).

It is made with its sensor and motor counts, a seeded generator and a configuration; it knows nothing about
robots, goals or ROS. The pre-/post-processing framework and every node wrap controllers through this interface.
A controller also says what it shows of itself (after LpzRobots' Inspectable): ``internal_names`` names the values
``internals`` returns, which the H1 node publishes on h1_state with those names as the layout.
"""
from __future__ import annotations

import json
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from hk_common.config import ConfigError, as_dict, build, updated
from hk_common.files import write_atomic


class Controller(ABC):
    """Base of all controllers. Subclasses set ``Config`` (a dataclass of hk_common.config params)."""

    Config: type
    FIXED: tuple[str, ...] = ()     # parameters that can only be set at construction

    def __init__(self, sensors: int, motors: int, rng: np.random.Generator, config=None):
        if not (isinstance(sensors, int) and isinstance(motors, int)) or sensors < 1 or motors < 1:
            raise ConfigError(f"{type(self).__name__}: sensor and motor counts must be positive integers, "
                              f"got {sensors!r} and {motors!r}")
        if not isinstance(rng, np.random.Generator):
            raise TypeError("rng must be a numpy.random.Generator (seed it from the run's config)")
        self.sensors, self.motors, self.rng = sensors, motors, rng
        self.config = config if config is not None else build(self.Config)
        if not isinstance(self.config, self.Config):
            raise TypeError(f"config must be a {self.Config.__name__}")

    @abstractmethod
    def step(self, x: np.ndarray) -> np.ndarray:
        """Act on sensor vector x and learn from it; return the motor vector y."""

    @abstractmethod
    def step_no_learning(self, x: np.ndarray) -> np.ndarray:
        """Act on x without changing any learned quantity."""

    @abstractmethod
    def state(self) -> dict[str, np.ndarray | float]:
        """Internal quantities (matrices, errors, ...) as copies, for h1_state.json at the end of a run."""

    @classmethod
    @abstractmethod
    def internal_names(cls, motors: Sequence[str]) -> tuple[str, ...]:
        """The names of what ``internals`` returns, for a robot with these motor names (h1_state's layout after
        its step)."""

    @abstractmethod
    def internals(self) -> list[float]:
        """The values it shows while it runs, in ``internal_names`` order."""

    # -- parameters by name --------------------------------------------------------------------------------------
    def params(self) -> dict:
        return as_dict(self.config)

    def set_params(self, changes: Mapping) -> None:
        """Change parameters by name; on any bad value raise ConfigError and keep every old value."""
        fixed = set(self.FIXED) & set(changes)
        if fixed:
            raise ConfigError(f"{type(self).__name__}: {', '.join(sorted(fixed))} can only be set at construction")
        self.config = updated(self.config, changes, type(self).__name__)

    def check_input(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.shape != (self.sensors,):
            raise ValueError(f"{type(self).__name__}: expected {self.sensors} sensor values, got shape {x.shape}")
        if not np.isfinite(x).all():
            raise ValueError(f"{type(self).__name__}: sensor values must be finite, got {x.tolist()}")
        return x


class DiagonalInternals:
    """For a controller with an error E, a controller matrix C and a model matrix A (attributes of those names):
    it shows E and the diagonals of C and A, one entry per motor."""

    MODEL = "A"             # the model matrix's name

    @classmethod
    def internal_names(cls, motors: Sequence[str]) -> tuple[str, ...]:
        return ("E",) + tuple(f"C_{m}" for m in motors) + tuple(f"{cls.MODEL}_{m}" for m in motors)

    def internals(self) -> list[float]:
        return [float(self.E), *np.diag(self.C), *np.diag(getattr(self, self.MODEL))]


def save_state(path: str | Path, controller: Controller) -> None:
    """The controller's ``state()`` as JSON, every number exact (JSON floats round-trip), written atomically."""
    doc = {"controller": type(controller).__name__,
           "state": {key: np.asarray(value).tolist() for key, value in controller.state().items()}}
    write_atomic(Path(path), json.dumps(doc, indent=1))
