#!/usr/bin/env python3
"""A small stand-in for the stock `ros2` CLI (not installable from PyPI), on rclpy, with the same verbs and output
shape. It finds a running graph by its domain id (`--domain-id`, $ROS_DOMAIN_ID, or --run RUN_DIR/graph.json).

    hkros2.py [--domain-id N | --run RUN_DIR] node list
    hkros2.py ... topic list [-t]
    hkros2.py ... topic info TOPIC
    hkros2.py ... topic echo TOPIC [--once]
    hkros2.py ... topic hz TOPIC [--window SECONDS]
    hkros2.py ... param list NODE
    hkros2.py ... param get NODE NAME
    hkros2.py ... param set NODE NAME VALUE

With a full ROS 2 Jazzy install the stock commands do the same against the same graph: `ros2 node list`,
`ros2 topic list -t`, `ros2 topic echo /hk/b`, `ros2 param set /hk/hk_h1 eps 0.05`, ... (with ROS_DOMAIN_ID set).
"""
from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
import time
from pathlib import Path

import yaml

from hk_common.discovery import configure_discovery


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
    ap.add_argument("--window", type=float, default=3.0, help="topic hz: seconds to measure")
    return ap.parse_args(argv)


class Cli:
    def __init__(self, domain_id: int, timeout: float):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        configure_discovery()
        rclpy.init(domain_id=domain_id)
        self.node = rclpy.create_node("hkros2_cli")
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.timeout = timeout

    def discovered(self, look):
        """Poll ``look()`` until its answer has not changed for 2 s (discovery takes 20-130 ms, at times more
        than a second) or the timeout ends; return the last answer."""
        end = time.monotonic() + self.timeout
        last, since = None, time.monotonic()
        while time.monotonic() < end:
            self.spin(0.1)
            now = look()
            if now != last:
                last, since = now, time.monotonic()
            elif now and time.monotonic() - since >= 2.0:
                break
        return last

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)

    def call(self, srv_type, name, request):
        client = self.node.create_client(srv_type, name)
        if not client.wait_for_service(timeout_sec=self.timeout):
            raise SystemExit(f"no such node or service: {name}")
        future = client.call_async(request)
        end = time.monotonic() + self.timeout
        while not future.done() and time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.05)
        if not future.done():
            raise SystemExit(f"{name} did not answer within {self.timeout} s")
        return future.result()

    # -- node ----------------------------------------------------------------------------------------------------
    def node_list(self):
        for name, ns in sorted(self.discovered(self.node.get_node_names_and_namespaces)):
            if name != "hkros2_cli":
                print(f"{ns.rstrip('/')}/{name}")

    # -- topic ---------------------------------------------------------------------------------------------------
    def topic_list(self, show_types: bool):
        for name, types in sorted(self.discovered(self.node.get_topic_names_and_types)):
            print(f"{name} [{', '.join(types)}]" if show_types else name)

    def topic_type(self, topic: str) -> str:
        end = time.monotonic() + self.timeout
        types = None
        while not types and time.monotonic() < end:
            self.spin(0.05)
            types = dict(self.node.get_topic_names_and_types()).get(topic)
        if not types:
            raise SystemExit(f"Unknown topic '{topic}'")
        return types[0]

    def topic_info(self, topic: str):
        kind = self.topic_type(topic)
        pubs, subs = self.discovered(lambda: (self.node.count_publishers(topic), self.node.count_subscribers(topic)))
        print(f"Type: {kind}")
        print(f"Publisher count: {pubs}")
        print(f"Subscription count: {subs}")

    def subscribe(self, topic: str, callback):
        self.node.create_subscription(message_class(self.topic_type(topic)), topic, callback, 100)

    def topic_echo(self, topic: str, once: bool):
        done = []

        def show(msg):
            print(yaml.safe_dump(to_dict(msg), sort_keys=False, default_flow_style=None).rstrip())
            print("---", flush=True)
            done.append(1)
        self.subscribe(topic, show)
        try:
            while not (once and done):
                self.executor.spin_once(timeout_sec=0.1)
        except KeyboardInterrupt:
            pass

    def topic_hz(self, topic: str, window: float):
        stamps = []
        self.subscribe(topic, lambda msg: stamps.append(time.monotonic()))
        end = time.monotonic() + self.timeout
        while not stamps and time.monotonic() < end:      # matching a new subscription can take a while
            self.executor.spin_once(timeout_sec=0.05)
        stamps.clear()
        self.spin(window)
        if len(stamps) < 2:
            raise SystemExit(f"no messages on {topic} within {window} s")
        gaps = [b - a for a, b in zip(stamps, stamps[1:])]
        mean = sum(gaps) / len(gaps)
        print(f"average rate: {1 / mean:.3f}")
        print(f"\tmin: {min(gaps):.3f}s max: {max(gaps):.3f}s window: {len(stamps)}")

    # -- param ---------------------------------------------------------------------------------------------------
    def param_list(self, node: str):
        from rcl_interfaces.srv import ListParameters
        result = self.call(ListParameters, f"{node}/list_parameters", ListParameters.Request())
        print(f"{node}:")
        for name in sorted(result.result.names):
            print(f"  {name}")

    def param_get(self, node: str, name: str):
        from rcl_interfaces.srv import GetParameters
        result = self.call(GetParameters, f"{node}/get_parameters", GetParameters.Request(names=[name]))
        if not result.values or result.values[0].type == 0:
            raise SystemExit(f"Parameter not set: {name}")
        kind, value = from_parameter_value(result.values[0])
        print(f"{kind} value is: {value}")

    def param_set(self, node: str, name: str, text: str):
        from rcl_interfaces.msg import Parameter
        from rcl_interfaces.srv import SetParameters
        value = to_parameter_value(yaml.safe_load(text))
        result = self.call(SetParameters, f"{node}/set_parameters",
                           SetParameters.Request(parameters=[Parameter(name=name, value=value)]))
        r = result.results[0]
        print("Set parameter successful" if r.successful else f"Setting parameter failed: {r.reason}")
        return 0 if r.successful else 1


def message_class(type_name: str):
    """'std_msgs/msg/Float64MultiArray' -> the class (what rosidl_runtime_py does; it is not on PyPI)."""
    package, kind, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)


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


def main(argv=None) -> int:
    args = parse_args(argv)
    domain = args.domain_id
    if args.run is not None:
        domain = json.loads((args.run / "graph.json").read_text())["domain_id"]
    if domain is None:
        domain = int(os.environ.get("ROS_DOMAIN_ID", "0"))
    cli = Cli(domain, args.timeout)
    verb, rest = f"{args.noun} {args.verb}", args.rest
    need = {"node list": 0, "topic list": 0, "topic info": 1, "topic echo": 1, "topic hz": 1, "param list": 1,
            "param get": 2, "param set": 3}
    if verb not in need or len(rest) != need[verb]:
        print(f"usage: see --help ({verb!r} takes {need.get(verb, '?')} argument(s))", file=sys.stderr)
        return 2
    run = {"node list": lambda: cli.node_list(), "topic list": lambda: cli.topic_list(args.show_types),
           "topic info": lambda: cli.topic_info(*rest), "topic echo": lambda: cli.topic_echo(rest[0], args.once),
           "topic hz": lambda: cli.topic_hz(rest[0], args.window), "param list": lambda: cli.param_list(*rest),
           "param get": lambda: cli.param_get(*rest), "param set": lambda: cli.param_set(*rest)}[verb]
    return run() or 0


if __name__ == "__main__":
    sys.exit(main())
