"""The in-process bus of a composed graph, with stand-ins for rclpy's publisher (no DDS needed)."""
from hk_common.intra import LocalBus, LocalReader


class FakePublisher:
    def __init__(self, topic: str, subscribers: int):
        self.topic_name, self.subscribers, self.sent = topic, subscribers, []

    def get_subscription_count(self) -> int:
        return self.subscribers

    def publish(self, raw: bytes) -> None:
        self.sent.append(raw)


def reader_log(bus: LocalBus, topic: str) -> tuple[LocalReader, list]:
    got = []
    reader = LocalReader(got.append)
    bus.attach(topic, reader)
    return reader, got


def test_in_process_readers_get_every_message_in_order_and_dds_is_left_out():
    bus = LocalBus()
    _, got_a = reader_log(bus, "/hk/pose")
    _, got_b = reader_log(bus, "/hk/pose")
    pub = FakePublisher("/hk/pose", subscribers=2)       # the two local readers' DDS ends
    for k in range(5):
        bus.publish(pub, bytes([k]))
    assert got_a == []                                   # queued, not called from inside the publish
    bus.drain(100)
    assert got_a == got_b == [bytes([k]) for k in range(5)]
    assert pub.sent == [] and bus.sent_over_dds == 0


def test_a_message_with_an_outside_subscriber_goes_over_dds_once_and_its_copy_is_dropped():
    bus = LocalBus()
    reader, got = reader_log(bus, "/hk/b")
    pub = FakePublisher("/hk/b", subscribers=2)          # the local reader and an observer
    bus.publish(pub, b"one")
    bus.publish(pub, b"two")
    bus.drain(100)
    assert pub.sent == [b"one", b"two"]
    for raw in pub.sent:                                 # DDS brings both back to the local reader's subscription
        reader.from_dds(raw)
    assert got == [b"one", b"two"]
    reader.from_dds(b"foreign")                          # a message from elsewhere still arrives
    assert got == [b"one", b"two", b"foreign"] and not reader.owed


def test_the_budget_leaves_the_rest_queued_for_the_next_round():
    bus = LocalBus()
    got = []

    def relay(raw):               # a subscriber that publishes again: the lock-step chain
        got.append(raw)
        if len(got) < 10:
            bus.publish(pub, raw)
    bus.attach("/hk/x", LocalReader(relay))
    pub = FakePublisher("/hk/x", subscribers=1)
    bus.publish(pub, b"m")
    assert bus.drain(4) is True and len(got) == 4
    assert bus.drain(100) is False and len(got) == 10


def test_topics_without_local_readers_go_over_dds_only():
    bus = LocalBus()
    pub = FakePublisher("/clock", subscribers=1)
    bus.publish(pub, b"t")
    assert pub.sent == [b"t"] and not bus.queue


def test_copies_coming_back_are_counted_for_the_executor_and_a_detached_reader_gets_nothing():
    bus = LocalBus()
    a, got_a = reader_log(bus, "/hk/pose")
    _, got_b = reader_log(bus, "/hk/pose")
    pub = FakePublisher("/hk/pose", subscribers=3)       # two local readers and an observer elsewhere
    bus.publish(pub, b"x")
    bus.publish(pub, b"y")
    assert bus.take_copies() == 4 and bus.take_copies() == 0     # one DDS event per local reader and message
    bus.detach("/hk/pose", a.from_dds)
    pub.subscribers = 2
    bus.publish(pub, b"z")
    bus.drain(100)
    assert got_a == [b"x", b"y"] and got_b == [b"x", b"y", b"z"]
