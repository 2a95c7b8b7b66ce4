#!/usr/bin/env python3
"""A small stand-in for the stock `ros2` CLI (not installable from PyPI), on rclpy, with the same verbs and output
shape. It finds a running graph by its run directory (--run RUN_DIR: its graph.json names the domain and the
nodes), by its domain id (--domain-id, $ROS_DOMAIN_ID), or else the one graph that run_graph.py runs on this
machine (with several, it lists them to pick from).

    hkros2.py [--domain-id N | --run RUN_DIR] node list
    hkros2.py ... node info NODE
    hkros2.py ... topic list [-t]
    hkros2.py ... topic info TOPIC
    hkros2.py ... topic echo TOPIC [--once] [--flow-style]
    hkros2.py ... topic hz TOPIC [--window MESSAGES]
    hkros2.py ... param list NODE
    hkros2.py ... param get NODE NAME
    hkros2.py ... param set NODE NAME VALUE

Its manners are ros2's: `topic echo` prints each message as block-style YAML and `topic hz` the rate every second,
both until Ctrl-C, and both wait for a topic that is not there yet; Ctrl-C ends any verb quietly with exit status
2, SIGTERM with 15 (what ros2 returns); a node or topic that the graph does not have is an error as soon as the
graph is known. With a full ROS 2 Jazzy install the stock commands do the same against the same graph: `ros2 node
list`, `ros2 topic list -t`, `ros2 topic echo /hk/b`, `ros2 param set /hk/hk_h1 eps 0.05`, ... (with
ROS_DOMAIN_ID set; the README says which verbs work and how well).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import time
from collections import deque
from pathlib import Path

import yaml

from hk_common.discovery import configure_discovery
from hk_common.msg_definitions import message_class
from hk_common.service_call import ServiceTimeout, call_idempotent


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--domain-id", type=int, help="ROS_DOMAIN_ID of the graph")
    ap.add_argument("--run", type=Path, help="a run directory: take the domain id from its graph.json")
    ap.add_argument("--timeout", type=float, default=8.0, help="seconds to wait for discovery or a service")
    ap.add_argument("noun", choices=("node", "topic", "param"))
    ap.add_argument("verb")
    ap.add_argument("rest", nargs="*")
    ap.add_argument("-t", "--show-types", action="store_true", help="topic list: show the types")
    ap.add_argument("--once", action="store_true", help="topic echo: print one message and exit")
    ap.add_argument("--flow-style", action="store_true", help="topic echo: print arrays and messages in YAML's "
                    "flow style ([a, b], {k: v})")
    ap.add_argument("-w", "--window", type=positive_int, default=10000,
                    help="topic hz: the rate over the newest this many messages (as ros2: 10000)")
    return ap.parse_args(argv)


def positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive number of messages, got {text}")
    return value


# How long an answer must stay the same to count as the whole graph: short when the run's graph.json says what
# to expect (it is all there), longer when nothing says.
SETTLE_EXPECTED_S, SETTLE_UNKNOWN_S = 0.1, 1.0


class Cli:
    def __init__(self, domain_id: int, timeout: float, expected: dict[str, set[str]] | None = None):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        configure_discovery()
        rclpy.init(domain_id=domain_id)
        self.node = rclpy.create_node("hkros2_cli")
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.timeout, self.expected, self.domain_id = timeout, expected or {}, domain_id

    def nodes(self) -> set[str]:
        return {f"{ns.rstrip('/')}/{name}" for name, ns in self.node.get_node_names_and_namespaces()
                if name != "hkros2_cli"}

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

    # -- node ----------------------------------------------------------------------------------------------------
    def node_list(self):
        self.wait_for_graph()
        for name in sorted(self.nodes()):
            print(name)

    def node_info(self, full_name: str):
        """What `ros2 node info` prints: the node's subscribers, publishers, service servers and clients."""
        self.wait_for_graph("nodes", "topics")
        if full_name not in self.nodes():
            raise SystemExit(f"Unable to find node '{full_name}'")
        ns, _, name = full_name.rpartition("/")
        ns = ns or "/"
        sections = (("Subscribers", self.node.get_subscriber_names_and_types_by_node),
                    ("Publishers", self.node.get_publisher_names_and_types_by_node),
                    ("Service Servers", self.node.get_service_names_and_types_by_node),
                    ("Service Clients", self.node.get_client_names_and_types_by_node))
        print(full_name)
        for title, look in sections:
            print(f"  {title}:")
            for topic, types in sorted(look(name, ns)):
                print(f"    {topic}: {', '.join(types)}")
        print("  Action Servers:\n  Action Clients:")

    # -- topic ---------------------------------------------------------------------------------------------------
    def topic_list(self, show_types: bool):
        self.wait_for_graph("topics")
        for name, types in sorted(self.node.get_topic_names_and_types()):
            print(f"{name} [{', '.join(types)}]" if show_types else name)

    def topic_info(self, topic: str):
        # The counts need every endpoint: wait for the nodes too (their names arrive after their endpoints).
        self.wait_for_graph("nodes", "topics")
        types = dict(self.node.get_topic_names_and_types()).get(topic)
        if not types:
            raise SystemExit(f"Unknown topic '{topic}'")
        kind = types[0]
        pubs, subs = self.node.count_publishers(topic), self.node.count_subscribers(topic)
        print(f"Type: {kind}")
        print(f"Publisher count: {pubs}")
        print(f"Subscription count: {subs}")

    def published_type(self, topic: str) -> str:
        """The topic's type, once it has one: as ros2's echo and hz do, say so and wait while it has none."""
        types = dict(self.node.get_topic_names_and_types()).get(topic)
        if not types:
            self.wait_for_graph("topics")
            types = dict(self.node.get_topic_names_and_types()).get(topic)
        if not types:
            print(f"WARNING: topic [{topic}] does not appear to be published yet", flush=True)
        while not types:
            self.executor.spin_once(timeout_sec=0.1)
            types = dict(self.node.get_topic_names_and_types()).get(topic)
        return types[0]

    def subscribe(self, topic: str, callback):
        """A subscription that matches any publisher: best effort, as ros2's echo and hz take a topic whose
        writers they do not know (a best-effort reader matches reliable writers too)."""
        from rclpy.qos import qos_profile_sensor_data
        self.node.create_subscription(message_class(self.published_type(topic)), topic, callback,
                                      qos_profile_sensor_data)

    def topic_echo(self, topic: str, once: bool, flow_style: bool):
        done = []

        def show(msg):
            print(yaml.safe_dump(to_dict(msg), sort_keys=False, default_flow_style=flow_style, width=math.inf,
                                 allow_unicode=True), end="")
            print("---", flush=True)
            done.append(1)
        self.subscribe(topic, show)
        while not (once and done):
            self.executor.spin_once(timeout_sec=0.1)

    def topic_hz(self, topic: str, window: int):
        """ros2's hz: every second of arrivals, the rate, min, max and standard deviation of the gaps between the
        newest ``window`` messages, until Ctrl-C."""
        rate = Rate(window)
        self.subscribe(topic, lambda msg: rate.arrived(time.monotonic()))
        while True:
            self.executor.spin_once(timeout_sec=0.1)
            line = rate.report()
            if line:
                print(line, flush=True)

    # -- param ---------------------------------------------------------------------------------------------------
    def known_node(self, node: str) -> None:
        """SystemExit as ros2 param says it, once the graph is known, if it has no such node."""
        self.wait_for_graph()
        if node not in self.nodes():
            raise SystemExit("Node not found")

    def param_list(self, node: str):
        from rcl_interfaces.srv import ListParameters
        self.known_node(node)
        result = self.call(ListParameters, f"{node}/list_parameters", ListParameters.Request())
        print(f"{node}:")
        for name in sorted(result.result.names):
            print(f"  {name}")

    def param_get(self, node: str, name: str):
        from rcl_interfaces.srv import GetParameters
        self.known_node(node)
        result = self.call(GetParameters, f"{node}/get_parameters", GetParameters.Request(names=[name]))
        if not result.values or result.values[0].type == 0:
            raise SystemExit(f"Parameter not set: {name}")
        kind, value = from_parameter_value(result.values[0])
        print(f"{kind} value is: {value}")

    def param_set(self, node: str, name: str, text: str):
        from rcl_interfaces.msg import Parameter
        from rcl_interfaces.srv import SetParameters
        self.known_node(node)
        typed = yaml.safe_load(text)
        result = self.call(SetParameters, f"{node}/set_parameters", SetParameters.Request(
            parameters=[Parameter(name=name, value=to_parameter_value(typed))]))
        r = result.results[0]
        reason = r.reason
        if not r.successful and isinstance(typed, int) and not isinstance(typed, bool) and "DOUBLE" in reason:
            reason += f" (ROS parameters are typed: write {typed}.0 for a floating-point parameter)"
        print("Set parameter successful" if r.successful else f"Setting parameter failed: {reason}")
        return 0 if r.successful else 1


