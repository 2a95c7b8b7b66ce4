"""The graph's topics and their layouts, and the check every received message passes. Imports no rclpy.

Every topic is a std_msgs/Float64MultiArray whose first entry is the control step k it belongs to; the names of
the entries are in ``layout.dim[0].label`` (comma separated), so tools and foreign nodes can read them.
"""
from __future__ import annotations

import math

# Topic names, relative: they live in the graph's namespace (/hk by default) and can be remapped with -r.
# The robot's motors, one wheel each (front left, front right, rear left, rear right): every per-motor layout, the
# sizes of H1, of b and of H2's actions derive from this one tuple.
WHEELS = ("fl", "fr", "rl", "rr")
LEFT_WHEELS = [i for i, w in enumerate(WHEELS) if w.endswith("l")]      # the wheels on each side, for steering
RIGHT_WHEELS = [i for i, w in enumerate(WHEELS) if w.endswith("r")]
TOPICS = {
    "wheel_velocities": ("step",) + WHEELS,                        # x^R, sim -> pre, h2
    "pose": ("step", "time", "x", "y", "yaw", "vx", "vy", "yaw_rate", "contact", "defect"),  # sim -> h2
    # the referee of the goal task (in the simulator's node), sim -> h2: the goal to steer to, and what is reached
    "task": ("step", "active_goal", "reached_normal", "reached_defect", "reached_other", "distance"),
    "sensors_c": ("step",) + WHEELS,                               # x^C, pre -> h1
    "motors_c": ("step",) + WHEELS,                                # y^C, h1 -> post
    "motor_commands": ("step",) + WHEELS,                          # y^R, post (or h2 in paradigm m) -> sim
    "b": ("step",) + tuple(f"b_{w}" for w in WHEELS),              # b, h2 -> pre, post
    "h2_status": ("step", "state", "action", "reward", "phase", "learning_rate", "exploration"),
    "h1_state": ("step", "E") + tuple(f"C_{w}" for w in WHEELS) + tuple(f"A_{w}" for w in WHEELS),
}


def label(topic: str) -> str:
    return ",".join(TOPICS[topic])


class BadMessage(ValueError):
    """A message that does not fit its topic's layout."""


def check(topic: str, data) -> tuple[int, list[float]]:
    """(step, values) of a message's data; BadMessage if its length, step or values are wrong."""
    n = len(TOPICS[topic])
    if len(data) != n:
        raise BadMessage(f"{topic}: expected {n} entries ({label(topic)}), got {len(data)}")
    if not all(math.isfinite(v) for v in data):
        raise BadMessage(f"{topic}: non-finite entries {list(data)}")
    step = data[0]
    if step < 0 or step != int(step) or step > 2 ** 53:
        raise BadMessage(f"{topic}: step {step} is not a non-negative integer")
    values = list(data[1:])
    if any(abs(v) > 1e12 for v in values):
        raise BadMessage(f"{topic}: implausibly large entries {values}")
    return int(step), values
