"""Starting the real graph from tests: scripts/run_graph.py as a subprocess, and a probe node in its domain."""
from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from hk_common.topics import topic_table
from hk_sim.bodies.nimm4 import Nimm4

ROOT = Path(__file__).resolve().parents[1]
TOPICS = topic_table(Nimm4.MOTORS)          # the layouts of the paper's robot


def start_graph(run_dir: Path, *args: str) -> subprocess.Popen:
    cmd = [sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--run-dir", str(run_dir), "--quiet", *args]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def wait_graph_info(run_dir: Path, proc: subprocess.Popen, timeout: float = 60.0) -> dict:
    """graph.json once the supervisor has started the nodes."""
    deadline = time.monotonic() + timeout
    path = run_dir / "graph.json"
    while time.monotonic() < deadline:
        if path.exists():
            return json.loads(path.read_text())
        if proc.poll() is not None:
            raise AssertionError(f"supervisor exited early ({proc.returncode}): {proc.stderr.read()}")
        time.sleep(0.1)
    raise AssertionError("the supervisor did not start the graph")


def wait_for_step(run_dir: Path, proc, probe, step: int, timeout: float = 60.0) -> None:
    """Block until the graph has reached ``step`` (seen on the pose topic by the probe)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and probe.last_step < step:
        probe.spin(0.1)
        if proc.poll() is not None:
            raise AssertionError(f"supervisor exited early ({proc.returncode}): {proc.stderr.read()}")
    assert probe.last_step >= step, f"graph stuck at step {probe.last_step}"


@contextlib.contextmanager
def running_graph(run_dir: Path, until_step: int, *args: str):
    """A long lock-step run, with a probe listening to the pose, once the graph has reached ``until_step``."""
    proc = start_graph(run_dir, "--steps", "19000", *args)
    info = wait_graph_info(run_dir, proc)
    probe = Probe(info["domain_id"])
    probe.listen("/hk/pose")
    try:
        wait_for_step(run_dir, proc, probe, until_step)
        yield proc, info, probe
    finally:
        probe.close()
        if proc.poll() is None:
            interrupt(proc)


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:   # a zombie is dead for our purposes
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False


def interrupt(proc: subprocess.Popen, timeout: float = 10.0) -> float:
    """SIGINT the supervisor; return how long it took to exit."""
    t0 = time.monotonic()
    os.kill(proc.pid, signal.SIGINT)
    proc.wait(timeout=timeout)
    return time.monotonic() - t0


class Probe:
    """An rclpy node in the graph's domain, in this (separate) test process."""

    def __init__(self, domain_id: int):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node("test_probe", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.messages: dict[str, list] = {}
        self.subs: dict[str, object] = {}
        self.clients: dict[str, object] = {}      # one per service: each new client is discovered anew
        self.last_step = -1

    def listen(self, topic: str) -> None:
        from std_msgs.msg import Float64MultiArray

        from hk_common.node import LOCKSTEP_QOS

        def cb(msg, topic=topic):
            self.messages.setdefault(topic, []).append(msg)
            if topic.endswith("/pose") and len(msg.data) == 10 and np.isfinite(msg.data[0]):
                self.last_step = max(self.last_step, int(msg.data[0]))   # (ignores what a test injects)
        self.subs[topic] = self.node.create_subscription(Float64MultiArray, topic, cb, LOCKSTEP_QOS)

    def wait_matched(self, timeout: float = 30.0) -> None:
        """Until every topic listened to has matched its publisher (messages sent before are not seen)."""
        deadline = time.monotonic() + timeout
        while any(sub.get_publisher_count() == 0 for sub in self.subs.values()) and time.monotonic() < deadline:
            self.spin(0.05)
        unmatched = [t for t, sub in self.subs.items() if sub.get_publisher_count() == 0]
        assert not unmatched, f"the probe never matched {unmatched}"

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)

    def call(self, srv_type, name: str, request, timeout: float = 20.0):
        """The service's answer (the request is sent again if an answer is lost: hk_common.service_call)."""
        from hk_common.service_call import call_idempotent
        client = self.clients.get(name)
        if client is None:
            client = self.clients[name] = self.node.create_client(srv_type, name)
        return call_idempotent(client, request, lambda s: self.executor.spin_once(timeout_sec=s), timeout)

    def close(self) -> None:
        import rclpy
        if self.node is not None:
            self.executor.shutdown()
            self.node.destroy_node()
            self.node = None
            rclpy.try_shutdown(context=self.context)
