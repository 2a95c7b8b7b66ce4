"""Starting the real graph from tests: scripts/run_graph.py as a subprocess, and a probe node in its domain."""
from __future__ import annotations

import contextlib
import io
import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from hk_common.topics import topic_table
from hk_sim.bodies.nimm4 import Nimm4

ROOT = Path(__file__).resolve().parents[1]
TOPICS = topic_table(Nimm4.MOTORS)          # the layouts of the paper's robot
# The tests that kill nodes (whose shared-memory files stay until the supervisor cleans them) and those that
# check that a run leaves no such file: one worker of pytest-xdist runs them, one after another.
ONE_AT_A_TIME = pytest.mark.xdist_group("shared_memory")


def start_graph(run_dir: Path, *args: str, figure: bool = False) -> subprocess.Popen:
    """run_graph.py into ``run_dir``, quiet, without trace.png unless ``figure`` (few tests look at it)."""
    cmd = [sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--run-dir", str(run_dir), "--quiet",
           *(() if figure else ("--no-figure",)), *args]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def domain_for_a_robot(run_dir: Path) -> int:
    """A ROS domain for a robot started by hand before its graph (which then takes it with --domain-id): free now,
    and from the top of the supervisors' range, which they fill from the bottom, so that no run started meanwhile
    takes it between the two."""
    from hk_bringup.processes import DOMAINS, DomainLock, GraphError
    for domain in reversed(DOMAINS):
        try:
            DomainLock(domain, run_dir).release()
        except GraphError:
            continue
        return domain
    raise AssertionError("no free ROS domain")


def refused_at_once(run_dir: Path, *args: str) -> str:
    """run_graph.py's main with ``args`` and ``--run-dir run_dir``, in this process (a refusal happens before
    anything starts: no subprocess needed): it must return 2 at once with one error line, print nothing else, and
    leave ``run_dir`` as it was. Returns the error line. (test_bad_config proves the same of the command itself.)"""
    import run_graph
    before = sorted((p, p.stat().st_mtime_ns) for p in run_dir.rglob("*")) if run_dir.exists() else None
    t0 = time.perf_counter()
    with contextlib.redirect_stderr(io.StringIO()) as err, contextlib.redirect_stdout(io.StringIO()) as out:
        code = run_graph.main([*args, "--run-dir", str(run_dir)])
    assert code == 2, err.getvalue()
    assert err.getvalue().startswith("error: ") and err.getvalue().count("\n") == 1, err.getvalue()
    assert out.getvalue() == ""
    after = sorted((p, p.stat().st_mtime_ns) for p in run_dir.rglob("*")) if run_dir.exists() else None
    assert after == before, "a refused run touched its run directory"     # nothing was started or written
    assert time.perf_counter() - t0 < 20
    return err.getvalue()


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


SHARED_STEPS = 700          # past the H1-only minute: H2 steers, both learn, b changes
MODES = {"processes": (), "composed": ("--composed",)}


@dataclass(frozen=True)
class SharedRun:
    dir: Path                   # its run directory: read it, never write into it
    stderr: str                 # what run_graph.py printed (quiet: only warnings and errors)
    domain_id: int


def shared_runs(base: Path) -> dict[str, SharedRun]:
    """A lock-step run of config/paper.yaml (seed 1, SHARED_STEPS steps) in each mode, both at the same time (on
    domains of their own), for the tests that only read what a run leaves."""
    procs = {mode: start_graph(base / mode, "--steps", str(SHARED_STEPS), *args, figure=True)
             for mode, args in MODES.items()}
    runs = {}
    for mode, proc in procs.items():
        _, err = proc.communicate(timeout=240)
        assert proc.returncode == 0, f"the shared {mode} run failed ({proc.returncode}): {err}"
        runs[mode] = SharedRun(base / mode, err, json.loads((base / mode / "graph.json").read_text())["domain_id"])
    return runs


def batch_trace(config: Path, steps: int, seed: int = 1):
    """The batch runner's first ``steps`` rows of ``config``, and its Run (closed) for its cores' state."""
    from hk_bringup.batch import Run
    from hk_bringup.params import load_experiment
    run = Run(load_experiment(config, seed=seed))
    trace = np.array([run.step() for _ in range(steps)])
    run.close()
    return trace, run
