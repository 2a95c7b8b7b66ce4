"""DEP: differential extrinsic plasticity (Der and Martius 2015, PNAS 112(45) E6224), fully coupled.

    dx_t = x_t - x_{t-1}                                       sensor velocities
    W += rate (M^T dx_t dx_{t-theta}^T - W)                    the DEP rule (tau = 1 / rate), M the forward model
    C = kappa W / (|W| + reg)                                  normalised: per motor row, or the whole matrix
    y = tanh(C x + h),  h -= eps_h y                           controller, bias pulled toward a centred output
    M += eps_m (dx_t - M dy_{t-1}) dy_{t-1}^T                  forward model x_{t+1} - x_t = M (y_t - y_{t-1})

M starts as the identity (wheel sensors read back their own command); with eps_m = 0 it stays there, the paper's
simplest case. The rule learns from what the body does to the sensors, not from an error, so it needs no goal.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hk_common.config import param

from .controller import Controller, DiagonalInternals


@dataclass(frozen=True)
class DepConfig:
    kappa: float = param(1.2, "gain: the norm C is scaled to", lo=0.0, hi=100.0)
    rate: float = param(0.1, "update rate of W per step (1 / tau)", lo=0.0, hi=1.0)
    time_dist: int = param(1, "theta: delay in steps of the second velocity in the rule", lo=1, hi=100)
    normalization: str = param("individual", "individual: each motor's row of C scaled to kappa; global: the "
                               "whole matrix", choices=("individual", "global"))
    regularization: float = param(1e-8, "added to the norm so that W near 0 gives C near 0", lo=0.0, hi=1.0,
                                  lo_open=True)
    eps_h: float = param(0.0, "learning rate of the bias h", lo=0.0, hi=1.0)
    eps_m: float = param(0.0, "learning rate of the forward model M (0: M stays the identity)", lo=0.0, hi=1.0)
    buffersize: int = param(10, "learning starts after this many steps", lo=1, hi=100000)


class Dep(DiagonalInternals, Controller):
    Config = DepConfig
    MODEL = "M"             # it shows E and the diagonals of C and of its model M
    FIXED = ("time_dist", "buffersize")

    def __init__(self, sensors: int, motors: int, rng: np.random.Generator, config: DepConfig | None = None):
        super().__init__(sensors, motors, rng, config)
        n, m = sensors, motors
        self.M = np.eye(n, m)
        self.W = np.zeros((m, n))
        self.C = np.zeros((m, n))
        self.h = np.zeros(m)
        self.E = 0.0                # |dx_t - M dy_{t-1}|^2, the model's error (DEP minimises nothing)
        self.t = 0
        depth = self.config.time_dist + 2
        self._x = [np.zeros(n)] * depth          # x_{t-depth+1} .. x_t
        self._y = [np.zeros(m)] * 2              # y_{t-2}, y_{t-1}

    def _push(self, x) -> None:
        self._x = self._x[1:] + [self.check_input(x)]
        self.t += 1

    def _output(self) -> np.ndarray:
        y = np.tanh(self.C @ self._x[-1] + self.h)
        self._y = [self._y[-1], y]
        return y

    def step_no_learning(self, x) -> np.ndarray:
        self._push(x)
        return self._output().copy()

    def step(self, x) -> np.ndarray:
        self._push(x)
        if self.t > self.config.buffersize:
            self._learn()
        y = self._output()
        self.h = self.h - self.config.eps_h * y
        return y.copy()

    def _learn(self) -> None:
        cfg, xs = self.config, self._x
        dx = xs[-1] - xs[-2]
        dx_old = xs[-1 - cfg.time_dist] - xs[-2 - cfg.time_dist]
        dy = self._y[-1] - self._y[-2]
        err = dx - self.M @ dy
        self.E = float(err @ err)
        if cfg.eps_m > 0:
            self.M = self.M + cfg.eps_m * np.outer(err, dy)
        self.W = self.W + cfg.rate * (np.outer(self.M.T @ dx, dx_old) - self.W)
        if cfg.normalization == "individual":
            norms = np.linalg.norm(self.W, axis=1, keepdims=True)
        else:
            norms = np.linalg.norm(self.W)
        self.C = cfg.kappa * self.W / (norms + cfg.regularization)

    def state(self) -> dict:
        return {"C": self.C.copy(), "M": self.M.copy(), "W": self.W.copy(), "h": self.h.copy(), "E": self.E,
                "t": self.t}
