"""The graph a verb reads: an rclpy node in the graph's domain that waits until the graph is whole, calls services
and subscribes; and how the command line points at a graph (a run directory, a domain id, the one running)."""
from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

from hk_common.config import nearest
from hk_common.discovery import configure_discovery
from hk_common.msg_definitions import message_class
from hk_common.service_call import ServiceTimeout, call_idempotent

from ..processes import running_graphs
from ..rundir import interrupted, interrupted_message

# How long an answer must stay the same to count as the whole graph: short when the run's graph.json says what
# to expect (it is all there), longer when nothing says.
SETTLE_EXPECTED_S, SETTLE_UNKNOWN_S = 0.1, 1.0
NAME = "hkros2_cli"
CHECK_GONE_S = 1.0          # how often a verb that waits looks whether its graph is still there


class Graph:
    def __init__(self, domain_id: int, timeout: float, expected: dict[str, set[str]] | None = None,
                 run_dir: Path | None = None):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        configure_discovery()
        rclpy.init(domain_id=domain_id)
        self.node = rclpy.create_node(NAME)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.timeout, self.expected, self.domain_id = timeout, expected or {}, domain_id
        self.run_dir, self.seen_nodes, self.checked = run_dir, False, time.monotonic()

    def nodes(self) -> set[str]:
        return {f"{ns.rstrip('/')}/{name}" for name, ns in self.node.get_node_names_and_namespaces() if name != NAME}

    def topics(self) -> set[str]:
        return {name for name, _ in self.node.get_topic_names_and_types()}

    def wait_for_graph(self, *what: str) -> None:
        """Spin until the graph's nodes and/or topics (``what``; default the nodes) are discovered: all that the
        run names, or, with no run to say, until they stop changing (one settling time for all of them); warn on
        the timeout (under load discovery can take seconds)."""
        what = what or ("nodes",)
        looks = {"nodes": self.nodes, "topics": self.topics}
        expected = {w: self.expected.get(w, set()) for w in what}
        end = time.monotonic() + self.timeout
        settle = SETTLE_EXPECTED_S if all(expected.values()) else SETTLE_UNKNOWN_S
        last, since = None, time.monotonic()
        while time.monotonic() < end:
            self.spin(0.01)
            now = {w: looks[w]() for w in what}
            if now != last:
                last, since = now, time.monotonic()
            if all(expected[w] <= now[w] if expected[w] else now[w] for w in what) \
                    and time.monotonic() - since >= settle:
                return
        for w in what:
            found = looks[w]()
            if expected[w] and not expected[w] <= found:
                print(f"warning: {len(expected[w] & found)} of the run's {len(expected[w])} {w} discovered within "
                      f"{self.timeout:g} s (missing: {', '.join(sorted(expected[w] - found))}); raise --timeout on "
                      f"a busy machine", file=sys.stderr)
            elif not found:
                print(f"warning: no {w} discovered in ROS domain {self.domain_id} within {self.timeout:g} s",
                      file=sys.stderr)

    def known_node(self, node: str) -> None:
        """SystemExit as ros2 param says it, once the graph is known, if it has no such node."""
        self.wait_for_graph()
        if node not in self.nodes():
            raise SystemExit(f"Node not found{nearest([node], self.nodes())}")

    def parameter_names(self, node: str) -> list[str]:
        from rcl_interfaces.srv import ListParameters
        return list(self.call(ListParameters, f"{node}/list_parameters", ListParameters.Request()).result.names)

    def gone(self) -> str | None:
        """Why the graph this verb was started against is no longer there (its run ended, or every node of the
        domain is gone), or None while it is."""
        if self.run_dir is not None:
            if (self.domain_id, str(Path(self.run_dir).resolve())) not in running_graphs():
                return f"the run of {self.run_dir} has ended"
            return None
        nodes = self.nodes()
        self.seen_nodes = self.seen_nodes or bool(nodes)
        return f"every node of ROS domain {self.domain_id} is gone" if self.seen_nodes and not nodes else None

    def wait(self, waiting_for: str) -> None:
        """One turn of a verb's wait; SystemExit (exit 1, one line) once its graph is gone."""
        self.executor.spin_once(timeout_sec=0.1)
        if time.monotonic() - self.checked >= CHECK_GONE_S:
            self.checked = time.monotonic()
            why = self.gone()
            if why is not None:
                raise SystemExit(f"{why}: stopped waiting for {waiting_for}")

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)

    def call(self, srv_type, name, request):
        try:
            return call_idempotent(self.node.create_client(srv_type, name), request,
                                   lambda s: self.executor.spin_once(timeout_sec=s), self.timeout)
        except ServiceTimeout as e:
            raise SystemExit(str(e)) from None

    def published_type(self, topic: str) -> str:
        """The topic's type, once it has one: as ros2's echo and hz do, say so and wait while it has none."""
        types = dict(self.node.get_topic_names_and_types()).get(topic)
        if not types:
            self.wait_for_graph("topics")
            types = dict(self.node.get_topic_names_and_types()).get(topic)
        known = self.expected.get("topics")
        if not types and known and topic not in known:       # (--run: the run says which topics it has)
            names = known | self.topics()
            same = sorted(t for t in names if t.rsplit("/", 1)[-1] == topic.rsplit("/", 1)[-1])   # (b: /hk/b)
            raise SystemExit(f"topic [{topic}] is not published, and the run of {self.run_dir} has no such topic"
                             + (f" (did you mean '{same[0]}'?)" if same else nearest([topic], names)))
        if not types:
            print(f"WARNING: topic [{topic}] does not appear to be published yet"
                  f"{nearest([topic], self.topics())}", flush=True)
        while not types:
            self.wait(f"{topic} to be published")
            types = dict(self.node.get_topic_names_and_types()).get(topic)
        return types[0]

    def subscribe(self, topic: str, callback):
        """A subscription that matches any publisher: best effort, as ros2's echo and hz take a topic whose
        writers they do not know (a best-effort reader matches reliable writers too)."""
        from rclpy.qos import qos_profile_sensor_data
        self.node.create_subscription(message_class(self.published_type(topic)), topic, callback,
                                      qos_profile_sensor_data)


