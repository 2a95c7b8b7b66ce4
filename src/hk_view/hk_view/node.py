"""The live viewer: a Foxglove WebSocket server (foxglove-sdk) on the running graph. Open Foxglove, connect to
``ws://localhost:8765`` and import docs/foxglove_layout.json once.

Every topic of the graph (the topic table, and /clock) is a channel carrying the ROS message's CDR bytes as they
are on the wire (schema ros2msg), stamped with the simulated time of its step; ``scene``, ``trace`` and ``tf``
carry the 3D scene in Foxglove's schemas (hk_view.scene). The server announces simulated time (capability
``time``), so Foxglove's clock and plots run in simulated seconds.

Off the step's path: the subscriptions are best effort, so a publisher never waits for this node (in lock-step a
reliable reader that falls behind would hold the whole graph), and a topic is subscribed only while a client
subscribes to its channel (pose and task always: the scene needs them, and a client that joins late gets the
whole trace of the last minute). A client that sends what the protocol does not know gets an error status from
the server; one that breaks the WebSocket framing is dropped. Neither reaches the graph.
"""
from __future__ import annotations

import threading
from dataclasses import dataclass

import foxglove
from foxglove import Channel, Schema
from foxglove.websocket import Capability
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray

from hk_common import cdr
from hk_common.config import param, specs
from hk_common.node import HkNode
from hk_common.node_params import NodeParams
from hk_common.spin import spin_node
from hk_common.topics import POSE, TASK, BadMessage, check
from hk_sim.config import SimConfig

from .scene import SCHEMAS, SceneBuilder, schema_of

CLOCK_TOPIC = "/clock"
ALWAYS = ("pose", "task")           # the scene is made from these
# Best effort and shallow: never a reason for a publisher to wait; a viewer that falls behind skips messages.
VIEW_QOS = QoSProfile(reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST, depth=10)
X, Y, YAW = (POSE.index(k) for k in ("x", "y", "yaw"))
ACTIVE_GOAL = TASK.index("active_goal")


@dataclass(frozen=True)
class ViewerParams(NodeParams):
    port: int = param(8765, "TCP port of the Foxglove WebSocket server", lo=1, hi=65535, read_only=True)
    host: str = param("127.0.0.1", "address the server binds to (0.0.0.0: every interface)", read_only=True)
    scene_rate: float = param(30.0, "at most this many scene updates per wall-clock second", lo=0.0, hi=1000.0,
                              lo_open=True)


