"""Intra-process delivery in a composed graph, as rclcpp's intra-process communication does for C++ nodes.

When the nodes of a graph share one process (``run_graph.py --composed``), a message from a publisher to a
subscription in the same process is handed over as its CDR bytes through a queue that the container's loop drains
between executor rounds: same order per topic, the same callbacks, no DDS. A publish goes out over DDS as well only
while the topic has subscribers outside the process (an observer, ``topic echo``, a user's node in the container
that uses plain rclpy); every endpoint still exists in the DDS graph, so tools see the same topics, and a foreign
publisher still reaches the subscriptions and is still detected.

The local subscriptions keep their DDS readers, so a message that also went out over DDS comes back to them a
second time: each local reader notes the bytes it is owed and drops that copy. (rclpy's raw callbacks carry no
publisher id; equal bytes are an equal message, so nothing is lost by dropping it.)

Delivery is queued, not a direct call: in lock-step the simulator's publish would otherwise run the whole chain
sim -> pre -> H1 -> post -> sim recursively inside its own callback.

Without ``install()`` (one node per process) everything goes over DDS as usual.
"""
from __future__ import annotations

from collections import deque
from collections.abc import Callable

_bus: LocalBus | None = None


class LocalReader:
    """One subscription's end of the bus: takes the in-process messages, and drops the DDS copies of them."""

    __slots__ = ("deliver", "owed")

    def __init__(self, deliver: Callable[[bytes], None]):
        self.deliver = deliver
        self.owed: deque[bytes] = deque(maxlen=1024)     # sent both ways, its DDS copy not back yet

    def from_dds(self, raw: bytes) -> None:
        if self.owed:
            if self.owed[0] == raw:           # the usual case: copies come back in publishing order
                self.owed.popleft()
                return
            if raw in self.owed:
                self.owed.remove(raw)
                return
        self.deliver(raw)                     # from outside the process (or a foreign publisher)


class LocalBus:
    """The container's queue of in-process messages, and who reads each topic (fully qualified names)."""

    def __init__(self):
        self.readers: dict[str, list[LocalReader]] = {}
        self.queue: deque[tuple[Callable[[bytes], None], bytes]] = deque()
        self.delivered = self.sent_over_dds = self.copies = 0

    def attach(self, topic: str, reader: LocalReader) -> None:
        self.readers.setdefault(topic, []).append(reader)

    def detach(self, topic: str, from_dds: Callable[[bytes], None]) -> None:
        """Take off the reader of ``topic`` whose DDS callback is ``from_dds``."""
        self.readers[topic] = [r for r in self.readers.get(topic, []) if r.from_dds != from_dds]

    def take_copies(self) -> int:
        """How many DDS copies of messages sent both ways are coming back to local readers since the last call:
        one executor event each."""
        copies, self.copies = self.copies, 0
        return copies

    def publish(self, publisher, raw: bytes, topic: str | None = None) -> None:
        """Queue ``raw`` for the local readers of the publisher's topic (``topic``: its name, if known: rclpy asks
        rcl for it each time); over DDS too if others are matched."""
        readers = self.readers.get(topic or publisher.topic_name, ())
        for reader in readers:
            self.queue.append((reader.deliver, raw))
        if publisher.get_subscription_count() > len(readers):
            for reader in readers:
                reader.owed.append(raw)
            publisher.publish(raw)
            self.sent_over_dds += 1
            self.copies += len(readers)

    def drain(self, budget: int) -> bool:
        """Deliver queued messages (those that the deliveries publish, too) up to ``budget`` of them; True if more
        are waiting. The budget lets the executor serve services, timers and DDS between rounds."""
        queue = self.queue
        for _ in range(budget):
            if not queue:
                return False
            deliver, raw = queue.popleft()
            deliver(raw)
            self.delivered += 1
        return bool(queue)


def install() -> LocalBus:
    """Make this process a composed container: publishers and subscriptions made from now on use the bus."""
    global _bus
    _bus = LocalBus()
    return _bus


def current() -> LocalBus | None:
    return _bus


def raw_publish(publisher) -> Callable[[bytes], None]:
    """The function that publishes CDR bytes on ``publisher``: through the bus in a container, else over DDS."""
    if _bus is None:
        return publisher.publish
    bus, topic = _bus, publisher.topic_name
    return lambda raw: bus.publish(publisher, raw, topic)


def raw_subscription(node, msg_type, topic: str, callback: Callable[[bytes], None], qos):
    """``node.create_subscription(..., raw=True)`` that in a container also takes the in-process messages."""
    if _bus is None:
        return node.create_subscription(msg_type, topic, callback, qos, raw=True)
    reader = LocalReader(callback)
    sub = node.create_subscription(msg_type, topic, reader.from_dds, qos, raw=True)
    _bus.attach(sub.topic_name, reader)
    return sub


def destroy_raw_subscription(node, sub) -> None:
    """Undo ``raw_subscription``: the subscription, and in a container its reader on the bus."""
    if _bus is not None:
        _bus.detach(sub.topic_name, sub.callback)
    node.destroy_subscription(sub)
