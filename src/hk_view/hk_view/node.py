"""The live viewer: a Foxglove WebSocket server (foxglove-sdk) on the running graph. Open Foxglove, connect to
``ws://localhost:8765`` and import docs/foxglove_layout.json once.

Every topic of the graph (the topic table, /clock and /diagnostics) is a channel carrying the ROS message's CDR
bytes as they are on the wire (schema ros2msg), stamped with the simulated time of its step; ``scene``, ``trace``
and ``tf`` carry the 3D scene in Foxglove's schemas (hk_view.scene). The server announces simulated time (capability
``time``), so Foxglove's clock and plots run in simulated seconds.

Off the step's path, as a display is: ``rate`` times a wall-clock second the viewer sends the newest message of
every topic and updates the scene, so its work does not grow with the graph's pace; a run slower than ``rate`` steps
a second is seen step by step, of a faster one the newest step at each update. Started by run_graph.py it is
``fed``: it runs beside the run's recorder (in the supervisor, or in the container), which hands it every message it
records, so it adds no subscriber to the graph. Started on its own (``.venv/bin/python -m hk_view.node``, for any
graph that keeps the topic contract) it subscribes to a topic while a client subscribes to its channel (to pose and
task always: the scene is made of them), best effort and keeping only the newest message (so a publisher never waits
for it: in lock-step a reliable reader that fell behind would hold the whole graph), on a node of its own,
``<name>_reader``, that no executor spins: each update takes what is new. A client that sends what the protocol does
not know gets an error status from the server; one that breaks the WebSocket framing is dropped. Neither reaches the
graph."""
from __future__ import annotations

import logging
import threading
from dataclasses import dataclass

import foxglove
from diagnostic_msgs.msg import DiagnosticArray
from foxglove import Channel, Schema
from foxglove.websocket import Capability
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from hk_common import cdr
from hk_common.config import param
from hk_common.intra import destroy_raw_subscription, raw_subscription
from hk_common.msg_definitions import definition, message_class
from hk_common.node import LATCHED_QOS, HkNode
from hk_common.node_params import NodeParams
from hk_common.spin import spin_node
from hk_common.topics import (
    LATCHED_TOPICS,
    POSE,
    ROBOT_DESCRIPTION,
    STAMP_OFFSET,
    STANDARD_TOPICS,
    TASK,
    BadMessage,
    reader,
    topic_table,
)
from hk_sim.config import SimConfig, all_sim_keys

from .scene import SCHEMAS, SceneBuilder, schema_of
from .serving import RefusedClients

CLOCK_TOPIC, DIAGNOSTICS_TOPIC = "/clock", "/diagnostics"
FLOAT_ARRAY, CLOCK_TYPE = "std_msgs/msg/Float64MultiArray", "rosgraph_msgs/msg/Clock"
DIAGNOSTICS_TYPE = "diagnostic_msgs/msg/DiagnosticArray"
ALWAYS = ("pose", "task")           # the scene is made from these
VIEW_QOS = QoSProfile(reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST, depth=1)
X, Y, YAW = (POSE.index(k) for k in ("x", "y", "yaw"))
ACTIVE_GOAL = TASK.index("active_goal")


@dataclass(frozen=True)
class ViewerParams(NodeParams):
    port: int = param(8765, "TCP port of the Foxglove WebSocket server", lo=1, hi=65535, read_only=True)
    learn_topic: bool = param(False, "offer the framework's learning-hold topic learn too (a run sets it where it "
                              "has a hold)", read_only=True)
    host: str = param("127.0.0.1", "address the server binds to (0.0.0.0: every interface)", read_only=True)
    rate: float = param(30.0, "updates a wall-clock second: each sends the newest message of every topic and the "
                        "scene", lo=0.0, hi=1000.0, lo_open=True)


class Listener:
    """Counts the clients' subscriptions per channel, on the server's threads; the node looks at each update."""

    def __init__(self):
        self.lock = threading.Lock()
        self.counts: dict[str, int] = {}
        self.new: set[str] = set()          # channels subscribed to since the node last looked
        self.changed = False

    def on_subscribe(self, client, channel) -> None:
        with self.lock:
            self.counts[channel.topic] = self.counts.get(channel.topic, 0) + 1
            self.new.add(channel.topic)
            self.changed = True

    def on_unsubscribe(self, client, channel) -> None:
        with self.lock:
            self.counts[channel.topic] = max(0, self.counts.get(channel.topic, 0) - 1)
            self.changed = True

    def take(self) -> tuple[set[str], set[str]]:
        """(channels with subscribers, channels newly subscribed to)."""
        with self.lock:
            wanted, new, self.new = {t for t, n in self.counts.items() if n}, self.new, set()
            self.changed = False
        return wanted, new


