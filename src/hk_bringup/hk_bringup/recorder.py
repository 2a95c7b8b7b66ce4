"""The recorder of a graph run: every topic into the bag (the contract's, the standard views', /clock and the
graph's parameter changes), the decoded messages of the trajectory's topics to a callback, and at the end the
run's 3D scene (hk_view.scene) from the recorded poses, stamped like them, into a file of its own beside the bag
(Foxglove's protobuf schemas: a rosbag2 bag holds one serialization format, cdr). In the
multi-process graph it runs in the supervisor's process and takes everything over DDS; in the composed graph it
runs inside the container (hk_bringup.container), takes every message in-process (hk_common.intra) and reports its
progress on /diagnostics, so that no topic has to go out over DDS for it."""
from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from hk_common.cdr import CdrError, decode_stamp
from hk_common.dataflow import periodic
from hk_common.topics import (
    LATCHED_TOPICS,
    POSE,
    STAMP_OFFSET,
    STAMPED_EVERY_STEP,
    STANDARD_TOPICS,
    TASK,
    BadMessage,
    reader,
)
from hk_view.scene import SCHEMAS as SCENE_SCHEMAS
from hk_view.scene import SceneBuilder, schema_of

from .readiness import pairs

TRACE_TOPICS = ("pose", "wheel_velocities", "task", "motor_commands", "b")   # what the trajectory needs
POSE_XY_YAW = slice(POSE.index("x"), POSE.index("yaw") + 1)
ACTIVE_GOAL = TASK.index("active_goal")
CLOCK = "/clock"        # recorded beside the graph's topics; its key in last_step and the readiness view
PARAMETER_EVENTS = "/parameter_events"      # rclpy's record of every parameter change, recorded for the graph's
PARAMETER_EVENT = "rcl_interfaces/msg/ParameterEvent"      # nodes
SCENE_FILE = "scene.mcap"     # the 3D scene, beside bag/ in the run directory


class Recorder:
    """Subscribes ``node`` to every topic of the graph, writes each message to the bag and hands the decoded ones
    of the trajectory's topics to ``on_message``, and every message as it came to ``tap`` (the live viewer, which
    so needs no subscriptions of its own). Deep reliable queues: in lock-step nothing is lost (a depth-1 recorder
    loses messages under load)."""

    def __init__(self, node, bag_dir: Path, topics: dict[str, tuple[str, ...]],
                 on_message: Callable[[str, list[float]], None], control_dt: float,
                 scene: SceneBuilder | None = None, tap: Callable[[str, bytes], None] | None = None,
                 parameter_events: bool = True):
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import Float64MultiArray

        from hk_common.intra import raw_subscription
        from hk_common.node import LOCKSTEP_QOS

        from .bag import BagWriter
        self.node = node
        namespace = node.get_namespace()
        self.malformed = 0
        self.error: OSError | None = None
        self.last_step: dict[str, int] = {}
        types = {f"{namespace}/{t}": "std_msgs/msg/Float64MultiArray" for t in topics}
        types.update({f"{namespace}/{t}": msg_type for t, msg_type in STANDARD_TOPICS.items()})
        types[CLOCK] = "rosgraph_msgs/msg/Clock"
        if parameter_events:
            types[PARAMETER_EVENTS] = PARAMETER_EVENT
        self.scene, self.tap = scene, tap
        self.scene_path = Path(bag_dir).parent / SCENE_FILE
        self.poses: dict[int, tuple[int, float, float, float]] = {}     # step -> (log time, x, y, yaw)
        self.active: dict[int, int] = {}                                # step -> the active goal
        self.bag = BagWriter(bag_dir, types)
        self.subs = []
        self.topic_index = {name: i for i, name in enumerate(topics)}
        self.published: set[str] = set()            # the topics that had publishers when the run started
        for name, layout in topics.items():
            full = f"{namespace}/{name}"

            def callback(raw, topic=name, full=full, read=reader(name, layout)):
                log_ns = time.time_ns()
                self.record(full, raw, log_ns)          # the bag keeps everything that was on the wire
                if self.tap is not None:
                    self.tap(full, raw)
                message = decoded(read, raw)
                if message is None:
                    self.malformed += 1
                    return
                self.last_step[topic] = max(message[0], self.last_step.get(topic, -1))
                if topic == "pose":
                    self.poses.setdefault(message[0], (log_ns, *message[POSE_XY_YAW]))
                elif topic == "task":
                    self.active.setdefault(message[0], int(message[ACTIVE_GOAL]))
                if topic in TRACE_TOPICS:
                    on_message(topic, message)
            self.subs.append(raw_subscription(node, Float64MultiArray, full, callback, LOCKSTEP_QOS))
        self.subscribe_views(namespace, control_dt)
        self.topic_index[CLOCK] = len(self.subs)
        self.subs.append(raw_subscription(node, Clock, CLOCK, self.on_clock, LOCKSTEP_QOS))
        self.namespace = namespace
        self.parameter_changes: list[dict] = []
        if parameter_events:
            from rcl_interfaces.msg import ParameterEvent
            from rclpy.qos import qos_profile_parameter_events
            self.topic_index[PARAMETER_EVENTS] = len(self.subs)
            self.subs.append(node.create_subscription(ParameterEvent, PARAMETER_EVENTS, self.on_parameter_event,
                                                      qos_profile_parameter_events, raw=True))

    def record(self, topic: str, raw: bytes, log_ns: int | None = None) -> None:
        """Into the bag; a write that fails (a full disk) is kept in ``error`` for the run's loop to end the run
        with, instead of raising inside a callback (where the executor would log it as a crash), and nothing
        more is written."""
        if self.error is not None:
            return
        try:
            self.bag.write(topic, raw, log_ns)
        except OSError as err:
            self.error = err

    def subscribe_views(self, namespace: str, control_dt: float) -> None:
        """The standard views (hk_sim.views) with the QoS they are sent with; a stamped one's step is its stamp
        over the control step."""
        from hk_common.intra import raw_subscription
        from hk_common.msg_definitions import message_class
        from hk_common.node import LATCHED_QOS, VIEW_QOS
        dt_ns = control_dt * 1e9
        for name, msg_type in STANDARD_TOPICS.items():
            full = f"{namespace}/{name}"

            def callback(raw, topic=name, full=full):
                self.record(full, raw)
                if self.tap is not None:
                    self.tap(full, raw)
                if topic in STAMPED_EVERY_STEP:
                    step = view_step(topic, raw, dt_ns)
                    if step is None:
                        self.malformed += 1
                    else:
                        self.last_step[topic] = max(step, self.last_step.get(topic, -1))
            self.topic_index[name] = len(self.subs)
            qos = LATCHED_QOS if name in LATCHED_TOPICS else VIEW_QOS
            self.subs.append(raw_subscription(self.node, message_class(msg_type), full, callback, qos))

    def on_clock(self, raw: bytes) -> None:
        self.record(CLOCK, raw)
        if self.tap is not None:
            self.tap(CLOCK, raw)
        self.last_step[CLOCK] = count_clock(self.last_step)

    def on_parameter_event(self, raw: bytes) -> None:
        """A change of a parameter of one of the graph's nodes goes into the bag; others' (and the declarations
        at a node's start) do not."""
        changes = parameter_changes(raw, self.namespace)
        if changes:
            self.record(PARAMETER_EVENTS, raw)
            at = self.last_step.get("pose", -1) + 1          # (rclpy stamps the event with wall-clock time)
            self.parameter_changes += [{**c, "step": at} for c in changes]

    def matched_publishers(self, topic: str) -> int:
        """How many publishers of ``topic`` (relative name, or CLOCK) this recorder's subscription has matched."""
        return self.subs[self.topic_index[topic]].get_publisher_count()

    def close(self) -> None:
        if self.scene is not None and not self.bag.closed:
            self.write_scene()
        self.bag.close()

    def write_scene(self) -> None:
        """The scene of every recorded step, stamped with that step's pose, into SCENE_FILE: the bag and it
        opened together in Foxglove show the view the live viewer showed. (Written at the end, so it costs the
        run's steps nothing.)"""
        from .bag import SceneWriter
        namespace = self.node.get_namespace()
        with SceneWriter(self.scene_path, {f"{namespace}/{name}": schema_of(name) for name in SCENE_SCHEMAS}) as out:
            for step in sorted(self.poses):
                log_ns, x, y, yaw = self.poses[step]
                if step in self.active:
                    self.scene.set_active(self.active[step])
                self.scene.add(step, x, y, yaw)
                for name, data in self.scene.flush(log_ns):
                    out.write(f"{namespace}/{name}", data, log_ns)


