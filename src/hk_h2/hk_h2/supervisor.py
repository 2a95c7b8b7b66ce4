"""The graph supervisor: starts the nodes of a graph description, records every topic, watches the processes,
and writes the run directory. ``scripts/run_graph.py`` is its command line.

Isolation: the graph gets a ROS_DOMAIN_ID of its own (given, or the first free one from 100 up, held by a lock
file for the run) and discovery stays on localhost. Lock-step start: the supervisor waits until every node is
discovered and the simulator's ``~/start`` service answers, then calls it.
"""
from __future__ import annotations

import fcntl
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from hk_common.config import ConfigError
from hk_common.ros import TOPICS, make_executor

from .experiment import TRACE_COLUMNS, ExperimentConfig, window_stats, write_run_dir
from .goal_controller import PARADIGMS

STOP_GRACE_S = 4.0
TRACE_TOPICS = ("pose", "wheel_velocities", "motor_commands", "b", "h2_status")   # what the trajectory needs


class GraphError(RuntimeError):
    """The graph could not start, or a node died during the run."""


@dataclass
class NodeSpec:
    name: str
    module: str | None = None
    executable: str | None = None
    remap: dict = field(default_factory=dict)
    params: dict = field(default_factory=dict)
    paradigms: tuple = PARADIGMS


def load_graph(path: Path) -> tuple[str, list[NodeSpec]]:
    """Read a graph description (see config/graph.yaml); ConfigError names the file and the entry."""
    try:
        doc = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as err:
        raise ConfigError(f"{path}: cannot read the graph description: {err}") from None
    if not isinstance(doc, dict) or set(doc) - {"namespace", "nodes"} or not isinstance(doc.get("nodes"), list):
        raise ConfigError(f"{path}: expected keys 'namespace' and 'nodes' (a list)")
    ns = doc.get("namespace", "/hk")
    if not isinstance(ns, str) or not ns.startswith("/"):
        raise ConfigError(f"{path}: 'namespace' must be an absolute name such as /hk")
    nodes, known = [], set(NodeSpec.__dataclass_fields__)
    for i, entry in enumerate(doc["nodes"]):
        if not isinstance(entry, dict) or set(entry) - known or "name" not in entry:
            raise ConfigError(f"{path}: node {i}: keys must be among {', '.join(sorted(known))}, with a name")
        if (entry.get("module") is None) == (entry.get("executable") is None):
            raise ConfigError(f"{path}: node {entry['name']}: give exactly one of 'module' or 'executable'")
        for key in ("remap", "params"):
            if not isinstance(entry.get(key, {}), dict):
                raise ConfigError(f"{path}: node {entry['name']}: '{key}' must be a mapping")
        spec = NodeSpec(**{**entry, "paradigms": tuple(entry.get("paradigms", PARADIGMS))})
        nodes.append(spec)
    names = [n.name for n in nodes]
    if len(set(names)) != len(names):
        raise ConfigError(f"{path}: node names must be unique, got {names}")
    return ns, nodes


def unmatched_outputs(reports: dict[str, dict], nodes: set[str]) -> list[str]:
    """What keeps the graph from starting, from the nodes' diagnostics: a node not heard from yet, or an output
    that has matched fewer subscribers than the nodes reading it (plus the recorder). Empty when all is matched."""
    if set(reports) < nodes:
        return [f"{n} (no diagnostics yet)" for n in sorted(nodes - set(reports))]
    readers: dict[str, int] = {}
    for name in nodes:
        for topic in filter(None, reports[name].get("inputs", "").split(",")):
            readers[topic] = readers.get(topic, 0) + 1
    out = []
    for name in sorted(nodes):
        for item in filter(None, reports[name].get("subscribers", "").split(",")):
            topic, _, count = item.partition("=")
            want = readers.get(topic, 0) + 1              # + the recorder, which takes every topic
            if int(count) < want:
                out.append(f"{name}'s {topic} ({count} of {want})")
    return out


class DomainLock:
    """Holds a ROS domain id for this run so that two supervisors on one machine never share one."""

    def __init__(self, domain_id: int | None):
        self.file = None
        candidates = [domain_id] if domain_id is not None else range(100, 200)
        for d in candidates:
            if not 0 <= d <= 232:
                raise ConfigError(f"ROS_DOMAIN_ID must be in 0..232, got {d}")
            f = open(Path(tempfile.gettempdir()) / f"hk_ros_domain_{d}.lock", "w")
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                f.close()
                if domain_id is not None:
                    raise GraphError(f"ROS_DOMAIN_ID {d} is in use by another supervisor") from None
                continue
            self.file, self.domain_id = f, d
            return
        raise GraphError("no free ROS domain id in 100..199")

    def release(self) -> None:
        if self.file:
            self.file.close()
            self.file = None


