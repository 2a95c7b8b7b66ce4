"""The control step, declared once: which node reads which topics at which step offsets and publishes what. The
nodes' joins, readiness (what a lock-step start cannot do without), the recorder's periodic topics, the
benchmark's floor graph (scripts/floor_graph.py) and the README's topic table (tested) follow from it. Imports no
rclpy.

A node of the step joins one message of each topic it reads per step k: at offset 0 that of step k, at -1 that of
step k-1 (its initial value at k = 0), and acts on the set; what it publishes belongs to step k, or, for the
simulator, starts step k + 1 (its command of step k moves the robot into the next step's readings). The
framework's nodes run only in the paradigms that use it; in paradigm m H2's output is the motor commands
(``h2_output`` of hk_common.paradigms), not b. The framework's learning hold (hk_prepost.hold) adds a topic of its
own, ``learn``: in a run with a hold (``hold``: PrePostConfig.learning_hold > 0) the pre-processing says on it, each
step, whether H1 learns from that step's sensors, and H1 joins it; in the paper's framework it does not exist.
"""
from __future__ import annotations

from dataclasses import dataclass

from hk_common.paradigms import PARADIGMS


@dataclass(frozen=True)
class Role:
    """A node's part in the step: its ``reads`` as (topic, step offset) in the order its join takes them, its
    ``publishes`` as (topic, every so many steps; 0: a node parameter says how often)."""
    reads: tuple[tuple[str, int], ...]
    publishes: tuple[tuple[str, int], ...]
    framework: bool = False             # only in the framework's paradigms


STEP = {
    # The simulator (or the robot bridge in its place, which steps on its own clock): the command of step k
    # moves the robot; x^R, the pose and the referee's task of step k + 1 follow.
    "hk_sim": Role(reads=(("motor_commands", 0),), publishes=(("wheel_velocities", 1), ("pose", 1), ("task", 1))),
    # H2 (the task first: the simulator publishes it last of a step, so in real time it triggers the answer).
    "hk_h2": Role(reads=(("task", 0), ("pose", 0), ("wheel_velocities", 0)), publishes=(("b", 1), ("h2_status", 1))),
    # The framework: x^C_k = x^R_k / b_{k-1}; y^C_k = H1(x^C_k); y^R_k = b_k y^C_k.
    # With a learning hold, the pre-processing also says whether H1 learns at step k (H1 knows nothing of b).
    "hk_pre": Role(reads=(("wheel_velocities", 0), ("b", -1)), publishes=(("sensors_c", 1), ("learn", 1)),
                   framework=True),
    "hk_h1": Role(reads=(("sensors_c", 0), ("learn", 0)), publishes=(("motors_c", 1), ("h1_state", 0)),
                  framework=True),
    "hk_post": Role(reads=(("motors_c", 0), ("b", 0)), publishes=(("motor_commands", 1),), framework=True),
}
OPTIONAL = {"task"}        # read, but a lock-step start can do without it: an H2 may ignore the task
HOLD_TOPICS = {"learn"}    # only in a run with a learning hold


def _in_run(entries, hold: bool) -> list:
    return [(topic, n) for topic, n in entries if hold or topic not in HOLD_TOPICS]


def inputs(node: str, hold: bool = False) -> list[tuple[str, int]]:
    """``node``'s reads as (topic, step offset), in its join's order (``hold``: in a run with a learning hold)."""
    return _in_run(STEP[node].reads, hold)


def offsets(node: str, hold: bool = False) -> list[int]:
    return [offset for _, offset in inputs(node, hold)]


def reads(node: str, hold: bool = False) -> list[str]:
    return [topic for topic, _ in inputs(node, hold)]


def publishes(node: str, hold: bool = False) -> list[tuple[str, int]]:
    """``node``'s (topic, every so many steps), as Role.publishes, in a run with a learning hold or without."""
    return _in_run(STEP[node].publishes, hold)


def nodes(paradigm: str) -> list[str]:
    """The nodes of the step in a paradigm."""
    return [n for n, role in STEP.items() if PARADIGMS[paradigm].framework or not role.framework]


def publisher(topic: str, paradigm: str = "p", hold: bool = False) -> str | None:
    """The node that publishes ``topic`` in a paradigm (paradigm m: H2 the motor commands, and no b)."""
    output = PARADIGMS[paradigm].h2_output
    for n in nodes(paradigm):
        published = [t for t, _ in publishes(n, hold)]
        if n == "hk_h2":
            published = [output if t == "b" else t for t in published]
        if topic in published:
            return n
    return None


def readers(topic: str, paradigm: str = "p", hold: bool = False) -> list[str]:
    return [n for n in nodes(paradigm) if topic in reads(n, hold)]


def needed(paradigm: str, hold: bool = False) -> tuple[str, ...]:
    """The topics a lock-step step of the paradigm cannot do without: every one a node reads, but OPTIONAL."""
    return tuple(dict.fromkeys(t for n in nodes(paradigm) for t in reads(n, hold) if t not in OPTIONAL))


def periodic() -> set[str]:
    """The topics that do not carry a message every step."""
    return {t for role in STEP.values() for t, every in role.publishes if every != 1}
