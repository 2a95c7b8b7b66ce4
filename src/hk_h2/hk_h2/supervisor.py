"""The graph supervisor: starts the nodes of a graph description, records every topic, watches the processes,
and writes the run directory. ``scripts/run_graph.py`` is its command line.

Isolation: the graph gets a ROS_DOMAIN_ID of its own (given, or the first free one from 100 up, held by a lock
file for the run) and discovery stays on localhost. Lock-step start: the supervisor calls the simulator's
``~/start`` once the DDS graph shows that no first message can be lost (hk_h2.readiness). The goals of the run are
counted by a referee of its own from the recorded poses (hk_h2.referee), whatever the H2 node reports.
"""
from __future__ import annotations

import fcntl
import fnmatch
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
from hk_common.discovery import configure_discovery
from hk_common.ros import TOPICS, make_executor

from .experiment import TRACE_COLUMNS, ExperimentConfig, window_stats, write_run_dir
from .goal_controller import PARADIGMS
from .node_runner import is_file_target
from .readiness import RECORDER, SETTLE_S, GraphView, problems
from .referee import GoalReferee

STOP_GRACE_S = 4.0
TRACE_TOPICS = ("pose", "wheel_velocities", "motor_commands", "b")   # what the trajectory needs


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
        # A .py file or an executable is found relative to the graph description's folder.
        here = Path(path).resolve().parent
        if spec.module and is_file_target(spec.module):
            spec.module = str(here / spec.module)
        if spec.executable and "/" in spec.executable:
            spec.executable = str(here / spec.executable)
        nodes.append(spec)
    names = [n.name for n in nodes]
    if len(set(names)) != len(names):
        raise ConfigError(f"{path}: node names must be unique, got {names}")
    return ns, nodes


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
                 steps: int | None = None, gui: bool = False, stall_timeout: float = 30.0,
                 wait_for: tuple[tuple[str, int], ...] = ()):
        self.cfg, self.run_dir = cfg, Path(run_dir)
        self.steps = cfg.steps if steps is None else min(steps, cfg.steps)
        self.gui = gui
        self.namespace, specs = load_graph(graph)
        self.graph_dir = Path(graph).resolve().parent     # on the node processes' Python path
        self.nodes = [n for n in specs if cfg.paradigm in n.paradigms]
        if composed and any(n.executable for n in self.nodes):
            raise ConfigError(f"{graph}: --composed needs Python modules, not executables")
        self.composed, self.stepping, self.realtime_factor = composed, stepping, realtime_factor
        self.domain_id, self.discovery_timeout = domain_id, discovery_timeout
        self.wait_for = wait_for        # (topic pattern, outside subscribers) pairs to wait for before the start
        for pattern, _ in wait_for:
            if not any(fnmatch.fnmatchcase(t, pattern) for t in TOPICS):
                raise ConfigError(f"--wait-for {pattern!r} matches no topic of the graph ({', '.join(TOPICS)})")
        self.progress = progress or (lambda line: None)
        self.procs: dict[str, subprocess.Popen] = {}
        self.rows: dict[int, dict] = {}
        self.newest = -1                # the highest step seen on any topic of the trajectory
        # Lock-step: a run that advances no step for this long has lost a message (or a node hangs): stop it.
        self.stall_timeout = stall_timeout
        # The goals are counted by a referee of the supervisor's own, from the poses (whatever H2 says of itself).
        self.referee = GoalReferee(cfg.h2, cfg.sim.control_dt)
        self.refereed = 0               # the next step whose pose the referee awaits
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
        configure_discovery()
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
            recorder = Recorder(self.namespace, self.run_dir / "bag", self.on_message)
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
        if self.cfg.paradigm != "m":
            doc["/**/hk_h1"]["ros__parameters"]["h1_state_out"] = str((self.run_dir / "h1_state.json").resolve())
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
            cmd = [sys.executable, "-m", "hk_h2.node_runner", n.module] if n.module else [n.executable]
            self.launch(n.name, cmd + self.node_args(n, params))

    def write_graph_info(self, domain_id: int) -> None:
        """graph.json: the domain and which process runs which node (for tools, and to test a dead node)."""
        info = {"domain_id": domain_id, "namespace": self.namespace, "supervisor_pid": os.getpid(),
                "pids": {name: proc.pid for name, proc in self.procs.items()}}
        (self.run_dir / "graph.json").write_text(json.dumps(info, indent=1))

    def launch(self, name: str, cmd: list[str]) -> None:
        log = open(self.run_dir / "logs" / f"{name}.log", "w")
        env = os.environ.copy()
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(self.graph_dir), env.get("PYTHONPATH")]))
        try:
            self.procs[name] = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                                start_new_session=True, env=env, preexec_fn=_die_with_parent)
        except OSError as err:          # an executable that is missing or not executable
            raise GraphError(f"cannot start node '{name}' ({' '.join(cmd[:1])}): {err.strerror}") from None
        finally:
            log.close()

    def check_processes(self) -> None:
        for name, proc in self.procs.items():
            code = proc.poll()
            if code is not None:
                tail = self.log_tail(name)
                raise GraphError(f"node '{name}' {exit_cause(code, tail)}; its last log lines:\n{tail}")

    def log_tail(self, name: str, lines: int = 12) -> str:
        try:
            text = (self.run_dir / "logs" / f"{name}.log").read_text(errors="replace").splitlines()
        except OSError:
            return "  (no log)"
        return "\n".join("  " + line for line in text[-lines:]) or "  (empty log)"

    def graph_view(self, node, recorder, reports: dict, client) -> GraphView:
        """The graph as this supervisor's participant sees it now (see hk_h2.readiness)."""
        ns = self.namespace
        view = GraphView(nodes={n for n, space in node.get_node_names_and_namespaces() if space == ns},
                         reports=reports, start_ready=client.service_is_ready())
        for t in TOPICS:
            full = f"{ns}/{t}"
            view.publishers[t] = [i.node_name for i in node.get_publishers_info_by_topic(full)]
            view.subscribers[t] = [i.node_name for i in node.get_subscriptions_info_by_topic(full)]
            view.recorder_matched[t] = recorder.matched_publishers(t)
        view.diagnostics = {i.node_name for i in node.get_publishers_info_by_topic("/diagnostics")
                            if i.node_namespace == ns}
        return view

    def wait_and_start(self, node, executor, recorder) -> None:
        """Start the simulator once the DDS graph says that no first message can be lost (hk_h2.readiness):
        lock-step would wait for a lost one forever."""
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
        ready_since = None
        while True:
            self.check_processes()
            self.spin(executor)
            view = self.graph_view(node, recorder, reports, client)
            missing = problems(view, expected, self.cfg.paradigm, TOPICS, self.wait_for)
            now = time.monotonic()
            if missing:
                ready_since = None
            elif ready_since is None:
                ready_since = now
            elif now - ready_since >= SETTLE_S:
                break
            if now > deadline:
                raise GraphError(f"the graph did not come up within {self.discovery_timeout:.0f} s; still waiting "
                                 f"for: {'; '.join(missing) or 'the graph to settle'}")
        node.destroy_subscription(sub)
        recorder.published = {t for t in TOPICS if view.publishers[t]}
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
        return row is not None and all(t in row for t in self.needed)

    @property
    def needed(self) -> tuple[str, ...]:
        return TRACE_TOPICS if self.cfg.paradigm != "m" else tuple(t for t in TRACE_TOPICS if t != "b")

    def report(self, t0: float) -> None:
        reached = self.referee.reached
        steps = max(self.newest, 0)
        sim_t = steps * self.cfg.sim.control_dt
        wall = time.perf_counter() - t0
        self.progress(f"t = {sim_t:7.1f} / {self.steps * self.cfg.sim.control_dt:.0f} s simulated, "
                      f"{sim_t / max(wall, 1e-9):5.1f}x real time, goals: normal {reached['normal']}, "
                      f"defect {reached['defect']}")

    def on_message(self, topic: str, data: list[float]) -> None:
        step = int(data[0])
        self.rows.setdefault(step, {})[topic] = data[1:]
        self.newest = max(self.newest, step)
        if topic == "pose" and step == self.refereed:     # one publisher, reliable: the poses come in step order
            self.referee.follow(step, data[2:4])
            self.rows[step]["goal"] = self.referee.task.active
            self.refereed += 1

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
            if r is None or not all(t in r for t in (*self.needed, "goal")):
                break
            pose, b = r["pose"], r.get("b", [1.0] * 4)
            rows.append([k, pose[0], pose[1], pose[2], pose[3], pose[4], pose[5], pose[6], *r["wheel_velocities"],
                         *r["motor_commands"], *b, r["goal"], pose[7], pose[8]])
        return np.array(rows, dtype=float).reshape(-1, len(TRACE_COLUMNS))

    def write_outputs(self, wall: float, complete: bool) -> dict:
        trace = self.trace()
        referee = GoalReferee(self.cfg.h2, self.cfg.sim.control_dt)     # the goals of exactly the traced steps
        for row in trace:
            referee.follow(int(row[0]), row[2:4])
        stepping_s = (self.ended or time.perf_counter()) - self.started if self.started else 0.0
        summary = {"paradigm": self.cfg.paradigm, "seed": self.cfg.seed, "complete": complete,
                   "steps": int(len(trace)), "simulated_s": float(len(trace) * self.cfg.sim.control_dt),
                   "wall_s": wall, "stepping_s": stepping_s,
                   "steps_per_s": len(trace) / stepping_s if stepping_s > 0 else 0.0, "rss_mb": self.rss_mb,
                   "graph": "composed" if self.composed else "processes", "stepping": self.stepping,
                   "goals_normal": referee.reached["normal"], "goals_defect": referee.reached["defect"],
                   "goals_outside_tests": referee.reached["other"]}
        summary.update(window_stats(self.cfg, trace))
        write_run_dir(self.run_dir, self.cfg, trace, summary, tables=None, write_config=False)
        return summary


