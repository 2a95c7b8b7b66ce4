"""The learning hold: the framework lets H1 act without learning for a few control steps after b changes. Imports
no rclpy.

The paper's framework keeps H1's sensorimotor loop unchanged by b only once the wheels have reached their new
rates (x^R = b y^C, so x^C = y^C). For a step or two after b changes they have not, and x^C jumps by up to the
ratio of the two b. A controller that learns the correlations between its channels (Sox fully coupled) or the
derivatives of its sensors (DEP) takes those jumps, which H2's switching makes all the time, for the body's own
dynamics, and learns them (docs/generality.md). With ``steps`` > 0 it does not learn from them: the steps
k+1 .. k+steps after a change of b at step k are run with ``step_no_learning``. ``steps`` = 0 is the paper's
framework. The hold is the framework's (the wiring's), not H1's: H1 is told only whether it learns (in the graph,
by the pre-processing node on the topic ``learn``), and knows nothing of b.
"""
from __future__ import annotations

import numpy as np


class LearningHold:
    def __init__(self, steps: int):
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
            raise ValueError(f"the learning hold is a number of steps >= 0, got {steps!r}")
        self.steps = steps
        self._left = 0
        self._last: np.ndarray | None = None

    def learns(self, b_sensed) -> bool:
        """Whether H1 learns at this step, given the b its sensors were divided by (b_{k-1}); None (before the
        first b) counts as no change."""
        if b_sensed is not None:
            b = np.asarray(b_sensed, dtype=float)
            if self._last is not None and not np.array_equal(b, self._last):
                self._left = self.steps
            self._last = b
        if self._left:
            self._left -= 1
            return False
        return True
