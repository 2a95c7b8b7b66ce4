"""The recorder of a graph run: every topic into the bag, and the decoded messages of the trajectory's topics to
the supervisor."""
from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from .readiness import RECORDER

TRACE_TOPICS = ("pose", "wheel_velocities", "task", "motor_commands", "b")   # what the trajectory needs


class Recorder:
    """Subscribes to every topic of the graph, writes each message to the bag and hands the decoded ones to the
    supervisor. Deep reliable queues: in lock-step nothing is lost (see ros2-on-pypi.md on depth-1 recorders)."""

    def __init__(self, namespace: str, bag_dir: Path, topics: dict[str, tuple[str, ...]],
                 on_message: Callable[[str, list[float]], None]):
        import rclpy
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import Float64MultiArray

        from hk_common.cdr import CdrError, decode
        from hk_common.node import LOCKSTEP_QOS
        from hk_common.topics import BadMessage, check

        from .bag import BagWriter
        self.node = rclpy.create_node(RECORDER, namespace=namespace)
        self.malformed = 0
        self.last_step: dict[str, int] = {}
        types = {f"{namespace}/{t}": "std_msgs/msg/Float64MultiArray" for t in topics}
        types["/clock"] = "rosgraph_msgs/msg/Clock"
        self.bag = BagWriter(bag_dir, types)
        self.subs = []
        self.topic_index = {name: i for i, name in enumerate(topics)}
        self.published: set[str] = set()            # the topics that had publishers when the run started
        for name, layout in topics.items():
            full = f"{namespace}/{name}"

            def callback(raw, topic=name, full=full, layout=layout):
                self.bag.write(full, raw)          # the bag keeps everything that was on the wire
                try:
                    step, values = check(topic, layout, decode(raw))
                except (BadMessage, CdrError):
                    self.malformed += 1
                    return
                self.last_step[topic] = max(step, self.last_step.get(topic, -1))
                if topic in TRACE_TOPICS:
                    on_message(topic, [step, *values])
            self.subs.append(self.node.create_subscription(Float64MultiArray, full, callback, LOCKSTEP_QOS,
                                                           raw=True))
        self.subs.append(self.node.create_subscription(Clock, "/clock", lambda raw: self.bag.write("/clock", raw),
                                                       LOCKSTEP_QOS, raw=True))

    def matched_publishers(self, topic: str) -> int:
        """How many publishers of ``topic`` (relative name) this recorder's subscription has matched."""
        return self.subs[self.topic_index[topic]].get_publisher_count()

    @property
    def per_step_topics(self) -> set[str]:
        """The topics with a publisher and a message every step (h1_state is periodic)."""
        return self.published - {"h1_state"}

    def behind(self, step: int) -> list[str]:
        """The per-step topics whose message of ``step`` has not been recorded yet."""
        return sorted(t for t in self.per_step_topics if self.last_step.get(t, -1) < step)

    def recorded_through(self) -> int:
        """The last step recorded on every per-step topic (in lock-step each comes in step order)."""
        return min((self.last_step.get(t, -1) for t in self.per_step_topics), default=-1)

    def close(self) -> None:
        self.bag.close()
        self.node.destroy_node()