def _param_arg(key, value) -> str:
    return f"{key}:={yaml.safe_dump(value, default_flow_style=True).strip().removesuffix('...').strip()}"


class Supervisor:
    def __init__(self, cfg: ExperimentConfig, run_dir: Path, graph: Path, composed: bool = False,
                 stepping: str = "lockstep", realtime_factor: float = 1.0, domain_id: int | None = None,
                 discovery_timeout: float = 30.0, progress: Callable[[str], None] | None = None,
                 steps: int | None = None, gui: bool = False, stall_timeout: float = 30.0):
        self.cfg, self.run_dir = cfg, Path(run_dir)
        self.steps = cfg.steps if steps is None else min(steps, cfg.steps)
        self.gui = gui
        self.namespace, specs = load_graph(graph)
        self.nodes = [n for n in specs if cfg.paradigm in n.paradigms]
        if composed and any(n.executable for n in self.nodes):
            raise ConfigError(f"{graph}: --composed needs Python modules, not executables")
        self.composed, self.stepping, self.realtime_factor = composed, stepping, realtime_factor
        self.domain_id, self.discovery_timeout = domain_id, discovery_timeout
        self.progress = progress or (lambda line: None)
        self.procs: dict[str, subprocess.Popen] = {}
        self.rows: dict[int, dict] = {}
        self.newest = -1                # the highest step seen on any topic of the trajectory
        # Lock-step: a run that advances no step for this long has lost a message (or a node hangs): stop it.
        self.stall_timeout = stall_timeout
        self.status = None
        self.killed_hard = False
        self.started = self.ended = None
        self.rss_mb = {}

    # -- the run -----------------------------------------------------------------------------------------------
    def _note_signal(self, signum, frame) -> None:
        self.stop_signal = signum

    def spin(self, executor) -> None:
        """One round of the executor; a SIGINT or SIGTERM noted meanwhile ends the run here."""
        executor.spin_once(timeout_sec=0.05)
        if self.stop_signal is not None:
            raise KeyboardInterrupt

    def run(self) -> dict:
        lock = DomainLock(self.domain_id)
        os.environ["ROS_DOMAIN_ID"] = str(lock.domain_id)
        os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        self.run_dir.mkdir(parents=True, exist_ok=True)
        (self.run_dir / "logs").mkdir(exist_ok=True)
        params = self.write_params()
        import rclpy
        from rclpy.signals import SignalHandlerOptions
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)   # Ctrl-C is ours: stop the nodes first
        # Also when started in the background (SIGINT ignored) or by a tool that sends SIGTERM. The handler only
        # notes the signal; the loops act on it between callbacks, so an interrupt never lands inside a write of
        # the recording and the bag is always closed whole.
        self.stop_signal = None
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._note_signal)
        recorder = None
        t0 = time.perf_counter()
        complete = False
        try:
            self.start_processes(params)
            self.write_graph_info(lock.domain_id)
            recorder = Recorder(self.namespace, self.run_dir / "bag", self.on_message, self.cfg.paradigm)
            executor = make_executor()
            executor.add_node(recorder.node)
            self.wait_and_start(recorder.node, executor, recorder)
            self.started = time.perf_counter()
            self.progress(f"graph up on ROS_DOMAIN_ID {lock.domain_id}: "
                          f"{', '.join(self.procs)} ({'composed' if self.composed else 'one process each'})")
            complete = self.watch(executor, recorder, t0)
        finally:
            self.stop_processes()
            if recorder is not None:
                recorder.close()
            rclpy.try_shutdown()
            lock.release()
            summary = self.write_outputs(time.perf_counter() - t0, complete)
        return summary

    def write_params(self) -> Path:
        """The complete configuration, plus what this run sets on the nodes, as the nodes' parameters file."""
        doc = self.cfg.to_params()
        doc["/**"]["ros__parameters"]["stepping"] = self.stepping
        doc["/**/hk_sim"]["ros__parameters"].update(max_steps=self.steps, realtime_factor=self.realtime_factor,
                                                    gui=self.gui)
        doc["/**/hk_h2"]["ros__parameters"]["q_table_out"] = str((self.run_dir / "q_tables.json").resolve())
        path = self.run_dir / "config.yaml"
        path.write_text(yaml.safe_dump(doc, sort_keys=False))
        return path

    def node_args(self, spec: NodeSpec, params: Path) -> list[str]:
        args = ["--ros-args", "-r", f"__node:={spec.name}", "-r", f"__ns:={self.namespace}",
                "--params-file", str(params)]
        for src, dst in spec.remap.items():
            args += ["-r", f"{src}:={dst}"]
        for key, value in spec.params.items():
            args += ["-p", _param_arg(key, value)]
        return args

    def start_processes(self, params: Path) -> None:
        if self.composed:
            spec_file = self.run_dir / "composed.json"
            spec_file.write_text(json.dumps([{"module": n.module, "cli_args": self.node_args(n, params)}
                                             for n in self.nodes], indent=1))
            self.launch("container", [sys.executable, "-m", "hk_h2.container", str(spec_file)])
            return
        for n in self.nodes:
            cmd = [sys.executable, "-m", n.module] if n.module else [n.executable]
            self.launch(n.name, cmd + self.node_args(n, params))

    def write_graph_info(self, domain_id: int) -> None:
        """graph.json: the domain and which process runs which node (for tools, and to test a dead node)."""
        info = {"domain_id": domain_id, "namespace": self.namespace, "supervisor_pid": os.getpid(),
                "pids": {name: proc.pid for name, proc in self.procs.items()}}
        (self.run_dir / "graph.json").write_text(json.dumps(info, indent=1))

    def launch(self, name: str, cmd: list[str]) -> None:
        log = open(self.run_dir / "logs" / f"{name}.log", "w")
        self.procs[name] = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                            start_new_session=True, env=os.environ.copy(),
                                            preexec_fn=_die_with_parent)
        log.close()

    def check_processes(self) -> None:
        for name, proc in self.procs.items():
            code = proc.poll()
            if code is not None:
                raise GraphError(f"node '{name}' died (exit code {code}); its last log lines:\n"
                                 + self.log_tail(name))

    def log_tail(self, name: str, lines: int = 12) -> str:
        try:
            text = (self.run_dir / "logs" / f"{name}.log").read_text(errors="replace").splitlines()
        except OSError:
            return "  (no log)"
        return "\n".join("  " + line for line in text[-lines:]) or "  (empty log)"

    def wait_and_start(self, node, executor, recorder) -> None:
        """Start the simulator once every node is up and every output of every node has matched all of its
        subscribers (from the nodes' /diagnostics): a first message sent earlier would be lost, and lock-step
        would wait for it forever."""
        from diagnostic_msgs.msg import DiagnosticArray
        from std_srvs.srv import Trigger
        expected = {n.name for n in self.nodes}
        reports: dict[str, dict] = {}

        def on_diagnostics(msg):
            for st in msg.status:
                ns, _, name = st.name.rpartition("/")
                if ns == self.namespace:
                    reports[name] = {kv.key: kv.value for kv in st.values}
        sub = node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, 50)
        deadline = time.monotonic() + self.discovery_timeout
        client = node.create_client(Trigger, f"{self.namespace}/hk_sim/start")
        missing, unmatched = expected, []
        while time.monotonic() < deadline:
            self.check_processes()
            self.spin(executor)
            seen = {name for name, ns in node.get_node_names_and_namespaces() if ns == self.namespace}
            missing = expected - seen
            unmatched = unmatched_outputs(reports, expected)
            if not missing and client.service_is_ready() and recorder.matched() and not unmatched:
                break
        else:
            what = (f"node(s) {', '.join(sorted(missing))}" if missing else
                    "the service hk_sim/start" if not client.service_is_ready() else
                    f"publishers of {', '.join(recorder.unmatched())}" if not recorder.matched() else
                    f"the subscribers of {'; '.join(unmatched)}")
            raise GraphError(f"{what} not discovered within {self.discovery_timeout:.0f} s")
        node.destroy_subscription(sub)
        future = client.call_async(Trigger.Request())
        while not future.done():
            if time.monotonic() > deadline + 10:
                raise GraphError("hk_sim did not answer its start request")
            self.check_processes()
            self.spin(executor)
        if not future.result().success:
            raise GraphError(f"hk_sim refused to start: {future.result().message}")

    def watch(self, executor, recorder, t0: float) -> bool:
        last_step = self.steps - 1
        next_report = next_check = time.monotonic() + 2.0
        last_pose_at = None
        progress, progress_at = -1, time.monotonic()
        while not self.row_complete(last_step):
            self.spin(executor)
            if self.newest != progress:
                progress, progress_at = self.newest, time.monotonic()
            elif self.stepping == "lockstep" and time.monotonic() - progress_at > self.stall_timeout:
                raise GraphError(f"no progress for {self.stall_timeout:g} s at step {progress}: a node hangs or a "
                                 f"message of that step never arrived; see the nodes' logs and /diagnostics")
            if self.stepping == "realtime" and "pose" in self.rows.get(last_step + 1, self.rows.get(last_step, {})):
                # Real time pairs nothing by step: once the simulator has stopped, give the rest a second.
                last_pose_at = last_pose_at or time.monotonic()
                if time.monotonic() - last_pose_at > 1.0:
                    break
            now = time.monotonic()
            if now >= next_check:            # a dead node is noticed within half a second
                self.check_processes()
                next_check = now + 0.5
            if now >= next_report:
                next_report = now + 2.0
                self.report(t0)
        # Topics arrive in any order: let the recording catch up on the last step's other messages too.
        deadline = time.monotonic() + 2.0
        while self.stepping == "lockstep" and recorder.behind(last_step) and time.monotonic() < deadline:
            self.spin(executor)
        self.ended = time.perf_counter()
        self.rss_mb = self.graph_rss_mb()
        return True

    def graph_rss_mb(self) -> dict:
        """Resident memory of the node processes and of this supervisor (recorder included), in MB."""
        import psutil
        nodes = 0.0
        for proc in self.procs.values():
            try:
                nodes += psutil.Process(proc.pid).memory_info().rss
            except psutil.Error:
                pass
        return {"nodes": nodes / 2 ** 20, "supervisor": psutil.Process().memory_info().rss / 2 ** 20}

    def row_complete(self, k: int) -> bool:
        """Every message of step k that the trajectory needs has been taken in. (Messages of one step on different
        topics can arrive in any order: the command may come before the pose it was computed from.)"""
        row = self.rows.get(k)
        needed = TRACE_TOPICS if self.cfg.paradigm != "m" else tuple(t for t in TRACE_TOPICS if t != "b")
        return row is not None and all(t in row for t in needed)

    def report(self, t0: float) -> None:
        st = self.status or [0] * len(TOPICS["h2_status"])
        steps = max(self.newest, 0)
        sim_t = steps * self.cfg.sim.control_dt
        wall = time.perf_counter() - t0
        self.progress(f"t = {sim_t:7.1f} / {self.steps * self.cfg.sim.control_dt:.0f} s simulated, "
                      f"{sim_t / max(wall, 1e-9):5.1f}x real time, goals: normal {int(st[2])}, "
                      f"defect {int(st[3])}")

    def on_message(self, topic: str, data: list[float]) -> None:
        step = int(data[0])
        self.rows.setdefault(step, {})[topic] = data[1:]
        self.newest = max(self.newest, step)
        if topic == "h2_status":
            self.status = data

    def stop_processes(self) -> None:
        """SIGINT to every node (they save and exit), SIGKILL what is left after the grace time."""
        for proc in self.procs.values():
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGINT)
        deadline = time.monotonic() + STOP_GRACE_S
        for proc in self.procs.values():
            try:
                proc.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                self.killed_hard = True
        if self.killed_hard or any(p.returncode and p.returncode < 0 for p in self.procs.values()):
            clean_shared_memory()

    # -- outputs -----------------------------------------------------------------------------------------------
    def trace(self) -> np.ndarray:
        """The trajectory in the batch runner's columns, for every step whose row is complete."""
        rows = []
        for k in range(self.steps):
            r = self.rows.get(k)
            if r is None or not all(t in r for t in ("pose", "wheel_velocities", "motor_commands", "h2_status")):
                break
            pose, b = r["pose"], r.get("b", [1.0] * 4)
            rows.append([k, pose[0], pose[1], pose[2], pose[3], pose[4], pose[5], pose[6], *r["wheel_velocities"],
                         *r["motor_commands"], *b, r["h2_status"][0], pose[7], pose[8]])
        return np.array(rows, dtype=float).reshape(-1, len(TRACE_COLUMNS))

    def write_outputs(self, wall: float, complete: bool) -> dict:
        trace = self.trace()
        st = self.status
        stepping_s = (self.ended or time.perf_counter()) - self.started if self.started else 0.0
        summary = {"paradigm": self.cfg.paradigm, "seed": self.cfg.seed, "complete": complete,
                   "steps": int(len(trace)), "simulated_s": float(len(trace) * self.cfg.sim.control_dt),
                   "wall_s": wall, "stepping_s": stepping_s,
                   "steps_per_s": len(trace) / stepping_s if stepping_s > 0 else 0.0, "rss_mb": self.rss_mb, "graph": "composed" if self.composed else "processes",
                   "stepping": self.stepping,
                   "goals_normal": int(st[2]) if st else 0, "goals_defect": int(st[3]) if st else 0,
                   "goals_outside_tests": int(st[4]) if st else 0}
        summary.update(window_stats(self.cfg, trace))
        write_run_dir(self.run_dir, self.cfg, trace, summary, tables=None, write_config=False)
        return summary


