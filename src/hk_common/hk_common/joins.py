"""The lock-step (and real-time) pairing of a node's inputs by control step. Imports no rclpy."""
from __future__ import annotations

from collections.abc import Callable

from .config import ConfigError


class StepJoin:
    """Pairs the inputs of one node by control step for lock-step operation.

    ``offsets[i]`` says which step of input i belongs to output step k (0: the same step, -1: the previous one);
    ``initial[i]`` stands in for steps before 0. When all inputs of the next step are there, ``emit(k, values)``
    is called, strictly in step order. Each input's one publisher sends steps 0, 1, 2, ... in order (reliable,
    keep-all), so a message that is not the next step of its input is refused with a reason: a duplicate, a late
    one, or one that skips ahead (a node answering with a wrong step, a foreign or replayed message); it is never
    paired with a step.
    """

    def __init__(self, n_inputs: int, emit: Callable[[int, list], None], offsets=None, initial=None):
        self.offsets = list(offsets or [0] * n_inputs)
        self.initial = list(initial or [None] * n_inputs)
        self.emit = emit
        self.pending = [dict() for _ in range(n_inputs)]
        self.expected = [0] * n_inputs       # the next step each input must bring
        self.next = 0

    def push(self, i: int, step: int, values) -> str | None:
        """Add input i of ``step``; return a reason string if it was refused."""
        if step != self.expected[i]:
            if step > self.expected[i]:
                return (f"input {i}: step {step} skips ahead of step {self.expected[i]} (a wrong step, or a "
                        f"message from outside the graph)")
            if step - self.offsets[i] in self.pending[i]:
                return f"input {i}: duplicate message for step {step}"
            return f"input {i}: step {step} is out of date (expecting step {self.expected[i]})"
        self.expected[i] = step + 1
        self.pending[i][step - self.offsets[i]] = values      # (the output step this message serves)
        while True:
            k = self.next
            row = []
            for j, pend in enumerate(self.pending):
                if k + self.offsets[j] < 0:
                    row.append(self.initial[j])
                elif k in pend:
                    row.append(pend[k])
                else:
                    return None
            for j, pend in enumerate(self.pending):
                pend.pop(k, None)
            self.next = k + 1
            self.emit(k, row)


class LatestJoin:
    """Real-time counterpart of StepJoin: every message on input 0 is emitted at once with the latest values of
    the other inputs (``initial`` until one arrives)."""

    def __init__(self, n_inputs: int, emit: Callable[[int, list], None], offsets=None, initial=None):
        self.latest = list(initial or [None] * n_inputs)   # offsets do not matter: the latest value is used
        self.emit = emit

    def push(self, i: int, step: int, values) -> str | None:
        self.latest[i] = values
        if i == 0:
            self.emit(step, list(self.latest))
        return None


STEPPING = ("lockstep", "realtime")


def make_join(stepping: str, n_inputs: int, emit, offsets=None, initial=None):
    if stepping not in STEPPING:
        raise ConfigError(f"'stepping' must be one of {', '.join(STEPPING)}, got {stepping!r}")
    return (StepJoin if stepping == "lockstep" else LatestJoin)(n_inputs, emit, offsets, initial)