def exit_cause(code: int, log_tail: str) -> str:
    """Why a node process ended before the run did, as far as its exit code and log tell."""
    if "No module named" in log_tail or "cannot import node module" in log_tail:
        return (f"could not start (exit code {code}): its module cannot be imported; modules are looked up on the "
                f"Python path and in the folder of the graph description")
    if code == 0:
        return ("exited before the run ended (exit code 0): a node must spin until it is shut down; a module whose "
                "main() returns at once, or that has neither main() nor NODE, ends like this")
    if code < 0:
        return f"died (killed by signal {-code})"
    return f"died (exit code {code})"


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

    def __init__(self, namespace: str, bag_dir: Path, on_message: Callable[[str, list[float]], None]):
        import rclpy
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import Float64MultiArray

        from hk_common.cdr import CdrError, decode
        from hk_common.ros import LOCKSTEP_QOS, BadMessage, check

        from .bag import BagWriter
        self.node = rclpy.create_node(RECORDER, namespace=namespace)
        self.malformed = 0
        self.last_step: dict[str, int] = {}
        topics = {f"{namespace}/{t}": "std_msgs/msg/Float64MultiArray" for t in TOPICS}
        topics["/clock"] = "rosgraph_msgs/msg/Clock"
        self.bag = BagWriter(bag_dir, topics)
        self.subs = []
        self.topic_index = {name: i for i, name in enumerate(TOPICS)}
        self.published: set[str] = set()            # the topics that had publishers when the run started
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

    def matched_publishers(self, topic: str) -> int:
        """How many publishers of ``topic`` (relative name) this recorder's subscription has matched."""
        return self.subs[self.topic_index[topic]].get_publisher_count()

    def behind(self, step: int) -> list[str]:
        """The per-step topics (h1_state is periodic) with a publisher whose message of ``step`` has not been
        recorded yet."""
        return sorted(t for t in self.published - {"h1_state"} if self.last_step.get(t, -1) < step)

    def close(self) -> None:
        self.bag.close()
        self.node.destroy_node()
