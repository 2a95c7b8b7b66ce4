"""Coloured uniform sensor noise, as LpzRobots' ColorUniformNoise (docs/experiment.md, Sensors and noise)."""
from __future__ import annotations

import numpy as np


class ColouredNoise:
    """Per channel n <- n + sqrt(tau) * sigma * U(-1, 1) - tau * n: low-pass filtered uniform noise whose
    stationary standard deviation is sigma / sqrt(3 (2 - tau)). sigma = 0 gives exactly zero."""

    def __init__(self, channels: int, sigma: float, tau: float, rng: np.random.Generator):
        self.sigma, self.tau, self.rng = sigma, tau, rng
        self.value = np.zeros(channels)
        self._gain = np.sqrt(tau) * sigma

    def sample(self) -> np.ndarray:
        if self.sigma == 0.0:
            return self.value
        self.value = self.value + self._gain * self.rng.uniform(-1.0, 1.0, self.value.size) - self.tau * self.value
        return self.value
