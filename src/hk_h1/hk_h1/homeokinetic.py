"""The homeokinetic controller of the paper (LpzRobots' InvertNChannelController family; docs/experiment.md, H1).

    y = tanh(C x + h)                       controller
    x_hat = A y_{t-1}                       forward model, prediction error xi = x_t - x_hat
    L = A diag(g'(z)) C,  z = C x_d + h     linearised sensorimotor loop, x_d = x_{t-s4delay}
    v = L^-1 xi,  E = v^T v                 time-loop (reconstruction) error, minimised over C (and h)
    A += clip(eps factor_a xi y_d^T)        model learning

With ``coupled = False`` (the authors' set-up) A and C stay diagonal: n independent 1-D channels, one per wheel.
The same code with ``coupled = True`` is the fully coupled n x n controller.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from hk_common.config import ConfigError, param

from .controller import Controller, DiagonalInternals


@dataclass(frozen=True)
class HomeokineticConfig:
    eps: float = param(0.1, "learning rate of C (and h)", lo=0.0, hi=10.0)
    factor_a: float = param(1.0, "learning rate of the model A relative to eps", lo=0.0, hi=100.0)
    damping_c: float = param(0.0, "decay of C per step", lo=0.0, hi=1.0)
    buffersize: int = param(100, "learning starts after this many steps", lo=1, hi=100000)
    s4delay: int = param(1, "delay of x_d, y_d in steps", lo=1, hi=100)
    s4avg: int = param(1, "steps averaged into the controller input", lo=1, hi=100)
    bias_rule: str = param("no", "learning of h: no (h = 0), org (gradient), nonsymmetric (10 eps where y < 0)",
                           choices=("no", "org", "nonsymmetric"))
    gradient: str = param("exact", "gradient of E: exact, or the authors' forward finite difference",
                          choices=("exact", "finite_difference"))
    delta: float = param(0.01, "finite-difference step", lo=0.0, hi=1.0, lo_open=True)
    update_clip: float = param(0.1, "each entry of an update is clipped to +-update_clip", lo=0.0, hi=10.0,
                               lo_open=True)
    coupled: bool = param(False, "fully coupled n x n A and C instead of independent channels")
    init_scale: float = param(0.01, "A and C start with diagonal entries from U[0, init_scale)", lo=0.0, hi=10.0)


def tanh_derivs(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """tanh(z), its first and its second derivative."""
    y = np.tanh(z)
    g1 = 1.0 - y * y
    return y, g1, -2.0 * y * g1


def solve(L: np.ndarray, b: np.ndarray, diagonal: bool) -> np.ndarray:
    """L^-1 b; for the independent channels L is diagonal and a division is exact and 10x cheaper."""
    if diagonal:
        d = np.diagonal(L)
        if not d.all():
            raise np.linalg.LinAlgError("singular L")
        return b / d
    return np.linalg.solve(L, b)


def time_loop_error(A, C, h, x_t, x_d, y_d, diagonal: bool = False) -> float:
    """E = |L^-1 xi|^2 for the given parameters (used by the finite-difference rule and the tests)."""
    xi = x_t - A @ y_d
    _, g1, _ = tanh_derivs(C @ x_d + h)
    v = solve(A * g1 @ C, xi, diagonal)
    return float(v @ v)


def channel_errors(A, C, h, x_t, x_d, y_d) -> np.ndarray:
    """Each independent channel's own E_i = (xi_i / L_ii)^2 (diagonal A and C), without summing them."""
    a, c = np.diagonal(A), np.diagonal(C)
    xi = x_t - a * y_d
    _, g1, _ = tanh_derivs(c * x_d + h)
    L = a * g1 * c
    if not L.all():
        raise np.linalg.LinAlgError("singular L")
    return (xi / L) ** 2


def time_loop_gradient(A, C, h, x_t, x_d, y_d, diagonal: bool = False):
    """E and its exact gradients dE/dC and dE/dh.

    With u = L^-T v: dE = -2 u^T dL v and dL = A dG C + A G dC, dG = diag(g''(z) (dC x_d + dh)).
    """
    xi = x_t - A @ y_d
    _, g1, g2 = tanh_derivs(C @ x_d + h)
    L = A * g1 @ C
    v = solve(L, xi, diagonal)
    u = solve(L.T, v, diagonal)
    atu = A.T @ u
    dz = -2.0 * atu * (C @ v) * g2                 # dE/dz through g'
    grad_c = -2.0 * (g1 * atu)[:, None] * v[None, :] + dz[:, None] * x_d[None, :]
    return float(v @ v), xi, grad_c, dz


def clipped(m: np.ndarray, c: float) -> np.ndarray:
    """Every entry clipped to [-c, c] (np.clip costs twice as much on arrays this small)."""
    return np.minimum(np.maximum(m, -c), c)


