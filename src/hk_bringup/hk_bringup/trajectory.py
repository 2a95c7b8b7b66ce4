"""The trajectory of a graph run as the supervisor takes it from the recording: a row per step of the topics it
needs, the goals reached as the referee's task topic says, and the trace in the batch runner's columns. Imports
no rclpy."""
from __future__ import annotations

import numpy as np

from hk_common.topics import TASK

from .recorder import TRACE_TOPICS
from .results import trace_columns, trace_row

TASK_ENTRY = {name: i for i, name in enumerate(TASK[1:])}             # entries of a task message


class Trajectory:
    """``steps`` steps of a run of ``cfg``; ``with_b``: whether b is among its topics (the framework's output)."""

    def __init__(self, cfg, steps: int, with_b: bool):
        self.cfg, self.steps = cfg, steps
        self.needed = tuple(t for t in TRACE_TOPICS if t != "b" or with_b)
        self.rows: dict[int, dict] = {}
        self.newest = -1                # the highest step seen on any topic of the trajectory
        self.reached = {"normal": 0, "defect": 0, "other": 0}     # the referee's counts, as the task topic says
        self.recorded_through = None    # lock-step: the last step the bag holds on every per-step topic

    def take(self, topic: str, data: list[float]) -> None:
        """A message of one of TRACE_TOPICS ([step, *entries])."""
        step = int(data[0])
        row = self.rows.setdefault(step, {})
        if topic in row:            # a second message for a step already taken: a foreign one, kept out of the trace
            return
        row[topic] = data[1:]
        self.newest = max(self.newest, step)
        if topic == "task" and step == self.newest:
            self.note_task(data)

    def note_task(self, data: list[float]) -> None:
        """The goals reached so far, from a task message ([step, *entries])."""
        if data:
            self.reached = {w: int(data[1 + TASK_ENTRY[f"reached_{w}"]]) for w in self.reached}

    def trace(self) -> np.ndarray:
        """The trajectory in the batch runner's columns, for every step whose row is complete."""
        rows = []
        through = self.steps if self.recorded_through is None else min(self.steps, self.recorded_through + 1)
        for k in range(through):
            r = self.rows.get(k)
            if r is None or not all(t in r for t in self.needed):
                break
            rows.append(trace_row(k, r["pose"], r["wheel_velocities"], r["motor_commands"],
                                  r.get("b", [1.0] * len(r["motor_commands"])), r["task"][TASK_ENTRY["active_goal"]]))
        return np.array(rows, dtype=float).reshape(-1, len(trace_columns(self.cfg.motors)))
