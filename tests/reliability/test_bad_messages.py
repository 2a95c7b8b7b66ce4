"""Malformed messages on every input topic of the live graph: refused, counted, and nothing breaks."""
import os
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from std_msgs.msg import Float64MultiArray

from graph_helpers import running_graph, wait_for_step
from hk_common.ros import LOCKSTEP_QOS, TOPICS
from hk_h2.bag import read_arrays
from hk_h2.experiment import read_trace

pytestmark = pytest.mark.timeout(240)
INPUTS = ("wheel_velocities", "pose", "sensors_c", "motors_c", "motor_commands", "b")


def malformed(topic: str) -> list[list[float]]:
    n = len(TOPICS[topic])
    return [[], [1.0] * (n - 1), [1.0] * (n + 3), [float("nan")] * n, [3.0] + [float("inf")] * (n - 1),
            [3.0] + [-float("inf")] * (n - 1), [3.0] + [1e300] * (n - 1), [-5.0] + [0.5] * (n - 1),
            [2.5] + [0.5] * (n - 1), [0.0] + [0.5] * (n - 1)]   # the last one: a step long past


def test_malformed_messages_are_refused_and_the_graph_runs_on(tmp_path):
    with running_graph(tmp_path, 50) as (proc, info, probe):
        pubs = {t: probe.node.create_publisher(Float64MultiArray, f"/hk/{t}", LOCKSTEP_QOS) for t in INPUTS}
        # Wait until each publisher reaches its node and the recorder: on a cold machine discovery takes seconds.
        deadline = time.monotonic() + 20.0
        while min(pub.get_subscription_count() for pub in pubs.values()) < 2 and time.monotonic() < deadline:
            probe.spin(0.1)
        assert min(pub.get_subscription_count() for pub in pubs.values()) >= 2, "publishers never matched"
        sent = 0
        for _ in range(5):
            for topic, pub in pubs.items():
                for data in malformed(topic):
                    pub.publish(Float64MultiArray(data=data))
                    sent += 1
            probe.spin(0.2)
        step = probe.last_step
        wait_for_step(tmp_path, proc, probe, step + 200)  # still stepping afterwards
        assert proc.poll() is None, "the supervisor stopped"
        assert all(os.path.exists(f"/proc/{pid}") for pid in info["pids"].values())
        # Every node counts what it refused, and names the topics where a foreign publisher (ours) appeared.
        reports = {}
        probe.node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: reports.update(
            {st.name: {kv.key: kv.value for kv in st.values} for st in m.status}), 10)
        deadline = time.monotonic() + 10.0
        while len(reports) < 5 and time.monotonic() < deadline:
            probe.spin(0.2)
        probe.spin(1.5)                                   # a report from after the last message
    assert set(reports) == {f"/hk/{n}" for n in ("hk_sim", "hk_pre", "hk_h1", "hk_post", "hk_h2")}
    inputs = {"hk_sim": {"motor_commands"}, "hk_pre": {"wheel_velocities", "b"}, "hk_h1": {"sensors_c"},
              "hk_post": {"motors_c", "b"}, "hk_h2": {"pose", "wheel_velocities"}}
    for node, topics in inputs.items():
        r = reports[f"/hk/{node}"]
        per_topic = sum(len(malformed(t)) for t in topics)
        assert int(r["rejected_messages"]) >= 5 * (per_topic - len(topics)), (node, r)   # ([0.0, ...] may fit)
        assert set(r["foreign_topics"].split(",")) == topics, (node, r)
    trace = read_trace(tmp_path / "trajectory.csv")
    assert len(trace) > step and np.all(np.isfinite(trace))
    assert np.all(np.abs(trace[:, 12:16]) <= 1.0)         # commands stayed in range
    # Nothing non-finite reached H1's state (C, A, E) or H2's learning (reward, rates) either.
    arrays, _ = read_arrays(tmp_path / "bag", {t: TOPICS[t] for t in ("h1_state", "h2_status")})
    for topic in ("h1_state", "h2_status"):
        values = np.array([d for _, d in arrays[topic]])
        assert len(values) > 5 and np.all(np.isfinite(values)), topic
    logs = {p.stem: p.read_text() for p in (tmp_path / "logs").glob("*.log")}
    for node in ("hk_sim", "hk_pre", "hk_h1", "hk_post", "hk_h2"):
        assert "rejected" in logs[node], f"{node} did not report the bad messages"
    assert sent == 5 * sum(len(malformed(t)) for t in INPUTS)
