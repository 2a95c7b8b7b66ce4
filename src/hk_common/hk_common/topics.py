"""The graph's topics and their layouts, and the check every received message passes. Imports no rclpy.

Every topic is a std_msgs/Float64MultiArray whose first entry is the control step k it belongs to; the names of
the entries are in ``layout.dim[0].label`` (comma separated), so tools and foreign nodes can read them. The
per-motor layouts follow the robot's motor names (``motors``, which the simulator's body defines and every node
gets as a parameter): a robot with other motors needs no change here.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import lru_cache

from .cdr import decode_as

# Topic names, relative: they live in the graph's namespace (/hk by default) and can be remapped with -r.
TOPIC_NAMES = ("wheel_velocities", "pose", "task", "sensors_c", "motors_c", "motor_commands", "b", "h2_status",
               "h1_state", "learn")

# Beside the contract, the simulator publishes the simulation in ROS's standard types (hk_sim.views): topic ->
# type. Not part of the lock-step loop (keep-last; nothing waits for them); the recorder records them.
JOINT_STATES, ODOM, MARKERS, ROBOT_DESCRIPTION = "joint_states", "odom", "markers", "robot_description"
STANDARD_TOPICS = {JOINT_STATES: "sensor_msgs/msg/JointState", ODOM: "nav_msgs/msg/Odometry",
                   MARKERS: "visualization_msgs/msg/MarkerArray", ROBOT_DESCRIPTION: "std_msgs/msg/String"}
STAMPED_EVERY_STEP = (JOINT_STATES, ODOM)      # one message a step, stamped with its simulated time
# Sent when they change (the markers, stamped: at the start and when the active goal or the task changes; the
# description once), latched: the newest kept for every late joiner (hk_common.node.LATCHED_QOS).
LATCHED_TOPICS = (MARKERS, ROBOT_DESCRIPTION)
STAMP_OFFSET = {JOINT_STATES: 4, ODOM: 4, MARKERS: 8}   # where in the CDR bytes the stamp lies (hk_common.cdr)

# The layouts that do not depend on the robot.
POSE = ("step", "time", "x", "y", "yaw", "vx", "vy", "yaw_rate", "contact", "defect")
TASK = ("step", "active_goal", "reached_normal", "reached_defect", "reached_other", "distance")
H2_STATUS = ("step", "state", "action", "reward", "phase", "learning_rate", "exploration")


def h1_state_layout(internals: Sequence[str]) -> tuple[str, ...]:
    """h1_state's entries: the step, then what H1's controller shows of itself (its ``internal_names``)."""
    return ("step", *internals)


def topic_table(motors: Sequence[str], h1_internals: Sequence[str] | None = None,
                hold: bool = False) -> dict[str, tuple[str, ...]]:
    """Each topic's entries for a robot with these motors, in order (one sensor per motor), and an H1 that shows
    ``h1_internals`` (by default the homeokinetic controller's: E and the diagonals of C and A); with ``hold``,
    the topic of the framework's learning hold as well (only a run with one has it: hk_common.dataflow)."""
    m = tuple(motors)
    if h1_internals is None:
        h1_internals = ("E",) + tuple(f"C_{w}" for w in m) + tuple(f"A_{w}" for w in m)
    table = {
        "wheel_velocities": ("step",) + m,                              # x^R, sim -> pre, h2
        "pose": POSE,                                                   # sim -> h2
        "task": TASK,      # the goal task's referee (in the simulator's node), sim -> h2: the goal, what is reached
        "sensors_c": ("step",) + m,                                     # x^C, pre -> h1
        "motors_c": ("step",) + m,                                      # y^C, h1 -> post
        "motor_commands": ("step",) + m,                                # y^R, post (or h2 in paradigm m) -> sim
        "b": ("step",) + tuple(f"b_{w}" for w in m),                    # b, h2 -> pre, post
        "h2_status": H2_STATUS,
        "h1_state": h1_state_layout(h1_internals),
    }
    if hold:
        table["learn"] = ("step", "learn")     # pre -> h1: 1 H1 learns from step k's sensors, 0 it does not
    return table


def sides(motors: Sequence[str]) -> tuple[list[int], list[int]]:
    """The indices of the left and of the right motors: a motor's name ends in l or r for its side."""
    return ([i for i, w in enumerate(motors) if w.endswith("l")],
            [i for i, w in enumerate(motors) if w.endswith("r")])


def label(layout: Sequence[str]) -> str:
    return ",".join(layout)


class BadMessage(ValueError):
    """A message that does not fit its topic's layout."""


@lru_cache(maxsize=None)
def reader(topic: str, layout: tuple[str, ...]) -> Callable[[bytes], tuple[int, list[float]]]:
    """The function that reads a message of ``topic`` from its CDR bytes: (step, values); CdrError for bytes that
    are no Float64MultiArray, BadMessage for one that does not fit the layout (``check``)."""
    text, size = label(layout), len(layout)
    return lambda raw: check(topic, layout, decode_as(raw, text, size))


def check(topic: str, layout: Sequence[str], data) -> tuple[int, list[float]]:
    """(step, values) of a message's data on ``topic``; BadMessage if its length, step or values are wrong."""
    n = len(layout)
    if len(data) != n:
        raise BadMessage(f"{topic}: expected {n} entries ({label(layout)}), got {len(data)}")
    step, values = data[0], list(data[1:])
    # Every message of every node passes here: one sum decides for the well-formed ones (a NaN or an infinity
    # carries through it; under 1e12 it bounds each entry), the entry-by-entry checks only name what is wrong.
    if 0 <= step <= 2 ** 53 and step == int(step) and sum(map(abs, values)) <= 1e12:
        return int(step), values
    if not all(math.isfinite(v) for v in data):
        raise BadMessage(f"{topic}: non-finite entries {list(data)}")
    if step < 0 or step != int(step) or step > 2 ** 53:
        raise BadMessage(f"{topic}: step {step} is not a non-negative integer")
    if any(abs(v) > 1e12 for v in values):
        raise BadMessage(f"{topic}: implausibly large entries {values}")
    return int(step), values
