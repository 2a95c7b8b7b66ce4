"""A composed graph: several nodes in one process on one executor (what ``run_graph.py --composed`` starts),
with intra-process delivery between them (hk_common.intra) and the run's recorder among them.

    .venv/bin/python -m hk_bringup.container SPEC.json

SPEC.json is ``{"nodes": [{"module": "hk_sim.node", "cli_args": ["--ros-args", ...]}, ...], "recorder":
{"namespace": "/hk", "bag": "runs/x/bag", "config": "runs/x/config.yaml"}, "viewer": {"cli_args": [...]}}``: the
recorder is optional (its config is the run's parameters file; ``"parameter_events": false`` leaves those out:
hk_bringup.without), and so is the live viewer, which the recorder feeds (hk_view.node). Each module (or .py
file) offers ``NODE``, a Node class or factory that is made with its own
``cli_args`` (names, namespace, parameters file, remaps), as a component container would.
"""
from __future__ import annotations

import functools
import json
import sys
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from hk_common import intra
from hk_common.spin import spin_nodes
from hk_view.scene import SceneBuilder

from .graph import load_run_config
from .node_runner import TargetError, load_target
from .readiness import RECORDER
from .recorder import Recorder

REPORT_PERIOD_S = 0.1   # how often the recorder tells the supervisor how far the run has come


class RecorderNode(Node):
    """The recorder inside the container, a node of the graph that takes every message in-process. It reports on
    /diagnostics, under its node name, ``last_steps`` (topic=newest step recorded), ``matched`` (topic=publishers
    its subscription has matched) and ``task`` (the newest task message): all the supervisor needs to start the
    run and follow it without subscribing to any topic itself (which would send every message over DDS)."""

    def __init__(self, namespace: str, bag: str, config: str, tap=None, parameter_events: bool = True):
        super().__init__(RECORDER, namespace=namespace)
        self.task: list[float] = []
        cfg = load_run_config(config)
        self.topics = cfg.topics
        self.recorder = Recorder(self, Path(bag), self.topics, self.on_message, cfg.sim.control_dt,
                                 SceneBuilder(cfg.sim, cfg.task), tap, parameter_events)
        self.diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_timer(REPORT_PERIOD_S, self.report, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def on_message(self, topic: str, data: list[float]) -> None:
        if topic == "task":
            self.task = data

    def report(self) -> None:
        values = {"last_steps": ",".join(f"{t}={s}" for t, s in self.recorder.last_step.items()),
                  "matched": ",".join(f"{t}={self.recorder.matched_publishers(t)}" for t in self.recorder.topic_index),
                  "task": ",".join(repr(v) for v in self.task)}
        status = DiagnosticStatus(name=self.get_fully_qualified_name(), hardware_id="hk", message="recording",
                                  values=[KeyValue(key=k, value=v) for k, v in values.items()])
        self.diagnostics.publish(DiagnosticArray(status=[status]))

    def close(self) -> None:
        self.recorder.close()


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    with open(argv[0]) as f:
        spec = json.load(f)
    factories = []
    for entry in spec["nodes"]:
        try:
            module = load_target(entry["module"])
        except TargetError as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
        if not callable(getattr(module, "NODE", None)):
            print(f"error: {entry['module']} has no NODE: a composed graph makes each node from its module's NODE "
                  f"(a Node class taking Node's keyword arguments); main() alone runs only as a process",
                  file=sys.stderr)
            return 2
        factories.append(functools.partial(module.NODE, cli_args=entry["cli_args"]))
    made = {}
    if spec.get("viewer"):              # the live view, fed by the recorder (hk_view.node)
        from hk_view.node import ViewerNode
        factories.append(lambda: made.setdefault("viewer", ViewerNode(fed=True, **spec["viewer"])))
    if spec.get("recorder"):
        factories.append(lambda: RecorderNode(**spec["recorder"],
                                              tap=made["viewer"].feed if "viewer" in made else None))
    intra.install()
    return spin_nodes(factories)


if __name__ == "__main__":
    raise SystemExit(main())