def _die_with_parent() -> None:
    """In the child before exec: SIGTERM it when the supervisor dies, even by SIGKILL (Linux), so no orphaned
    node lingers in a domain that the next run may reuse."""
    import ctypes
    PR_SET_PDEATHSIG = 1
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


def clean_shared_memory() -> None:
    """Fast DDS leaves shared-memory files behind a killed process; its own tool removes the stale ones."""
    tool = Path(sys.executable).with_name("fastdds")
    if tool.exists():
        subprocess.run([str(tool), "shm", "clean"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       timeout=30, check=False)


class Recorder:
    """Subscribes to every topic of the graph, writes each message to the bag and hands the decoded ones to the
    supervisor. Deep reliable queues: in lock-step nothing is lost (see ros2-on-pypi.md on depth-1 recorders)."""

    def __init__(self, namespace: str, bag_dir: Path, on_message: Callable[[str, list[float]], None],
                 paradigm: str):
        import rclpy
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import Float64MultiArray

        from hk_common.cdr import CdrError, decode
        from hk_common.ros import LOCKSTEP_QOS, BadMessage, check

        from .bag import BagWriter
        self.node = rclpy.create_node("hk_recorder", namespace=namespace)
        self.paradigm = paradigm
        self.malformed = 0
        self.last_step: dict[str, int] = {}
        topics = {f"{namespace}/{t}": "std_msgs/msg/Float64MultiArray" for t in TOPICS}
        topics["/clock"] = "rosgraph_msgs/msg/Clock"
        self.bag = BagWriter(bag_dir, topics)
        self.subs = []
        for name in TOPICS:
            full = f"{namespace}/{name}"

            def callback(raw, topic=name, full=full):
                self.bag.write(full, raw)          # the bag keeps everything that was on the wire
                try:
                    step, values = check(topic, decode(raw))
                except (BadMessage, CdrError):
                    self.malformed += 1
                    return
                self.last_step[topic] = max(step, self.last_step.get(topic, -1))
                if topic in TRACE_TOPICS:
                    on_message(topic, [step, *values])
            self.subs.append(self.node.create_subscription(Float64MultiArray, full, callback, LOCKSTEP_QOS,
                                                           raw=True))
        self.subs.append(self.node.create_subscription(Clock, "/clock", lambda raw: self.bag.write("/clock", raw),
                                                       10, raw=True))

    def expected(self) -> set[str]:
        """The topics the graph publishes in this paradigm."""
        return set(TOPICS) - ({"sensors_c", "motors_c", "h1_state", "b"} if self.paradigm == "m" else set())

    def unmatched(self) -> list[str]:
        """Topics the graph publishes in this paradigm whose publishers this recorder has not matched yet."""
        expected = self.expected()
        return sorted(t for t, sub in zip(TOPICS, self.subs) if t in expected and sub.get_publisher_count() == 0)

    def behind(self, step: int) -> list[str]:
        """The per-step topics (h1_state is periodic) whose message of ``step`` has not been recorded yet."""
        return sorted(t for t in self.expected() - {"h1_state"} if self.last_step.get(t, -1) < step)

    def matched(self) -> bool:
        return not self.unmatched()

    def close(self) -> None:
        self.bag.close()
        self.node.destroy_node()