class ViewerNode(HkNode):
    """The viewer; ``fed``: it subscribes to nothing, a recorder in its process hands it the messages (``feed``)."""

    def __init__(self, fed: bool = False, **kwargs):
        super().__init__("hk_viewer", SimConfig, ViewerParams, task=True, fixed=sorted(all_sim_keys()),
                         **kwargs)
        ns = self.get_namespace().rstrip("/")
        self.dt_ns = round(self.config.control_dt * 1e9)
        self.scene = SceneBuilder(self.config, self.task)
        self.types = {f"{ns}/{t}": FLOAT_ARRAY for t in topic_table(self.params.motors, hold=self.params.learn_topic)}
        self.types.update({f"{ns}/{t}": msg_type for t, msg_type in STANDARD_TOPICS.items()})
        self.types[CLOCK_TOPIC] = CLOCK_TYPE
        ros_schema = {name: Schema(name=name, encoding="ros2msg", data=definition(name).encode())
                      for name in {*self.types.values(), DIAGNOSTICS_TYPE}}
        self.channels = {topic: Channel(topic, message_encoding="cdr", schema=ros_schema[msg_type])
                         for topic, msg_type in self.types.items()}
        self.description_topic = f"{ns}/{ROBOT_DESCRIPTION}"
        self.latched_topics = {f"{ns}/{t}" for t in LATCHED_TOPICS}
        self.latched: dict[str, bytes] = {}          # the newest URDF and markers, sent again to each new client
        # The nodes' /diagnostics, a message a second each: every one is sent on, from a subscription of its own.
        self.diagnostics = Channel(DIAGNOSTICS_TOPIC, message_encoding="cdr", schema=ros_schema[DIAGNOSTICS_TYPE])
        self.create_subscription(DiagnosticArray, DIAGNOSTICS_TOPIC,
                                 lambda raw: self.diagnostics.log(raw, log_time=self.latest_ns), 50, raw=True)
        self.scene_channels = {}
        for name in SCHEMAS:
            schema_name, encoding, data = schema_of(name)
            self.scene_channels[name] = Channel(f"{ns}/{name}", message_encoding=encoding,
                                                schema=Schema(name=schema_name, encoding=encoding, data=data))
        self.newest: dict[str, bytes] = {}          # topic -> its newest message not yet sent on
        self.latest_ns = 0
        self.reader = None if fed else Node(f"{self.get_name()}_reader", namespace=self.get_namespace(),
                                            context=self.context, use_global_arguments=False,
                                            start_parameter_services=False, enable_rosout=False)
        self.subs = {}
        self.listener = Listener()
        self.sync_subscriptions()
        host, port = self.params.host, self.params.port
        sdk_log = logging.getLogger("foxglove")        # the SDK's own log, a refused client said plainly
        sdk_log.handlers[:] = [RefusedClients(self.say_sdk)]
        sdk_log.propagate = False
        foxglove.set_log_level("INFO")
        try:
            self.server = foxglove.start_server(name="homeokinesis-ros", host=host, port=port,
                                                capabilities=[Capability.Time], server_listener=self.listener)
        except RuntimeError as err:
            raise SystemExit(f"{self.get_fully_qualified_name()}: cannot serve on {host}:{port}: {err}") from None
        served = [*self.channels, DIAGNOSTICS_TOPIC] + [c.topic() for c in self.scene_channels.values()]
        self.get_logger().info(f"Foxglove WebSocket server on ws://{host}:{self.server.port}; channels: "
                               f"{', '.join(served)}")
        self.timer = None
        self.on_params(self.params, {})

    def say_sdk(self, level: int, text: str) -> None:
        # (rclpy refuses two severities from one line of code: one call each)
        if level >= logging.WARNING:
            self.get_logger().warning(text)
        else:
            self.get_logger().info(text)

    def sync_subscriptions(self) -> None:
        """Subscribe to the topics whose channels a client subscribes to, and to pose and task always (the scene
        is made from them, and a client that joins late gets the whole trace of the last minute)."""
        wanted, new = self.listener.take()
        ns = self.get_namespace().rstrip("/")
        needed = {f"{ns}/{t}" for t in ALWAYS} | (wanted & set(self.channels)) if self.reader else set()
        for topic in set(self.subs) - needed:
            destroy_raw_subscription(self.reader, self.subs.pop(topic))
        for topic in needed - set(self.subs):
            self.subs[topic] = raw_subscription(self.reader, message_class(self.types[topic]),
                                                self.resolve_topic_name(topic),
                                                lambda raw, topic=topic: self.newest.__setitem__(topic, raw),
                                                LATCHED_QOS if topic in self.latched_topics else VIEW_QOS)
        if new & {c.topic() for c in self.scene_channels.values()}:
            self.scene.refresh()            # a client that has just come needs the world and the whole trace
        for topic in new & set(self.latched):
            self.newest.setdefault(topic, self.latched[topic])

    def reads(self) -> list[str]:
        return sorted(sub.topic_name for sub in self.subs.values()) if self.reader else ["what the recorder records"]

    def feed(self, topic: str, raw: bytes) -> None:
        """A message of ``topic`` (fully qualified) as a recorder in this process took it."""
        if topic in self.channels:
            self.newest[topic] = raw

    def update(self) -> None:
        """Send what is new of every topic, then the scene."""
        if self.listener.changed:
            self.sync_subscriptions()
        for sub in self.subs.values():
            with sub.handle:
                taken = sub.handle.take_message(sub.msg_type, True)     # the newest (depth 1), or None
            if taken is not None:
                sub.callback(taken[0])          # (in a container: unless it is the DDS copy of an in-process one)
        newest, self.newest = self.newest, {}
        for topic, raw in newest.items():
            if topic in self.subs or self.reader is None:       # (not one unsubscribed since)
                self.forward(topic, raw)
        stamp_ns = self.latest_ns if self.scene.step is None else self.scene.step * self.dt_ns   # the pose's time
        for name, data in self.scene.flush(stamp_ns):
            self.scene_channels[name].log(data, log_time=stamp_ns)
        self.server.broadcast_time(self.latest_ns)

    def forward(self, topic: str, raw: bytes) -> None:
        """One message to its channel, stamped with its step's time (a malformed one as it is, with the newest
        time seen, and counted); the pose and the task to the scene."""
        name = topic.rsplit("/", 1)[-1]
        try:
            if topic == CLOCK_TOPIC:
                stamp_ns, name = cdr.decode_clock(raw), None
            elif topic == self.description_topic:
                stamp_ns = self.latest_ns
            elif name in STAMP_OFFSET:
                stamp_ns = cdr.decode_stamp(raw, STAMP_OFFSET[name])
            else:
                name = topic.rsplit("/", 1)[-1]
                step, values = reader(name, self.topics[name])(raw)
                stamp_ns = step * self.dt_ns
        except (BadMessage, cdr.CdrError) as err:
            self.rejected += 1
            self.last_rejection = f"{topic}: {err}"
            self.channels[topic].log(raw, log_time=self.latest_ns)
            return
        self.latest_ns = max(self.latest_ns, stamp_ns)
        self.channels[topic].log(raw, log_time=stamp_ns)
        if topic in self.latched_topics:
            self.latched[topic] = raw
        if name == "pose":
            self.scene.add(step, values[X - 1], values[Y - 1], values[YAW - 1])
        elif name == "task":
            self.scene.set_active(int(values[ACTIVE_GOAL - 1]))

    def on_params(self, new_params, changes) -> None:
        if self.timer is not None:
            self.destroy_timer(self.timer)
        self.timer = self.create_timer(1.0 / new_params.rate, self.update,
                                       clock=RosClock(clock_type=ClockType.STEADY_TIME))

    def on_task(self, new_task, changes) -> None:
        self.scene.configure(new_task)

    def close(self) -> None:
        self.server.stop()
        if self.reader is not None:
            self.reader.destroy_node()


NODE = ViewerNode


def main() -> int:
    return spin_node(ViewerNode)


if __name__ == "__main__":
    raise SystemExit(main())