class Rate:
    """The arrival statistics ros2's `topic hz` prints: over the gaps between the newest ``window`` messages, a
    report once a second of arrivals (none while nothing new arrives)."""

    def __init__(self, window: int):
        self.gaps: deque[float] = deque(maxlen=window)
        self.last = self.printed = None

    def arrived(self, t: float) -> None:
        if self.last is not None:
            self.gaps.append(t - self.last)
        self.last = t
        if self.printed is None:
            self.printed = t

    def report(self) -> str | None:
        if not self.gaps or self.last < self.printed + 1.0:
            return None
        self.printed = self.last
        n = len(self.gaps)
        mean = sum(self.gaps) / n
        std = math.sqrt(sum((g - mean) ** 2 for g in self.gaps) / n)
        return (f"average rate: {1 / mean if mean > 0 else 0:.3f}\n\tmin: {min(self.gaps):.3f}s max: "
                f"{max(self.gaps):.3f}s std dev: {std:.5f}s window: {n}")


def to_dict(msg):
    """A message as plain Python data, field by field (what `ros2 topic echo` prints)."""
    if hasattr(msg, "get_fields_and_field_types"):
        return {f: to_dict(getattr(msg, f)) for f in msg.get_fields_and_field_types()}
    if isinstance(msg, (list, tuple)) or hasattr(msg, "tolist"):
        return [to_dict(v) for v in (msg.tolist() if hasattr(msg, "tolist") else msg)]
    return msg


