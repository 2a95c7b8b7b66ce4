"""Float64MultiArray CDR written and read by hand must be what rclpy writes and reads."""
import random

import pytest
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from hk_common import cdr
from hk_common.topics import BadMessage, check, topic_table

TOPICS = topic_table(("fl", "fr", "rl", "rr"))


@pytest.mark.parametrize("topic", sorted(TOPICS))
def test_encoded_messages_are_what_rclpy_reads(topic):
    labels = ",".join(TOPICS[topic])
    data = [17.0] + [random.uniform(-5, 5) for _ in TOPICS[topic][1:]]
    msg = deserialize_message(cdr.encode(labels, data), Float64MultiArray)
    assert list(msg.data) == data
    assert msg.layout.dim[0].label == labels and msg.layout.dim[0].size == len(data)
    ref = Float64MultiArray(data=data)
    ref.layout.dim = [MultiArrayDimension(label=labels, size=len(data), stride=len(data))]
    raw = serialize_message(ref)
    assert len(raw) == len(cdr.encode(labels, data))
    assert cdr.decode(raw) == tuple(data)


@pytest.mark.parametrize("seconds", [0.0, 0.1, 59.9, 1960.0, 1234.5678])
def test_encoded_clocks_are_what_rclpy_writes(seconds):
    from rosgraph_msgs.msg import Clock
    ref = Clock()
    ns = round(seconds * 1e9)
    ref.clock.sec, ref.clock.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
    assert cdr.encode_clock(seconds) == serialize_message(ref)
    assert cdr.decode_clock(serialize_message(ref)) == ns
    with pytest.raises(cdr.CdrError):
        cdr.decode_clock(serialize_message(ref)[:10])


def test_foreign_layouts_and_garbage():
    m = Float64MultiArray(data=[1.0, 2.0])
    m.layout.dim = [MultiArrayDimension(label="a", size=1, stride=1), MultiArrayDimension(label="bcdef", size=2)]
    assert cdr.decode(serialize_message(m)) == (1.0, 2.0)
    assert cdr.decode(serialize_message(Float64MultiArray())) == ()
    for bad in (b"", b"\x00\x01\x00\x00\xff\xff", b"\x01\x00\x00\x00" + b"\x00" * 20,
                serialize_message(m)[:-3]):
        with pytest.raises(cdr.CdrError):
            cdr.decode(bad)


@pytest.mark.parametrize("data, match", [([1.0, 2.0], "expected 5"), ([float("nan")] * 5, "non-finite"),
                                         ([-1.0] + [0.0] * 4, "step"), ([1.5] + [0.0] * 4, "step"),
                                         ([1.0, 1e300, 0.0, 0.0, 0.0], "large")])
def test_checks_refuse_malformed_data(data, match):
    with pytest.raises(BadMessage, match=match):
        check("b", TOPICS["b"], data)
