"""A central pattern generator: the SO(2) oscillator of Pasemann, Hild and Zahedi (2003), as Manoonpong's
walking machines use it, behind the Controller interface (docs/hexapod.md).

    o_{t+1} = tanh(W o_t),   W = alpha [[cos phi, sin phi], [-sin phi, cos phi]]

Two neurons without bias: for alpha slightly above 1 their outputs circle with period 2 pi / phi steps and
amplitude about 2 sqrt((alpha - 1) / alpha^3) (tanh's cubic term, averaged over the circle); o_1 rises while
o_2 > 0 (o_2 is a quarter period ahead of o_1). Motor i gets ``gain * sign_i * o_{neuron_i}``: the
default mapping is the hexapod's tripod gait (hk_sim.bodies.hexapod's motor order). It has no sensors to learn from:
it ignores x.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hk_common.config import ConfigError, param

from .controller import Controller

# Tripod gait for the hexapod's motors (swing fl fr ml mr hl hr, then lift fl fr ml mr hl hr): tripod A (fl, mr,
# hl) swings with o_1 and lifts with o_2, tripod B (fr, ml, hr) in antiphase. A leg is lifted while its foot
# swings forward (o_2 > 0 while o_1 rises) and pushes the body forward while its foot is down.
TRIPOD_A = (1.0, -1.0, -1.0, 1.0, 1.0, -1.0)
TRIPOD_NEURON = (0,) * 6 + (1,) * 6
TRIPOD_SIGN = TRIPOD_A + TRIPOD_A


@dataclass(frozen=True)
class CpgConfig:
    alpha: float = param(1.01, "the oscillator's gain: above 1 it oscillates, the further the larger", lo=1.0,
                         hi=3.0, lo_open=True)
    phi: float = param(0.1 * math.pi, "rotation per step in rad: the period is about 2 pi / phi steps", lo=0.0,
                       hi=math.pi, lo_open=True)
    gain: float = param(4.0, "motor command per unit of neuron output", lo=0.0, hi=100.0)
    neuron: tuple[int, ...] = param(TRIPOD_NEURON, "the neuron (0 or 1) that drives each motor", lo=0, hi=1)
    sign: tuple[float, ...] = param(TRIPOD_SIGN, "the sign (+1 or -1) with which it drives that motor", lo=-1.0,
                                    hi=1.0)
    initial: tuple[float, ...] = param((), "the neurons' outputs at the start (not both 0: a fixed point); empty: "
                                       "0.1 at a phase drawn from the run's seeded generator", lo=-1.0, hi=1.0)

    def validate(self) -> None:
        if len(self.neuron) != len(self.sign):
            raise ConfigError(f"'neuron' and 'sign' must have one entry per motor, got {len(self.neuron)} and "
                              f"{len(self.sign)}")
        if any(abs(s) != 1.0 for s in self.sign):
            raise ConfigError(f"'sign' entries must be +1 or -1, got {list(self.sign)}")
        if self.initial and (len(self.initial) != 2 or not any(self.initial)):
            raise ConfigError(f"'initial' must be empty or two outputs, not both 0 (the oscillator would stay "
                              f"there), got {list(self.initial)}")


def rotation(alpha: float, phi: float) -> np.ndarray:
    c, s = math.cos(phi), math.sin(phi)
    return alpha * np.array([[c, s], [-s, c]])


class Cpg(Controller):
    Config = CpgConfig
    FIXED = ("neuron", "sign", "initial")

    def __init__(self, sensors: int, motors: int, rng: np.random.Generator, config: CpgConfig | None = None):
        super().__init__(sensors, motors, rng, config)
        cfg = self.config
        if len(cfg.neuron) != motors:
            raise ConfigError(f"Cpg: 'neuron' and 'sign' must have one entry per motor ({motors}), got "
                              f"{len(cfg.neuron)}")
        self.neuron, self.sign = np.array(cfg.neuron), np.array(cfg.sign)
        if cfg.initial:
            self.o = np.array(cfg.initial, dtype=float)
        else:                           # the seed sets the gait's phase, so that runs differ as their seeds do
            phase = rng.uniform(0.0, 2 * math.pi)
            self.o = 0.1 * np.array([math.cos(phase), math.sin(phase)])
        self.t = 0

    def step(self, x) -> np.ndarray:
        """The next outputs of the oscillator, mapped to the motors; x is checked and ignored."""
        self.check_input(x)
        self.o = np.tanh(rotation(self.config.alpha, self.config.phi) @ self.o)
        self.t += 1
        return self.config.gain * self.sign * self.o[self.neuron]

    step_no_learning = step            # nothing to learn

    def state(self) -> dict:
        return {"o": self.o.copy(), "W": rotation(self.config.alpha, self.config.phi), "t": self.t}

    @classmethod
    def internal_names(cls, motors) -> tuple[str, ...]:
        """The two neurons' outputs: what it has (no error, no learned matrix)."""
        return ("o_0", "o_1")

    def internals(self) -> list[float]:
        return [float(v) for v in self.o]