def from_parameter_value(v):
    from rcl_interfaces.msg import ParameterType as T
    return {T.PARAMETER_BOOL: ("Boolean", v.bool_value), T.PARAMETER_INTEGER: ("Integer", v.integer_value),
            T.PARAMETER_DOUBLE: ("Double", v.double_value), T.PARAMETER_STRING: ("String", v.string_value),
            T.PARAMETER_DOUBLE_ARRAY: ("Double values", list(v.double_array_value)),
            T.PARAMETER_INTEGER_ARRAY: ("Integer values", list(v.integer_array_value)),
            T.PARAMETER_BYTE_ARRAY: ("Byte values", list(v.byte_array_value)),
            T.PARAMETER_BOOL_ARRAY: ("Boolean values", list(v.bool_array_value)),
            T.PARAMETER_STRING_ARRAY: ("String values", list(v.string_array_value))}[v.type]


def to_parameter_value(value):
    """A YAML value as a ParameterValue, typed as `ros2 param set` types it."""
    from rcl_interfaces.msg import ParameterType as T
    from rcl_interfaces.msg import ParameterValue
    if isinstance(value, bool):
        return ParameterValue(type=T.PARAMETER_BOOL, bool_value=value)
    if isinstance(value, int):
        return ParameterValue(type=T.PARAMETER_INTEGER, integer_value=value)
    if isinstance(value, float):
        return ParameterValue(type=T.PARAMETER_DOUBLE, double_value=value)
    if isinstance(value, list) and value and all(isinstance(v, float) for v in value):
        return ParameterValue(type=T.PARAMETER_DOUBLE_ARRAY, double_array_value=value)
    if isinstance(value, list) and value and all(isinstance(v, int) and not isinstance(v, bool) for v in value):
        return ParameterValue(type=T.PARAMETER_INTEGER_ARRAY, integer_array_value=value)
    return ParameterValue(type=T.PARAMETER_STRING, string_value=str(value))