class Listener:
    """Counts the clients' subscriptions per topic (called on the server's threads); the node looks at each
    scene update (rclpy's events executor takes no guard conditions to be woken by)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.counts: dict[str, int] = {}
        self.new: set[str] = set()          # topics subscribed since the node last looked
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
        """(topics with subscribers, topics newly subscribed)."""
        with self.lock:
            wanted, new, self.new = {t for t, n in self.counts.items() if n}, self.new, set()
            self.changed = False
        return wanted, new


class ViewerNode(HkNode):
    def __init__(self, **kwargs):
        super().__init__("hk_viewer", SimConfig, ViewerParams, task=True, fixed=[s.name for s in specs(SimConfig)],
                         **kwargs)
        ns = self.get_namespace().rstrip("/")
        self.dt_ns = round(self.config.control_dt * 1e9)
        self.scene = SceneBuilder(self.config, self.task)
        ros_schema = {name: Schema(name=name, encoding="ros2msg", data=text.encode())
                      for name, text in cdr.MESSAGE_DEFINITIONS.items()}
        self.channels = {f"{ns}/{t}": Channel(f"{ns}/{t}", message_encoding="cdr",
                                              schema=ros_schema["std_msgs/msg/Float64MultiArray"])
                         for t in self.topics}
        self.channels[CLOCK_TOPIC] = Channel(CLOCK_TOPIC, message_encoding="cdr",
                                             schema=ros_schema["rosgraph_msgs/msg/Clock"])
        self.scene_channels = {}
        for name in SCHEMAS:
            schema_name, encoding, data = schema_of(name)
            self.scene_channels[name] = Channel(f"{ns}/{name}", message_encoding=encoding,
                                                schema=Schema(name=schema_name, encoding=encoding, data=data))
        self.latest_ns = 0
        self.subscriptions_by_topic = {}
        self.listener = Listener()
        host, port = self.params.host, self.params.port
        try:
            self.server = foxglove.start_server(name="homeokinesis-ros", host=host, port=port,
                                                capabilities=[Capability.Time], server_listener=self.listener)
        except RuntimeError as err:
            raise SystemExit(f"{self.get_fully_qualified_name()}: cannot serve on {host}:{port}: {err}") from None
        served = list(self.channels) + [c.topic() for c in self.scene_channels.values()]
        self.get_logger().info(f"Foxglove WebSocket server on ws://{host}:{self.server.port}; channels: "
                               f"{', '.join(served)}")
        self.sync_subscriptions()
        self.timer = None
        self.on_params(self.params, {})

    # -- subscriptions, as the clients ask ------------------------------------------------------------------------
    def sync_subscriptions(self) -> None:
        wanted, new = self.listener.take()
        ns = self.get_namespace().rstrip("/")
        needed = {f"{ns}/{t}" for t in ALWAYS} | (wanted & set(self.channels))
        for topic in set(self.subscriptions_by_topic) - needed:
            self.destroy_subscription(self.subscriptions_by_topic.pop(topic))
        for topic in needed - set(self.subscriptions_by_topic):
            msg_type = Clock if topic == CLOCK_TOPIC else Float64MultiArray
            self.subscriptions_by_topic[topic] = self.create_subscription(
                msg_type, topic, lambda raw, topic=topic: self.on_message(topic, raw), VIEW_QOS, raw=True)
        if new & {c.topic() for c in self.scene_channels.values()}:
            self.scene.refresh()            # a client that has just come needs the world and the whole trace

    def reads(self) -> list[str]:
        return sorted(self.subscriptions_by_topic)

    def on_message(self, topic: str, raw: bytes) -> None:
        if topic == CLOCK_TOPIC:
            if len(raw) >= 12:
                sec, nsec = int.from_bytes(raw[4:8], "little", signed=True), int.from_bytes(raw[8:12], "little")
                self.latest_ns = max(self.latest_ns, sec * 1_000_000_000 + nsec)
            self.channels[topic].log(raw, log_time=self.latest_ns)
            return
        name = topic.rsplit("/", 1)[-1]
        try:
            step, values = check(name, self.topics[name], cdr.decode(raw))
        except (BadMessage, cdr.CdrError) as err:
            self.rejected += 1                  # shown as it is on the wire, stamped with the newest time seen
            self.last_rejection = str(err)
            self.channels[topic].log(raw, log_time=self.latest_ns)
            return
        stamp_ns = step * self.dt_ns
        self.latest_ns = max(self.latest_ns, stamp_ns)
        self.channels[topic].log(raw, log_time=stamp_ns)
        if name == "pose":
            self.scene.add(step, values[X - 1], values[Y - 1], values[YAW - 1])
        elif name == "task":
            self.scene.set_active(int(values[ACTIVE_GOAL - 1]))

    # -- the scene, at a wall-clock rate ------------------------------------------------------------------------------
    def flush_scene(self) -> None:
        if self.listener.changed:
            self.sync_subscriptions()
        stamp_ns = self.latest_ns if self.scene.step is None else self.scene.step * self.dt_ns   # the pose's time
        for name, data in self.scene.flush(stamp_ns):
            self.scene_channels[name].log(data, log_time=stamp_ns)
        self.server.broadcast_time(self.latest_ns)

    def on_params(self, new_params, changes) -> None:
        if self.timer is not None:
            self.destroy_timer(self.timer)
        self.timer = self.create_timer(1.0 / new_params.scene_rate, self.flush_scene,
                                       clock=RosClock(clock_type=ClockType.STEADY_TIME))

    def on_task(self, new_task, changes) -> None:
        self.scene.configure(new_task)

    def close(self) -> None:
        self.server.stop()


NODE = ViewerNode


def main() -> int:
    return spin_node(ViewerNode)


if __name__ == "__main__":
    raise SystemExit(main())