class Homeokinetic(DiagonalInternals, Controller):
    """Homeokinetic controller; n = m sensors and motors."""

    Config = HomeokineticConfig
    FIXED = ("coupled", "s4delay", "s4avg", "init_scale")

    def __init__(self, sensors: int, motors: int, rng: np.random.Generator, config: HomeokineticConfig | None = None):
        super().__init__(sensors, motors, rng, config)
        if sensors != motors:
            raise ConfigError(f"Homeokinetic needs as many sensors as motors, got {sensors} and {motors}")
        n, cfg = motors, self.config
        self.mask = np.ones((n, n)) if cfg.coupled else np.eye(n)
        self.C = np.diag(rng.uniform(0.0, cfg.init_scale, n))
        self.A = np.diag(rng.uniform(0.0, cfg.init_scale, n))
        self.h = np.zeros(n)
        self.E = 0.0
        self.xi = np.zeros(n)
        self.t = 0
        self.skipped = 0       # learning steps skipped because L was singular or the update not finite
        depth = max(cfg.s4delay, cfg.s4avg) + 1
        self._x = deque([np.zeros(n)] * depth, maxlen=depth)
        self._y = deque([np.zeros(n)] * depth, maxlen=depth)

    # -- acting ------------------------------------------------------------------------------------------------
    def _act(self, x) -> np.ndarray:
        self._x.append(self.check_input(x))
        k = self.config.s4avg
        x_avg = self._x[-1] if k == 1 else np.mean(list(self._x)[-k:], axis=0)
        y = np.tanh(self.C @ x_avg + self.h)
        self._y.append(y)
        self.t += 1
        return y

    def step_no_learning(self, x) -> np.ndarray:
        return self._act(x).copy()

    def step(self, x) -> np.ndarray:
        y = self._act(x)
        if self.t > self.config.buffersize:
            self._learn()
        return y.copy()

    # -- learning ----------------------------------------------------------------------------------------------
    def _learn(self) -> None:
        cfg = self.config
        d = cfg.s4delay
        x_t, x_d, y_d = self._x[-1], self._x[-1 - d], self._y[-1 - d]
        try:
            E, xi, grad_c, grad_h = time_loop_gradient(self.A, self.C, self.h, x_t, x_d, y_d, not cfg.coupled)
            if cfg.gradient == "finite_difference":
                grad_c, grad_h = self._finite_difference(E, x_t, x_d, y_d)
        except np.linalg.LinAlgError:
            self.skipped += 1
            return
        clip = cfg.update_clip
        dC = clipped(-cfg.eps * grad_c * self.mask - cfg.damping_c * self.C, clip)
        dA = clipped(cfg.eps * cfg.factor_a * (xi[:, None] * y_d[None, :]) * self.mask, clip)
        if cfg.bias_rule == "no":
            dh = np.zeros_like(self.h)
        else:
            rate = cfg.eps * (np.where(self._y[-1] < 0, 10.0, 1.0) if cfg.bias_rule == "nonsymmetric" else 1.0)
            dh = clipped(-rate * grad_h, clip)
        # (The arrays' own methods: np.all's dispatch costs more than the test on arrays this small.)
        if not (np.isfinite(dC).all() and np.isfinite(dA).all() and np.isfinite(dh).all()):
            self.skipped += 1
            return
        self.C += dC
        self.A += dA
        self.h += dh
        self.E, self.xi = E, xi

    def _finite_difference(self, E, x_t, x_d, y_d):
        """The authors' rule: forward differences of E over every free entry of C and over h. With independent
        channels each channel's entries are differenced on that channel's own error, as in the authors' four
        separate controllers: one channel's large E then cannot leak round-off into another's update."""
        delta, cfg = self.config.delta, self.config
        if not cfg.coupled:
            e = channel_errors(self.A, self.C, self.h, x_t, x_d, y_d)
            grad_c = np.diag((channel_errors(self.A, self.C + delta * np.eye(self.motors), self.h, x_t, x_d, y_d)
                              - e) / delta)
            grad_h = (channel_errors(self.A, self.C, self.h + delta, x_t, x_d, y_d) - e) / delta \
                if cfg.bias_rule != "no" else np.zeros_like(self.h)
            return grad_c, grad_h
        grad_c = np.zeros_like(self.C)
        for i, j in zip(*np.nonzero(self.mask)):
            C = self.C.copy()
            C[i, j] += delta
            grad_c[i, j] = (time_loop_error(self.A, C, self.h, x_t, x_d, y_d) - E) / delta
        grad_h = np.zeros_like(self.h)
        if cfg.bias_rule != "no":
            for i in range(self.h.size):
                h = self.h.copy()
                h[i] += delta
                grad_h[i] = (time_loop_error(self.A, self.C, h, x_t, x_d, y_d) - E) / delta
        return grad_c, grad_h

    def state(self) -> dict:
        return {"C": self.C.copy(), "A": self.A.copy(), "h": self.h.copy(), "E": self.E, "xi": self.xi.copy(),
                "t": self.t, "skipped": self.skipped}