def find_graph(args) -> tuple[int, dict[str, set[str]] | None, Path | None]:
    """(domain id, the nodes the run names, if known, and its run directory, if known) of the graph the arguments
    point at; SystemExit with the reason (and the running graphs to pick from) when they point at none."""
    if args.run is not None:
        return (*run_graph_info(args.run), args.run)
    if args.domain_id is not None:
        return args.domain_id, None, None
    if "ROS_DOMAIN_ID" in os.environ:
        return int(os.environ["ROS_DOMAIN_ID"]), None, None
    graphs = running_graphs()
    if len(graphs) == 1:
        domain, run_dir = graphs[0]
        print(f"(the graph running in ROS domain {domain}: {run_dir})", file=sys.stderr)
        if (Path(run_dir) / "graph.json").exists():
            return (*run_graph_info(Path(run_dir)), Path(run_dir))
        return domain, None, Path(run_dir)
    if not graphs:
        raise SystemExit("no graph of run_graph.py is running on this machine (none holds a domain lock); start "
                         "one, or give --run RUN_DIR or --domain-id N (or set ROS_DOMAIN_ID) for another graph")
    listing = "\n".join(f"  --domain-id {d}    {run_dir}" for d, run_dir in graphs)
    raise SystemExit(f"{len(graphs)} graphs are running; pick one with --run RUN_DIR or --domain-id N:\n{listing}")


def run_graph_info(run_dir: Path) -> tuple[int, dict[str, set[str]]]:
    """The domain and the nodes of the graph that runs ``run_dir`` now; SystemExit if its run has ended (its
    domain may serve another graph by now: a tool must not talk to that one)."""
    try:
        info = json.loads((run_dir / "graph.json").read_text())
    except (OSError, ValueError) as err:
        raise SystemExit(f"{run_dir}: no readable graph.json ({getattr(err, 'strerror', None) or err}): not a run "
                         f"directory of run_graph.py, or its graph has not come up yet") from None
    if (info.get("domain_id"), str(run_dir.resolve())) not in running_graphs():
        gone = interrupted(run_dir)
        if gone is not None:
            raise SystemExit(interrupted_message(run_dir, gone))
        raise SystemExit(f"{run_dir}: its run has ended (no supervisor holds ROS domain {info.get('domain_id')} "
                         f"for it now); the run directory holds what it recorded")
    ns = info.get("namespace", "/hk").rstrip("/")
    return info["domain_id"], {"nodes": {f"{ns}/{n}" for n in info.get("nodes", info.get("pids", {}))},
                               "topics": set(info.get("topics", []))}
