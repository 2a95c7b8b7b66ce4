"""The graph supervisor: starts the nodes of a graph description, records every topic, watches the processes,
and writes the run directory. ``scripts/run_graph.py`` is its command line. (It is longer than a module here
should be, about 570 lines, because it holds a run's life in order: its parts with a job of their own are modules
of their own: process_state, processes, readiness, recorder, foreign_watch, trajectory, results.)

The recorder: with one process per node it runs here and takes every topic over DDS, the trajectory as it comes;
in a composed graph it runs in the container, where every message reaches it in-process (hk_common.intra), and
this supervisor follows the run from the recorder's /diagnostics and reads the trajectory from the bag at the end.

Isolation: the graph gets a ROS_DOMAIN_ID of its own (given, or the first free one from 100 up, held by a lock
file for the run) and discovery stays on localhost. Lock-step start: the supervisor calls the simulator's
``~/start`` once the DDS graph shows that no first message can be lost (hk_bringup.readiness). The goals of the
run are the task referee's (the task topic, from the simulator's node), whatever the H2 node reports of itself.
"""
from __future__ import annotations

import fnmatch
import json
import os
import secrets
import signal
import sys
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path

import yaml

from hk_common.config import ConfigError
from hk_common.discovery import DISCOVERY_VARIABLES, configure_discovery
from hk_common.node_params import NodeParams
from hk_common.paradigms import PARADIGMS
from hk_common.schedule import Schedule
from hk_common.spin import make_executor
from hk_common.topics import LATCHED_TOPICS, STAMPED_EVERY_STEP, STANDARD_TOPICS, reader
from hk_sim.config import SimNodeParams
from hk_view.scene import SceneBuilder
from hk_view.serving import VIEWER, check_port

from .bag import BagError, read_bag
from .foreign_watch import ForeignWatch
from .graph import (
    ROLES,
    NodeSpec,
    check_sources,
    declared_parameters,
    dump_graph,
    is_stock,
    keep_user_modules,
    load_graph,
    node_args,
    provenance,
)
from .params import ExperimentConfig, check_declared
from .process_state import kept
from .processes import DomainLock, GraphError, NodeProcesses
from .readiness import RECORDER, SETTLE_S, GraphView, problems
from .recorder import (
    CLOCK,
    PARAMETER_EVENTS,
    PERIODIC,
    TRACE_TOPICS,
    Recorder,
    count_clock,
    decoded,
    parameter_changes,
    parse_report,
    recorded_through,
    view_step,
)
from .results import summarize, write_run_dir, write_urdf
from .robot_side import BRIDGE, RobotSide
from .trajectory import Trajectory

RECENT_S = 6.0          # the progress line's current rate: simulated over wall-clock time in about these seconds
# How often the run's loop looks at the run's progress: with one process per node the recorder here takes some 13
# messages a step, one an executor round, and a look after each cost the step's CPU more than the recording did.
# (rclpy's events executor spins on the CPU for a timeout under a few ms: the loop waits no shorter.)
LOOK_S = 0.005


class RecentRate:
    """Simulated seconds per wall-clock second over the last ``span`` wall-clock seconds of progress reports."""

    def __init__(self, span: float):
        self.span = span
        self.points: deque[tuple[float, float]] = deque()      # (wall, simulated) of each report

    def add(self, wall: float, simulated: float) -> float:
        """Note a report; the rate since the oldest one within the span (since the start before there is one)."""
        points = self.points
        points.append((wall, simulated))
        while len(points) > 2 and wall - points[1][0] >= self.span:
            points.popleft()
        w0, s0 = points[0] if len(points) > 1 else (0.0, 0.0)
        return (simulated - s0) / max(wall - w0, 1e-9)

__all__ = ["GraphError", "Supervisor"]


_PARTITION: list[str] = []


def run_partition() -> str:
    """The DDS partition of the runs this process supervises: one for all of them, since Fast DDS reads its
    profile once per process (a second run in the same process keeps the first one's readers' partition)."""
    if not _PARTITION:
        _PARTITION.append(f"hkrun-{os.getpid()}-{secrets.token_hex(6)}")
    return _PARTITION[0]