def decoded(read: Callable[[bytes], tuple[int, list[float]]], raw: bytes) -> list[float] | None:
    """[step, *values] of a well-formed message that ``read`` (hk_common.topics.reader of its topic) reads, None
    for a malformed one."""
    try:
        step, values = read(raw)
    except (BadMessage, CdrError):
        return None
    return [step, *values]


def parameter_changes(raw: bytes, namespace: str) -> list[dict]:
    """The changes of one ParameterEvent (CDR) of a node in ``namespace``: node, parameter and value; [] for
    another node's event or one that changes nothing (the declarations at a node's start)."""
    from rcl_interfaces.msg import ParameterEvent
    from rclpy.parameter import parameter_value_to_python
    from rclpy.serialization import deserialize_message
    event = deserialize_message(raw, ParameterEvent)
    if not event.node.startswith(f"{namespace.rstrip('/')}/"):
        return []
    def plain(value):                   # (arrays come as array.array)
        return value if isinstance(value, (str, bool, int, float)) else list(value)
    return [{"node": event.node, "parameter": p.name, "value": plain(parameter_value_to_python(p.value))}
            for p in event.changed_parameters]


def view_step(topic: str, raw: bytes, dt_ns: float) -> int | None:
    """The control step of a message of a stamped standard view (CDR bytes), from its header's stamp over the
    control step (``dt_ns``); None if it holds no stamp."""
    try:
        return round(decode_stamp(raw, STAMP_OFFSET[topic]) / dt_ns)
    except CdrError:
        return None


def count_clock(last_steps: dict[str, int]) -> int:
    """The step of one more /clock message. A clock carries a time, not a step; in lock-step the simulator sends
    one per step from step 0 (reliable, in order), so the count is the step. It matters because the last clock
    may arrive after the last step's other topics: the run is recorded through a step only with its clock."""
    return last_steps.get(CLOCK, -1) + 1


PERIODIC = periodic() | set(LATCHED_TOPICS)    # topics with a message every few steps or on a change, not each step


def recorded_through(last_steps: dict[str, int], published: set[str]) -> int:
    """The last step recorded on every topic of ``published`` that has a message every step (not the PERIODIC
    ones). In lock-step each topic comes in step order."""
    return min((last_steps.get(t, -1) for t in published - PERIODIC), default=-1)


def parse_report(report: dict[str, str]) -> tuple[dict[str, int], dict[str, int], list[float]]:
    """A container recorder's /diagnostics values as (last_steps, matched, task)."""
    task = [float(v) for v in report.get("task", "").split(",") if v]
    return pairs(report.get("last_steps", "")), pairs(report.get("matched", "")), task