def find_graph(args) -> tuple[int, dict[str, set[str]] | None]:
    """(domain id, the nodes the run names, if known) of the graph the arguments point at; SystemExit with the
    reason (and the running graphs to pick from) when they point at none."""
    from hk_bringup.processes import running_graphs
    if args.run is not None:
        return run_graph_info(args.run)
    if args.domain_id is not None:
        return args.domain_id, None
    if "ROS_DOMAIN_ID" in os.environ:
        return int(os.environ["ROS_DOMAIN_ID"]), None
    graphs = running_graphs()
    if len(graphs) == 1:
        domain, run_dir = graphs[0]
        print(f"(the graph running in ROS domain {domain}: {run_dir})", file=sys.stderr)
        return run_graph_info(Path(run_dir)) if (Path(run_dir) / "graph.json").exists() else (domain, None)
    if not graphs:
        raise SystemExit("no graph of run_graph.py is running on this machine (none holds a domain lock); start "
                         "one, or give --run RUN_DIR or --domain-id N (or set ROS_DOMAIN_ID) for another graph")
    listing = "\n".join(f"  --domain-id {d}    {run_dir}" for d, run_dir in graphs)
    raise SystemExit(f"{len(graphs)} graphs are running; pick one with --run RUN_DIR or --domain-id N:\n{listing}")


def run_graph_info(run_dir: Path) -> tuple[int, dict[str, set[str]]]:
    """The domain and the nodes of the graph that runs ``run_dir`` now; SystemExit if its run has ended (its
    domain may serve another graph by now: a tool must not talk to that one)."""
    from hk_bringup.processes import running_graphs
    try:
        info = json.loads((run_dir / "graph.json").read_text())
    except (OSError, ValueError) as err:
        raise SystemExit(f"{run_dir}: no readable graph.json ({getattr(err, 'strerror', None) or err}): not a run "
                         f"directory of run_graph.py, or its graph has not come up yet") from None
    if (info.get("domain_id"), str(run_dir.resolve())) not in running_graphs():
        raise SystemExit(f"{run_dir}: its run has ended (no supervisor holds ROS domain {info.get('domain_id')} "
                         f"for it now); the run directory holds what it recorded")
    ns = info.get("namespace", "/hk").rstrip("/")
    return info["domain_id"], {"nodes": {f"{ns}/{n}" for n in info.get("nodes", info.get("pids", {}))},
                               "topics": set(info.get("topics", []))}


def main(argv=None) -> int:
    args = parse_args(argv)
    verb, rest = f"{args.noun} {args.verb}", args.rest
    need = {"node list": 0, "node info": 1, "topic list": 0, "topic info": 1, "topic echo": 1, "topic hz": 1,
            "param list": 1, "param get": 2, "param set": 3}
    if verb not in need:
        print(f"error: unknown command {verb!r}; known: {', '.join(need)}", file=sys.stderr)
        return 2
    if len(rest) != need[verb]:
        print(f"error: {verb!r} takes {need[verb]} argument(s), got {len(rest)}: see --help", file=sys.stderr)
        return 2
    domain, expected = find_graph(args)
    import rclpy
    from rclpy._rclpy_pybind11 import RCLError
    from rclpy.executors import ExternalShutdownException
    try:
        cli = Cli(domain, args.timeout, expected)
        run = {"node list": lambda: cli.node_list(), "node info": lambda: cli.node_info(*rest),
               "topic list": lambda: cli.topic_list(args.show_types), "topic info": lambda: cli.topic_info(*rest),
               "topic echo": lambda: cli.topic_echo(rest[0], args.once, args.flow_style),
               "topic hz": lambda: cli.topic_hz(rest[0], args.window), "param list": lambda: cli.param_list(*rest),
               "param get": lambda: cli.param_get(*rest), "param set": lambda: cli.param_set(*rest)}[verb]
        return run() or 0
    except KeyboardInterrupt:           # Ctrl-C: quietly, with the status ros2 gives (its cli: the signal number)
        return signal.SIGINT
    except (ExternalShutdownException, RCLError):
        if rclpy.ok():
            raise
        return signal.SIGTERM           # SIGTERM: rclpy shut the context down under the verb


if __name__ == "__main__":
    sys.exit(main())
