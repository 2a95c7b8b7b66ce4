"""Sox: the later standard homeokinetic controller of LpzRobots (LpzRobots' selforg/controller/sox.cpp).

    y = tanh(C (x + creativity v_avg) + h)                     controller
    xi = x_t - (A y_{t-1} + b + S x_{t-1})                      forward model with a sensor branch S and bias b
    L = A diag(g') C + S,  v = L^+ xi,  chi = L^+T v            linearised loop and its pseudo-inverse
    mu = g' * (A^T chi),  eps_rel = 2 sense mu * (C v)
    C += clip_0.05(eps_c (mu (v + harmony x)^T - (eps_rel * y) x^T)) + clip_0.05(damping (C_native - C)^3)
    h += clip_0.05(eps_c (harmony mu - eps_rel * y))
    A += clip_0.1(eps_a xi (y + causeaware A^+ xi)^T) + clip_0.1(damping (I - A)^3), S and b by delta rules

Only the plain pseudo-inverse (LpzRobots' pseudo = 0) and the linear error (Logarithmic off) are offered.

With ``coupled = False`` A, C and S stay diagonal: one 1-D Sox per wheel, the way the paper wires its own H1 (four
1-D channels). Inside the framework that is what keeps Sox rolling (docs/generality.md): fully coupled, it learns
the framework's switching of b between the robot's sides as a coupling between them.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hk_common.config import ConfigError, param

from .controller import Controller, DiagonalInternals
from .homeokinetic import clipped


@dataclass(frozen=True)
class SoxConfig:
    eps_c: float = param(0.1, "learning rate of the controller C, h", lo=0.0, hi=10.0)
    eps_a: float = param(0.1, "learning rate of the model A, S, b", lo=0.0, hi=10.0)
    sense: float = param(1.0, "sensitivity: weight of the error-amplification term", lo=0.0, hi=100.0)
    creativity: float = param(0.0, "share of the averaged reconstruction error added to the input", lo=0.0,
                              hi=1.0)
    harmony: float = param(0.0, "pull of v toward the sensor values", lo=0.0, hi=1.0)
    causeaware: float = param(0.01, "share of the motor-space error in the model update", lo=0.0, hi=1.0)
    damping: float = param(1e-5, "pull of A, C, S, b toward their native values", lo=0.0, hi=1.0)
    extended_model: bool = param(True, "learn the sensor branch S of the model")
    init_feedback: float = param(1.0, "C starts as this times the identity", lo=0.0, hi=10.0)
    coupled: bool = param(True, "fully coupled n x n A, C, S (LpzRobots' Sox); false: one 1-D Sox per sensor and "
                          "motor (A, C, S diagonal)")
    buffersize: int = param(10, "learning starts after this many steps", lo=1, hi=100000)


class Sox(DiagonalInternals, Controller):
    Config = SoxConfig
    FIXED = ("init_feedback", "buffersize", "extended_model", "coupled")

    def __init__(self, sensors: int, motors: int, rng: np.random.Generator, config: SoxConfig | None = None):
        super().__init__(sensors, motors, rng, config)
        n, m, cfg = sensors, motors, self.config
        if not cfg.coupled and n != m:
            raise ConfigError(f"Sox: coupled = false needs one sensor per motor, got {n} sensors and {m} motors")
        self.A = np.eye(n, m)
        self.C = cfg.init_feedback * np.eye(m, n)
        self.S = 0.05 * np.eye(n) if cfg.extended_model else np.zeros((n, n))
        self.b = np.zeros(n)
        self.h = np.zeros(m)
        self.A_native, self.C_native = np.eye(n, m), 1.2 * np.eye(m, n)
        self.v_avg = np.zeros(n)
        self.E = 0.0
        self.t = 0
        self.skipped = 0
        self._x_prev, self._y_prev = np.zeros(n), np.zeros(m)

    def _act(self, x) -> tuple[np.ndarray, np.ndarray]:
        x = self.check_input(x)
        y = np.tanh(self.C @ (x + self.config.creativity * self.v_avg) + self.h)
        self.t += 1
        return x, y

    def step_no_learning(self, x) -> np.ndarray:
        x, y = self._act(x)
        self._x_prev, self._y_prev = x, y
        return y.copy()

    def step(self, x) -> np.ndarray:
        x, y = self._act(x)
        if self.t > self.config.buffersize:
            self._learn(x)
        self._x_prev, self._y_prev = x, y
        return y.copy()

    def _learn(self, x_f: np.ndarray) -> None:
        cfg, A, C, S = self.config, self.A, self.C, self.S
        x, y_c = self._x_prev, self._y_prev
        xi = x_f - (A @ y_c + self.b + S @ x)
        y = np.tanh(C @ x + self.h)
        g1 = 1.0 - y * y
        try:
            L_pinv = np.linalg.pinv(A * g1 @ C + S)
            eta = np.linalg.pinv(A) @ xi
        except np.linalg.LinAlgError:
            self.skipped += 1
            return
        y_hat = y + cfg.causeaware * eta
        v = L_pinv @ xi
        chi = L_pinv.T @ v
        mu = g1 * (A.T @ chi)
        eps_rel = 2.0 * cfg.sense * mu * (C @ v)
        v_hat = v + cfg.harmony * x
        d = cfg.damping
        dA = clipped(cfg.eps_a * np.outer(xi, y_hat), 0.1) + clipped(d * (self.A_native - A) ** 3, 0.1)
        dS = clipped(cfg.eps_a * np.outer(xi, x) - 10.0 * d * S, 0.1) if cfg.extended_model else 0.0
        db = clipped(cfg.eps_a * xi - d * self.b, 0.1)
        dC = clipped(cfg.eps_c * (np.outer(mu, v_hat) - np.outer(eps_rel * y, x)), 0.05) + \
            clipped(d * (self.C_native - C) ** 3, 0.05)
        dh = clipped(cfg.eps_c * (cfg.harmony * mu - eps_rel * y), 0.05)
        if not cfg.coupled:             # every matrix stays diagonal: the channels learn independently
            dA, dC = np.diag(np.diag(dA)), np.diag(np.diag(dC))
            if cfg.extended_model:
                dS = np.diag(np.diag(dS))
        updates = (dA, dS, db, dC, dh)
        if not all(np.all(np.isfinite(u)) for u in updates):
            self.skipped += 1
            return
        self.A = A + dA
        self.S = S + dS
        self.b = self.b + db
        self.C = C + dC
        self.h = self.h + dh
        self.v_avg += 0.1 * (v - self.v_avg)
        self.E = float(v @ v)

    def state(self) -> dict:
        return {"C": self.C.copy(), "A": self.A.copy(), "S": self.S.copy(), "b": self.b.copy(),
                "h": self.h.copy(), "E": self.E, "t": self.t, "skipped": self.skipped}
