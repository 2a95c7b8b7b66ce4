"""Counting what publishers outside a graph send it: the supervisor starts this process once it sees one.

The graph's readers sit in the run's DDS partition, so a foreign message never reaches them (hk_common.discovery);
this process reads in the default partition instead, where the graph's own writers publish too, and keeps a
digest of every message. At the end the supervisor counts as foreign each message that the run's bag does not
hold (``foreign_messages``). Imports rclpy only when run.

    .venv/bin/python -m hk_bringup.foreign_counter OUT.json TOPIC [TOPIC ...]      (SIGINT or SIGTERM ends it)
"""
from __future__ import annotations

import hashlib
import json
import signal
import sys
from collections import Counter
from pathlib import Path

from hk_common.files import write_atomic


def digest(raw: bytes) -> str:
    return hashlib.blake2b(raw, digest_size=8).hexdigest()


def foreign_messages(seen: dict[str, dict[str, int]], recorded: dict[str, Counter]) -> dict[str, int]:
    """Per topic, how many of the messages ``seen`` (digest -> count) the recording does not hold."""
    out = {}
    for topic, counts in seen.items():
        own = recorded.get(topic, Counter())
        extra = sum(max(0, n - own.get(d, 0)) for d, n in counts.items())
        if extra:
            out[topic] = extra
    return out


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    out, topics = Path(argv[0]), argv[1:]
    import rclpy
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64MultiArray
    stop = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.append(True))
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = rclpy.create_node("hk_foreign_counter")
    qos = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_ALL,
                     durability=DurabilityPolicy.VOLATILE)
    seen: dict[str, Counter] = {t: Counter() for t in topics}
    for t in topics:
        node.create_subscription(Clock if t == "/clock" else Float64MultiArray, t,
                                 lambda raw, t=t: seen[t].update([digest(raw)]), qos, raw=True)
    try:
        while not stop:
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        write_atomic(out, json.dumps({t: dict(c) for t, c in seen.items()}))
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
