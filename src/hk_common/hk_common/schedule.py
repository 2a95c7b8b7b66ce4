"""The time schedule of one run (docs/experiment.md, Timing), in seconds of simulated time.

    [0, h1_only_end)            H1 alone, b = 1, no Q-learning
    [h1_only_end, constant_end) Q-learning at the full rate and exploration
    [constant_end, decay_end)   both decay linearly to 0 (exploration restarts from decay_exploration)
    [decay_end, ...)            frozen and greedy; H1 keeps learning
    [test_normal_start, test_normal_end), [test_defect_start, test_defect_end)   goals are counted
"""
from __future__ import annotations

from hk_common.config import ConfigError

SCHEDULE_KEYS = ("h1_only_end", "constant_end", "decay_end", "test_normal_start", "test_normal_end",
                 "test_defect_start", "test_defect_end")


def check_schedule(cfg) -> None:
    """The phase boundaries of ``cfg`` (any object with the SCHEDULE_KEYS attributes) must not go backwards."""
    for a, b in zip(SCHEDULE_KEYS, SCHEDULE_KEYS[1:]):
        if a != "decay_end" and getattr(cfg, a) > getattr(cfg, b):
            raise ConfigError(f"'{a}' must not come after '{b}'")


PHASES = ("h1_only", "learning", "decay", "frozen")


class Schedule:
    """The schedule of ``cfg`` (with the SCHEDULE_KEYS times in s) in control steps of length dt, every
    boundary rounded to a whole step."""

    def __init__(self, cfg, dt: float):
        self.dt = dt
        k = {name: round(getattr(cfg, name) / dt) for name in SCHEDULE_KEYS}
        self.start, self.constant_end, self.decay_end = k["h1_only_end"], k["constant_end"], k["decay_end"]
        self.windows = {"normal": (k["test_normal_start"], k["test_normal_end"]),
                        "defect": (k["test_defect_start"], k["test_defect_end"])}
        self.steps = k["test_defect_end"]

    def phase(self, step: int) -> str:
        if step < self.start:
            return "h1_only"
        if step < self.constant_end:
            return "learning"
        if step < self.decay_end:
            return "decay"
        return "frozen"

    def training(self, step: int) -> bool:
        return step < self.decay_end

    def rates(self, step: int, rate: float, exploration: float, decay_exploration: float) -> tuple[float, float]:
        """(learning rate, exploration) in force at ``step``."""
        phase = self.phase(step)
        if phase == "learning":
            return rate, exploration
        if phase == "decay":
            f = 1.0 - (step - self.constant_end) / (self.decay_end - self.constant_end)
            return rate * f, decay_exploration * f
        return 0.0, 0.0

    def window(self, step: int) -> str | None:
        for name, (a, b) in self.windows.items():
            if a <= step < b:
                return name
        return None

    def stage(self, step: int) -> str:
        """What the run is doing at ``step``, in words: H1 alone, learning, decay, frozen (before the tests),
        normal test, between the tests (where the defect comes), defective test, after the tests."""
        window = self.window(step)
        if window:
            return f"{window if window == 'normal' else 'defective'} test"
        if self.phase(step) != "frozen":
            return {"h1_only": "H1 alone", "learning": "learning", "decay": "decay"}[self.phase(step)]
        if step < self.windows["normal"][0]:
            return "frozen"
        return "between the tests" if step < self.windows["defect"][0] else "after the tests"

    def stages(self, steps: int) -> list[str]:
        """The stages a run of ``steps`` control steps went through, in order."""
        bounds = sorted({0, self.start, self.constant_end, self.decay_end, *(k for w in self.windows.values()
                                                                             for k in w)})
        out = []
        for k in (b for b in bounds if b < steps):
            if not out or out[-1] != self.stage(k):
                out.append(self.stage(k))
        return out

    def coverage(self, steps: int) -> dict[str, str]:
        """For each test window, how much of it a run of ``steps`` control steps covered: complete, partial, or
        not reached."""
        return {name: "complete" if steps >= b else "partial" if steps > a else "not reached"
                for name, (a, b) in self.windows.items()}
