"""The parameters every node of the graph has besides its core's (a node adds its own in a subclass). Imports no
rclpy: the parameters-file loader checks a file's node-only keys against these same declarations."""
from __future__ import annotations

from dataclasses import dataclass

from .config import param
from .joins import STEPPING


@dataclass(frozen=True)
class NodeParams:
    seed: int = param(0, "the run's seed; this node's random stream is derived from it", lo=0, hi=2 ** 32 - 1,
                      read_only=True)
    stepping: str = param("lockstep", "lockstep: one message per input and step, in order; realtime: latest "
                          "values", choices=STEPPING, read_only=True)
    motors: tuple[str, ...] = param((), "the robot's motor names, in order (a run sets them from the simulated "
                                    "body): they size the per-motor topics", read_only=True)