class Supervisor:
    def __init__(self, cfg: ExperimentConfig, run_dir: Path, graph: Path, composed: bool = False,
                 stepping: str = "lockstep", realtime_factor: float = 1.0, domain_id: int | None = None,
                 discovery_timeout: float = 30.0, progress: Callable[[str], None] | None = None,
                 steps: int | None = None, gui: bool = False, stall_timeout: float = 30.0,
                 wait_for: tuple[tuple[str, int], ...] = (), viewer: tuple[str, int] | None = None,
                 figure: bool = True, without: tuple[str, ...] = ()):
        self.cfg, self.run_dir = cfg, Path(run_dir)
        self.without = without          # guarantees left out, for measuring their cost (hk_bringup.without)
        self.figure = figure            # trace.png at the end (about a second of matplotlib)
        self.viewer = viewer            # (host, port) of the live view in Foxglove (hk_view), or None
        if viewer is not None:
            check_port(*viewer)
        self.steps = cfg.steps if steps is None else min(steps, cfg.steps)
        self.gui = gui
        self.namespace, specs = load_graph(graph)
        graph_dir = Path(graph).resolve().parent          # on the node processes' Python path
        self.paradigm = PARADIGMS[cfg.paradigm]
        # The framework's nodes (pre, H1, post) run only in the paradigms that use it.
        self.nodes = [n for n in specs if self.paradigm.framework or not n.framework]
        self.graph_specs, self.graph_dir = specs, graph_dir
        check_sources(graph, self.nodes)
        for n in self.nodes:
            if n.params and not is_stock(n):
                check_declared(n.params, declared_parameters(n, graph_dir), f"{graph}: node {n.name}: params")
        self.provenance = [provenance(n, graph_dir) for n in self.nodes]
        if composed and any(n.executable for n in self.nodes):
            raise ConfigError(f"{graph}: --composed needs Python modules, not executables")
        # A robot in the simulator's place keeps its own time: the graph steps in real time on its clock, which the
        # robot (or its simulator) publishes from outside the run, so /clock is not kept to the run's partition.
        self.robot = any(n.module in ROLES for n in self.nodes)
        if self.robot and stepping != "realtime":
            raise ConfigError(f"{graph}: the graph steers a robot, which keeps its own time: run it with --realtime")
        self.composed, self.stepping, self.realtime_factor = composed, stepping, realtime_factor
        self.domain_id, self.discovery_timeout = domain_id, discovery_timeout
        self.topics = cfg.topics
        self.wait_for = wait_for        # (topic pattern, outside subscribers) pairs to wait for before the start
        for pattern, _ in wait_for:
            if not any(fnmatch.fnmatchcase(t, pattern) for t in self.topics):
                raise ConfigError(f"--wait-for {pattern!r} matches no topic of the graph ({', '.join(self.topics)})")
        self.progress = progress or (lambda line: None)
        self.processes = NodeProcesses(self.run_dir / "logs", graph_dir)
        self.trajectory = Trajectory(cfg, self.steps, self.paradigm.h2_output == "b")
        self.recent = RecentRate(RECENT_S)
        # Lock-step: a run that advances no step for this long has lost a message (or a node hangs): stop it.
        self.stall_timeout = stall_timeout
        self.schedule = Schedule(cfg.task, cfg.sim.control_dt)
        self.started = self.ended = None
        self.rss_mb = {}
        self.cpu_s = {}                        # CPU s from the start to the end of the steps: each process
        self.published: set[str] = set()       # the topics that had publishers when the run started
        self.publishers_of: dict[str, list[str]] = {}   # topic -> the nodes that published it then
        self.reports: dict[str, dict] = {}     # node -> its latest /diagnostics values
        self.parameter_changes: list[dict] = []   # composed: read from the bag at the end
        self.run_id, self.isolated = "", False
        own = {f"{self.namespace}/{n}" for n in [*(n.name for n in self.nodes), RECORDER, VIEWER, "hk_supervisor"]}
        self.foreign = ForeignWatch([f"{self.namespace}/{t}" for t in self.topics], own, self.run_dir, CLOCK,
                                    self.progress)
        self.rcl_node = None
        self.recorder = None                   # here, with one process per node
        self.robot_side = None                 # with a robot: its bridge's lifecycle, and zero if the bridge dies

    # -- the run -----------------------------------------------------------------------------------------------
    def _note_signal(self, signum, frame) -> None:
        self.stop_signal = signum

    def spin(self, executor, timeout: float = 0.05) -> None:
        """One round of the executor; a SIGINT or SIGTERM noted meanwhile ends the run here."""
        executor.spin_once(timeout_sec=timeout)
        if self.stop_signal is not None:
            raise KeyboardInterrupt
        if self.recorder is not None and self.recorder.error is not None:
            raise self.recorder.error           # the bag could not be written (run_graph.py says which file)

    def run(self) -> dict:
        """The run, start to outputs; the process's environment and signal handlers are as before after it."""
        with kept(("ROS_DOMAIN_ID", *DISCOVERY_VARIABLES)):
            return self._run()

    def _run(self) -> dict:
        lock = DomainLock(self.domain_id, self.run_dir)
        os.environ["ROS_DOMAIN_ID"] = str(lock.domain_id)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        (self.run_dir / "logs").mkdir(exist_ok=True)
        # The run's own DDS partition: only the graph's traffic reaches its nodes, recorder and supervisor.
        self.run_id = "" if "partition" in self.without else run_partition()
        isolated = configure_discovery(partition=self.run_id or None, profile_dir=self.run_dir, topics=[
            *(f"{self.namespace}/{t}" for t in self.topics), *(() if self.robot else (CLOCK,)), PARAMETER_EVENTS,
            "/diagnostics"])
        self.isolated = isolated is not None
        if "partition" in self.without:
            self.progress("warning: --without partition: publishers outside the graph reach the run")
        elif not self.isolated:
            self.progress("warning: your own Fast DDS profile file is in force, so the run is not kept apart from "
                          "publishers outside the graph")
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
        node = executor = viewer = None
        t0 = time.perf_counter()
        complete = False
        try:
            self.start_processes(params)
            self.write_graph_info(lock.domain_id)
            node = self.rcl_node = rclpy.create_node("hk_supervisor" if self.composed else RECORDER,
                                                     namespace=self.namespace)
            executor = make_executor()
            executor.add_node(node)
            if self.robot:
                self.robot_side = RobotSide(node, self.cfg.stand_ins[BRIDGE], self.namespace)
            if not self.composed:
                if self.viewer is not None:          # beside the recorder, which feeds it: no subscriber more
                    viewer = self.start_viewer(params)
                    executor.add_node(viewer)
                self.recorder = Recorder(node, self.run_dir / "bag", self.topics, self.trajectory.take,
                                         self.cfg.sim.control_dt, SceneBuilder(self.cfg.sim, self.cfg.task),
                                         tap=viewer.feed if viewer is not None else None,
                                         parameter_events="parameter_events" not in self.without)
            self.wait_and_start(node, executor)
            self.started = time.perf_counter()
            self.cpu_s = self.cpu_so_far()      # (at the start; the steps' own at the end)
            self.progress(f"graph up on ROS_DOMAIN_ID {lock.domain_id}: "
                          f"{', '.join(self.processes.procs)} ({'composed' if self.composed else 'one process each'})")
            if self.viewer is not None:
                robot = self.cfg.sim.robot
                layout = "docs/foxglove_layout.json" if robot == "nimm4" else \
                    f".venv/bin/python -m hk_view.layout --robot {robot} FILE"
                self.progress(f"live view: in Foxglove, Open connection > Foxglove WebSocket > "
                              f"ws://{self.viewer[0]}:{self.viewer[1]} (layout: {layout})")
            complete = self.watch(executor, t0)
        finally:
            if self.robot_side is not None:      # (a robot's wheels stop first, whether the bridge is alive or not)
                self.robot_side.stop(lambda: executor.spin_once(timeout_sec=0.02), self.bridge_alive())
            self.processes.stop(first=BRIDGE if self.robot else None)
            if self.recorder is not None:
                self.finish_recording(executor)
                self.recorder.close()
            elif self.started is not None:
                self.read_recording()
            self.foreign.count()
            if viewer is not None:
                viewer.close()
                viewer.destroy_node()
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
            lock.release()
            summary = self.write_outputs(time.perf_counter() - t0, complete)
        return summary

    def write_params(self) -> Path:
        """The complete configuration, plus what this run sets on the nodes, as the nodes' parameters file; the
        users' nodes copied in (graph.keep_user_modules) and the graph file that runs them."""
        original = {p["name"]: p["file"] for p in self.provenance}
        keep_user_modules(self.graph_specs, self.graph_dir, self.run_dir)
        self.provenance = [provenance(n, self.graph_dir) for n in self.nodes]
        for p in self.provenance:
            if p["file"] != original[p["name"]]:
                p["copied_from"] = original[p["name"]]
        doc = self.cfg.to_params()
        doc["/**"]["ros__parameters"]["stepping"] = self.stepping
        doc["/**/hk_sim"]["ros__parameters"]["max_steps"] = self.steps
        if not self.robot:                   # (a robot keeps its own pace and has no window)
            doc["/**/hk_sim"]["ros__parameters"].update(realtime_factor=self.realtime_factor, gui=self.gui)
        if "views" in self.without and not self.robot:
            doc["/**/hk_sim"]["ros__parameters"]["standard_views"] = False
        doc["/**/hk_h2"]["ros__parameters"]["q_table_out"] = str((self.run_dir / "q_tables.json").resolve())
        if self.paradigm.framework:
            doc["/**/hk_h1"]["ros__parameters"]["h1_state_out"] = str((self.run_dir / "h1_state.json").resolve())
        path = self.run_dir / "config.yaml"
        path.write_text(yaml.safe_dump(doc, sort_keys=False))
        if any(n.get("module") == "hk_sim.node" for n in self.provenance):
            write_urdf(self.run_dir, self.cfg.sim)       # (a robot of the user's describes itself)
        dump_graph(self.run_dir / "graph.yaml", self.namespace, self.graph_specs)     # (for --rerun)
        if self.viewer is not None:      # the viewer draws the simulator's arena; the task it has from /**
            host, port = self.viewer
            viewer = {**doc["/**/hk_sim"]["ros__parameters"], "host": host, "port": port,
                      "learn_topic": bool(self.cfg.learning_hold)}
            for key in SimNodeParams.__dataclass_fields__.keys() - NodeParams.__dataclass_fields__.keys():
                viewer.pop(key, None)
            (self.run_dir / "viewer.yaml").write_text(yaml.safe_dump({f"/**/{VIEWER}": {"ros__parameters": viewer}},
                                                                     sort_keys=False))
        return path

    def viewer_args(self, params: Path) -> list[str]:
        """The ROS arguments of the live viewer's node (it runs beside the recorder, fed by it)."""
        return node_args(NodeSpec(VIEWER, "hk_view.node"), self.namespace, params) + [
            "--params-file", str(self.run_dir / "viewer.yaml")]

    def start_processes(self, params: Path) -> None:
        if self.composed:
            spec_file = self.run_dir / "composed.json"
            recorder = {"namespace": self.namespace, "bag": str(self.run_dir / "bag"), "config": str(params.resolve()),
                        "parameter_events": "parameter_events" not in self.without}
            nodes = [{"module": n.module, "cli_args": node_args(n, self.namespace, params)} for n in self.nodes]
            spec = {"nodes": nodes, "recorder": recorder}
            if self.viewer is not None:
                spec["viewer"] = {"cli_args": self.viewer_args(params)}
            spec_file.write_text(json.dumps(spec, indent=1))
            self.processes.launch("container", [sys.executable, "-m", "hk_bringup.container", str(spec_file)])
            return
        for n in self.nodes:
            cmd = [sys.executable, "-m", "hk_bringup.node_runner", n.module] if n.module else [n.executable]
            self.processes.launch(n.name, cmd + node_args(n, self.namespace, params))

    def start_viewer(self, params: Path):
        from hk_view.node import ViewerNode
        try:
            return ViewerNode(fed=True, cli_args=self.viewer_args(params))
        except SystemExit as err:           # (the port was free when checked, and taken since)
            raise GraphError(str(err)) from None

    def write_graph_info(self, domain_id: int) -> None:
        """graph.json: the domain and which process runs which node (for tools, and to test a dead node)."""
        info = {"domain_id": domain_id, "namespace": self.namespace, "supervisor_pid": os.getpid(),
                "run_id": self.run_id, "isolated": self.isolated,
                "nodes": [n.name for n in self.nodes] + [RECORDER] + ([VIEWER] if self.viewer else []),
                "topics": [f"{self.namespace}/{t}" for t in self.topics] + ["/clock"], "pids": self.processes.pids,
                "node_sources": self.provenance}
        (self.run_dir / "graph.json").write_text(json.dumps(info, indent=1))

    def graph_view(self, node, client) -> GraphView:
        """The graph as this supervisor's participant sees it now (see hk_bringup.readiness)."""
        ns = self.namespace
        view = GraphView(nodes={n for n, space in node.get_node_names_and_namespaces() if space == ns},
                         reports=self.reports, start_ready=client.service_is_ready())
        matched = parse_report(self.reports.get(RECORDER, {}))[1]
        own = {n.name for n in self.nodes}
        # (/parameter_events too: a change made before the recorder has matched a node's events is not recorded)
        events = () if "parameter_events" in self.without else (PARAMETER_EVENTS,)
        for t in [*self.topics, *STANDARD_TOPICS, CLOCK, *events]:
            full = t if t.startswith("/") else f"{ns}/{t}"
            # Only the graph's own publishers: a foreign one (ForeignWatch) never matches the recorder, whose
            # reader sits in the run's partition, and must not hold the start.
            view.publishers[t] = [i.node_name for i in node.get_publishers_info_by_topic(full)
                                  if i.node_name in own and i.node_namespace == ns]
            view.subscribers[t] = [i.node_name for i in node.get_subscriptions_info_by_topic(full)]
            view.recorder_matched[t] = (self.recorder.matched_publishers(t) if self.recorder
                                        else matched.get(t, 0))
        view.diagnostics = {i.node_name for i in node.get_publishers_info_by_topic("/diagnostics")
                            if i.node_namespace == ns}
        return view

    def on_diagnostics(self, msg) -> None:
        for st in msg.status:
            ns, _, name = st.name.rpartition("/")
            if ns == self.namespace:
                self.reports[name] = {kv.key: kv.value for kv in st.values}

    def wait_and_start(self, node, executor) -> None:
        """Start the simulator once the DDS graph says that no first message can be lost (hk_bringup.readiness):
        lock-step would wait for a lost one forever. (/diagnostics stays subscribed: in a composed graph it is
        how the recorder tells how far the run has come.)"""
        from diagnostic_msgs.msg import DiagnosticArray
        from std_srvs.srv import Trigger
        expected = {n.name for n in self.nodes} | ({VIEWER} if self.viewer else set())
        node.create_subscription(DiagnosticArray, "/diagnostics", self.on_diagnostics, 50)
        deadline = time.monotonic() + self.discovery_timeout
        client = node.create_client(Trigger, f"{self.namespace}/hk_sim/start")
        ready_since = None
        while True:
            self.processes.check()
            self.spin(executor)
            view = self.graph_view(node, client)
            missing = problems(view, expected, self.cfg.paradigm, self.topics, self.wait_for)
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
        self.publishers_of = {t: list(names) for t, names in view.publishers.items()
                              if names and t != PARAMETER_EVENTS}       # (the steps' topics)
        self.published = set(self.publishers_of)
        def turn() -> None:
            self.processes.check()
            self.spin(executor)
        if self.robot_side is not None:
            self.robot_side.activate(turn, deadline + 10)
        future = client.call_async(Trigger.Request())
        while not future.done():
            if time.monotonic() > deadline + 10:
                raise GraphError("hk_sim did not answer its start request")
            turn()
        if not future.result().success:
            raise GraphError(f"hk_sim refused to start: {future.result().message}")

    def last_steps(self) -> dict[str, int]:
        """The newest step recorded on each topic: by the recorder here, or as the container's recorder reports."""
        if self.recorder is not None:
            return self.recorder.last_step
        return parse_report(self.reports.get(RECORDER, {}))[0]

    def watch(self, executor, t0: float) -> bool:
        last_step, traj = self.steps - 1, self.trajectory
        lockstep = self.stepping == "lockstep"
        next_report = next_check = time.monotonic() + 2.0
        if self.robot:                  # a robot's wheels stop as soon as a node of the graph is found dead
            next_check = 0.0
        last_pose_at = None
        progress, progress_at = -1, time.monotonic()
        next_look, skipped = 0.0, False
        while True:
            self.spin(executor, LOOK_S if skipped else 0.05)
            skipped = time.monotonic() < next_look
            if skipped:
                continue
            next_look = time.monotonic() + LOOK_S
            steps = self.last_steps()
            # (a clock counts its messages, which a robot's own clock sends at its own rate, not one a step)
            traj.newest = max(traj.newest, max((v for t, v in steps.items() if t != CLOCK), default=-1))
            # Topics arrive in any order: the run is over when the last step is recorded on every topic.
            if lockstep and recorded_through(steps, self.published) >= last_step:
                break
            # Lock-step advances every topic together; in real time the simulator steps on its own, so there the
            # run advances only as far as every topic does (a hung H1 stops its commands, not the clock).
            now_at = traj.newest if lockstep else recorded_through(steps, self.published)
            if now_at != progress:
                progress, progress_at = now_at, time.monotonic()
            elif time.monotonic() - progress_at > self.stall_after(lockstep):
                raise GraphError(self.stall_message(steps, progress))
            if not lockstep and steps.get("pose", -1) >= last_step:
                # Real time pairs nothing by step: once the simulator has stopped, give the rest a second.
                last_pose_at = last_pose_at or time.monotonic()
                if time.monotonic() - last_pose_at > 1.0:
                    break
            now = time.monotonic()
            if now >= next_check:            # a dead node is noticed within half a second (a robot's: at once)
                self.processes.check()
                next_check = now + (0.0 if self.robot else 0.5)
            if now >= next_report:
                next_report = now + 2.0
                self.foreign.note(self.rcl_node)
                self.report(t0)
        self.ended = time.perf_counter()
        self.cpu_s = {name: s - self.cpu_s.get(name, 0.0) for name, s in self.cpu_so_far().items()}
        import psutil
        self.rss_mb = {"nodes": self.processes.rss_mb(), "supervisor": psutil.Process().memory_info().rss / 2 ** 20}
        return True

    def bridge_alive(self) -> bool:
        """Whether the process that runs the robot bridge (its own, or the container) is still running."""
        proc = self.processes.procs.get("container" if self.composed else BRIDGE)
        return proc is not None and proc.poll() is None

    def cpu_so_far(self) -> dict[str, float]:
        """The CPU time each process of the run has used, in s: each node's (or the container's), this one's."""
        return {**self.processes.cpu_s(), "supervisor": time.process_time()}

    def stall_after(self, lockstep: bool) -> float:
        """Seconds without progress that make a stall: --stall-timeout, and in real time at least three control
        steps at the simulator's pace (realtime_factor, as it may have been changed during the run)."""
        if lockstep:
            return self.stall_timeout
        factor = self.realtime_factor
        for change in (self.recorder.parameter_changes if self.recorder is not None else ()):
            if change["parameter"] == "realtime_factor" and change["node"].endswith("/hk_sim"):
                factor = change["value"]
        return max(self.stall_timeout, 3 * self.cfg.sim.control_dt / factor)

    def stall_message(self, steps: dict[str, int], progress: int) -> str:
        """What a lock-step run that stopped advancing waits for: the topics furthest behind, the nodes that
        publish them, the last step of every topic, and the messages the nodes refused (a wrong step, say)."""
        topics = sorted(self.published - set(LATCHED_TOPICS))      # (sent on a change, no step)
        behind = recorded_through(steps, self.published)
        waiting = [f"{t} of step {behind + 1} (from {', '.join(self.publishers_of.get(t, ['?']))})"
                   for t in sorted(self.published - PERIODIC) if steps.get(t, -1) == behind]
        refused = [f"{node} {r['rejected_messages']} (last: {r.get('last_rejection', '')})"
                   for node, r in sorted(self.reports.items()) if r.get("rejected_messages", "0") not in ("", "0")]
        return (f"no progress for {self.stall_timeout:g} s at step {progress}: waiting for {'; '.join(waiting)}; "
                f"last step per topic: {', '.join(f'{t} {steps.get(t, -1)}' for t in topics)}"
                + (f"; refused messages: {'; '.join(refused)}" if refused else "")
                + "; see the nodes' logs (logs/) and /diagnostics")

    def finish_recording(self, executor) -> None:
        """With the nodes stopped, take what is still queued for the recorder; in lock-step the trace then ends at
        the last step the bag holds whole (an interrupt can land between one topic's message and another's)."""
        deadline = time.monotonic() + 1.0
        last = len(self.trajectory.trace()) - 1
        while (executor is not None and recorded_through(self.recorder.last_step, self.published) < last
               and time.monotonic() < deadline):
            executor.spin_once(timeout_sec=0.05)
        if self.stepping == "lockstep" and self.published:
            self.trajectory.recorded_through = recorded_through(self.recorder.last_step, self.published)

    def read_recording(self) -> None:
        """Composed: the trajectory from the bag that the container's recorder closed (or, if the container was
        killed before it could, from what the bag holds up to its last whole chunk)."""
        bag = self.run_dir / "bag"
        try:
            try:
                messages = list(read_bag(bag))
            except BagError:
                messages = list(read_bag(bag, recover=True))
        except BagError as err:
            self.progress(f"no trajectory: {err}")
            return
        last_steps: dict[str, int] = {}
        prefix = f"{self.namespace}/"
        for full, _, raw in messages:
            if full == CLOCK:
                last_steps[CLOCK] = count_clock(last_steps)
            elif full == PARAMETER_EVENTS:        # from the step after the newest pose recorded before it
                self.parameter_changes += [{**c, "step": last_steps.get("pose", -1) + 1}
                                           for c in parameter_changes(raw, self.namespace)]
            topic = full[len(prefix):] if full.startswith(prefix) else None
            if topic in STAMPED_EVERY_STEP:
                step = view_step(topic, raw, self.cfg.sim.control_dt * 1e9)
                if step is not None:
                    last_steps[topic] = max(step, last_steps.get(topic, -1))
                continue
            message = decoded(reader(topic, self.topics[topic]), raw) if topic in self.topics else None
            if message is None:
                continue
            last_steps[topic] = max(message[0], last_steps.get(topic, -1))
            if topic in TRACE_TOPICS:
                self.trajectory.take(topic, message)
        if self.stepping == "lockstep" and self.published:
            self.trajectory.recorded_through = recorded_through(last_steps, self.published)

    def report(self, t0: float) -> None:
        if self.recorder is None:
            self.trajectory.note_task(parse_report(self.reports.get(RECORDER, {}))[2])
        steps = max(self.trajectory.newest, 0)
        sim_t = steps * self.cfg.sim.control_dt
        wall = time.perf_counter() - t0
        goals = [f"{'normal' if w == 'normal' else 'defective'} test {self.trajectory.reached[w]}"
                 for w, seen in self.schedule.coverage(steps + 1).items() if seen != "not reached"]
        now = self.recent.add(wall, sim_t)
        late = self.late_commands()
        # (on a robot the pace is the robot's: only the chain's own speed can help)
        remedy = "the chain answers slower than the robot's control period" if self.robot else "lower --factor"
        defect = self.robot and 0 <= self.cfg.sim.defect_time <= sim_t
        self.progress(f"t = {sim_t:7.1f} / {self.steps * self.cfg.sim.control_dt:.0f} s "
                      f"{'on the robot' if self.robot else 'simulated'} ({self.schedule.stage(steps)}"
                      f"{', the defect in force' if defect else ''}), {now:5.1f}x real time now, "
                      f"{sim_t / max(wall, 1e-9):.1f}x on average"
                      + (f" (behind: {late} late commands held over, {late / max(steps, 1):.0%} of the steps; "
                         f"{remedy})" if late else "")
                      + (f", goals: {', '.join(goals)}" if goals else ""))

    def late_commands(self) -> int | None:
        """How many control steps of a real-time run went by with the last command held over because the step's
        own came late (hk_sim's count on /diagnostics); None in lock-step, where no step goes without its own."""
        if self.stepping != "realtime":
            return None
        try:
            return int(self.reports.get("hk_sim", {}).get("late_commands", 0))
        except ValueError:
            return 0

    # -- outputs -----------------------------------------------------------------------------------------------
    def write_outputs(self, wall: float | None, complete: bool, **extra) -> dict:
        trace = self.trajectory.trace()
        stepping_s = (self.ended or time.perf_counter()) - self.started if self.started else 0.0
        changes = self.recorder.parameter_changes if self.recorder is not None else self.parameter_changes
        summary = summarize(self.cfg, trace, wall, complete, "composed" if self.composed else "processes",
                            stepping_s=stepping_s, steps_per_s=len(trace) / stepping_s if stepping_s > 0 else 0.0,
                            rss_mb=self.rss_mb, cpu_s=self.cpu_s if self.ended else {}, stepping=self.stepping,
                            # config.yaml is the run's start; what changed while it ran is here (and in the bag)
                            changed_while_running=bool(changes),
                            parameter_changes=changes, node_sources=self.provenance,
                            isolated=self.isolated, foreign_publishers=self.foreign.publishers,
                            foreign_messages=self.foreign.messages,
                            swapped=[n["name"] for n in self.provenance if not n["stock"]],
                            late_commands=self.late_commands(), without=list(self.without), **extra)
        write_run_dir(self.run_dir, self.cfg, trace, summary, tables=None, write_config=False, figure=self.figure,
                      swapped={n["name"]: Path(n.get("module") or n.get("executable")).name
                               for n in self.provenance if not n["stock"]})
        return summary
