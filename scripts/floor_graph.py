#!/usr/bin/env python3
"""The floor under the graph's speed: the lock-step graph's message pattern with trivial nodes.

The same topics, QoS, payload sizes, subscribers and an MCAP recorder of every topic as the project's graph, with
nothing in the nodes but pairing inputs by step and publishing CDR bytes; the simulator's node does the batch
runner's whole work of a step (physics, H1, pre/post-processing, H2). So a run of this graph is what messaging
through rclpy costs on top of the batch runner, and bench.py sets the project's graph beside it. Composed, the
nodes hand their messages over in-process as the project's container does (hk_common.intra). It pays what a run
must do for its guarantees as the project's graph does: its readers sit in a DDS partition of the run's own, its
recorder records /parameter_events, and each node reads its inputs as the graph's nodes do (decoded and checked:
hk_common.topics.reader).

    .venv/bin/python scripts/floor_graph.py --steps N --out DIR [--composed] [--no-recorder]

DIR/floor.json: steps per second, and the time a step of the batch runner's work took inside the graph (to set
beside the same work in a process of its own); printed with it, the CPU time of the graph's processes during the
steps (``cpu_s``, s: process -> its nodes). --no-recorder leaves the recorder out: what it costs.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from hk_bringup.recorder import PARAMETER_EVENT, PARAMETER_EVENTS
from hk_common.dataflow import STEP, inputs, publishes
from hk_h1.controllers import H1NodeParams

ROOT = Path(__file__).resolve().parents[1]
# node -> (inputs as (topic, step offset), outputs as (topic, every n-th step)): the project graph's step, as the
# project's nodes take it too. The trivial nodes pair their inputs as the project's do (hk_common.joins.StepJoin),
# so the floor pays what the graph pays for it. (H1's state at its default period; the paper's framework, without
# a learning hold.)
NODES = {name: (inputs(name), [(t, every or H1NodeParams.state_period) for t, every in publishes(name)])
         for name in STEP}
RECORDER = "hk_recorder"


def subscribers(topic: str, recorder: bool) -> int:
    """The readers of ``topic`` in the graph, with the recorder or without."""
    return int(recorder) + sum(any(t == topic for t, _ in inputs) for inputs, _ in NODES.values())


def make_node(name: str, run_dir: Path, steps: int, recorder: bool):
    """One trivial node (or the recorder) of the floor graph."""
    from rcl_interfaces.msg import ParameterEvent
    from rclpy.node import Node
    from rclpy.qos import qos_profile_parameter_events
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64MultiArray

    from hk_common import cdr
    from hk_common.intra import raw_publish, raw_subscription
    from hk_common.joins import StepJoin
    from hk_common.node import LOCKSTEP_QOS
    from hk_common.topics import reader, topic_table
    from hk_sim.bodies.nimm4 import Nimm4
    layouts = topic_table(Nimm4.MOTORS)

    class Recorder(Node):
        def __init__(self):
            super().__init__(RECORDER, namespace="/hk")
            from hk_bringup.bag import BagWriter
            types = {f"/hk/{t}": "std_msgs/msg/Float64MultiArray" for t in layouts}
            types["/clock"] = "rosgraph_msgs/msg/Clock"
            self.bag = BagWriter(run_dir / "bag", {**types, PARAMETER_EVENTS: PARAMETER_EVENT})
            for full in types:
                kind = Clock if full == "/clock" else Float64MultiArray
                raw_subscription(self, kind, full, lambda raw, full=full: self.bag.write(full, raw), LOCKSTEP_QOS)
            self.create_subscription(ParameterEvent, PARAMETER_EVENTS,
                                     lambda raw: self.bag.write(PARAMETER_EVENTS, raw),
                                     qos_profile_parameter_events, raw=True)

        def ready(self) -> bool:
            return True                                # its subscriptions match as the writers appear

        def close(self):
            self.bag.close()

    class Trivial(Node):
        def __init__(self):
            super().__init__(name, namespace="/hk")
            inputs, outputs = NODES[name]
            self.join = StepJoin(len(inputs), self.emit, [offset for _, offset in inputs], [None] * len(inputs))
            self.pubs = [(self.create_publisher(Float64MultiArray, t, LOCKSTEP_QOS), t, every) for t, every in outputs]
            self.sends = [raw_publish(pub) for pub, _, _ in self.pubs]
            self.subs = [raw_subscription(self, Float64MultiArray, t, lambda raw, i=i: self.take(i, raw), LOCKSTEP_QOS)
                         for i, (t, _) in enumerate(inputs)]
            self.readers = [reader(t, layouts[t]) for t, _ in inputs]
            if name == "hk_sim":
                from hk_bringup.batch import Run
                from hk_bringup.params import load_experiment
                self.run = Run(load_experiment(ROOT / "config" / "paper.yaml"))
                self.clock = raw_publish(self.create_publisher(Clock, "/clock", LOCKSTEP_QOS))
                self.started = self.ended = None
                self.work_s = 0.0

        def ready(self) -> bool:
            return all(p.get_subscription_count() >= subscribers(t, recorder) for p, t, _ in self.pubs) and \
                all(s.get_publisher_count() >= 1 for s in self.subs)

        def send(self, step: int) -> None:
            for (_, topic, every), publish in zip(self.pubs, self.sends):
                if step % every == 0:                 # the step in entry 0 of a message of the topic's size
                    layout = layouts[topic]
                    publish(cdr.encode(",".join(layout), [float(step)] + [0.5] * (len(layout) - 1)))
            if name == "hk_sim":
                self.clock(cdr.encode_clock(step * 0.1))

        def start(self) -> None:
            self.started = time.perf_counter()
            (run_dir / "started").touch()             # (the CPU time of the steps is counted from here)
            self.send(0)

        def take(self, i: int, raw: bytes) -> None:
            self.join.push(i, self.readers[i](raw)[0], None)

        def emit(self, k: int, _inputs) -> None:
            if name != "hk_sim":
                self.send(k)
                return
            t = time.perf_counter()
            self.run.step()                           # the batch runner's work of one step
            self.work_s += time.perf_counter() - t
            if k + 1 >= steps:
                self.ended = time.perf_counter()
                (run_dir / "floor.json").write_text(json.dumps(
                    {"steps": steps, "steps_per_s": steps / (self.ended - self.started),
                     "work_us_per_step": self.work_s / steps * 1e6}))
                return
            self.send(k + 1)

        def close(self):
            if name == "hk_sim":
                self.run.close()

    return Recorder() if name == RECORDER else Trivial()


def spin(names: list[str], run_dir: Path, steps: int, recorder: bool) -> None:
    """Make the named nodes in this process and spin them until the run ends (or SIGINT / SIGTERM)."""
    import rclpy

    from hk_common import intra
    from hk_common.spin import DRAIN_BUDGET, make_executor
    rclpy.init()
    bus = intra.install() if len(names) > 1 else None
    stop = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: stop.append(signum))
    nodes = [make_node(n, run_dir, steps, recorder) for n in names]
    executor = make_executor()
    for node in nodes:
        executor.add_node(node)
    sim = next((n for n in nodes if n.get_name() == "hk_sim"), None)
    waiting = {n: run_dir / f"{n.get_name()}.ready" for n in nodes}
    try:
        # Until the start: each node marks a file once its endpoints have matched; the simulator starts when every
        # node has. Then nothing but spinning until the run ends (the simulator's flag here, a signal elsewhere).
        while not stop and (sim is None or sim.started is None):
            executor.spin_once(timeout_sec=0.05)
            for node, mark in list(waiting.items()):
                if node.ready():
                    mark.touch()
                    del waiting[node]
            if sim is not None and all((run_dir / f"{n}.ready").exists()
                                       for n in [*NODES, *([RECORDER] if recorder else [])]):
                time.sleep(0.5)                       # every reader has matched its writers too
                sim.start()
        waiting_messages = False
        while not stop and (sim is None or sim.ended is None):
            executor.spin_once(timeout_sec=0.0 if waiting_messages else 0.25)
            waiting_messages = bus is not None and bus.drain(DRAIN_BUDGET)
        end = time.monotonic() + 0.3                 # the recorder takes the last step's messages
        while not stop and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
    finally:
        for node in nodes:
            node.close()
            node.destroy_node()
        rclpy.try_shutdown()


def run_floor(steps: int, composed: bool, out: Path, recorder: bool = True) -> dict:
    """floor.json of a run of the floor graph, composed or one process per node, in a ROS domain of its own (held
    as the project's graphs hold theirs), discovery on localhost as theirs."""
    from hk_bringup.processes import DomainLock, process_cpu_s, summed
    from hk_common.discovery import configure_discovery
    from hk_common.topics import topic_table
    from hk_sim.bodies.nimm4 import Nimm4
    lock = DomainLock(None, out)
    os.environ["ROS_DOMAIN_ID"] = str(lock.domain_id)
    configure_discovery(partition=f"hkfloor-{os.getpid()}", profile_dir=out, topics=[
        *(f"/hk/{t}" for t in topic_table(Nimm4.MOTORS)), "/clock", PARAMETER_EVENTS])
    names = [*NODES, *([RECORDER] if recorder else [])]
    groups = [names] if composed else [[n] for n in names]
    procs = [subprocess.Popen([sys.executable, __file__, "--node", ",".join(g), "--steps", str(steps), "--out",
                               str(out), *([] if recorder else ["--no-recorder"])]) for g in groups]
    try:
        deadline = time.monotonic() + 60 + steps / 50
        cpu_at_start = None
        while not (out / "floor.json").exists():
            if time.monotonic() > deadline or any(p.poll() not in (None, 0) for p in procs):
                raise RuntimeError("the floor graph did not finish")
            if cpu_at_start is None and (out / "started").exists():
                cpu_at_start = [summed([p], process_cpu_s) for p in procs]
            time.sleep(0.01)
        at_start = cpu_at_start or [0.0] * len(procs)
        cpu = {",".join(g): summed([p], process_cpu_s) - at for g, p, at in zip(groups, procs, at_start)}
        time.sleep(0.3)                               # the recorder takes the last step's messages
        return {**json.loads((out / "floor.json").read_text()), "cpu_s": cpu}
    finally:
        for p in procs:
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
        lock.release()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--composed", action="store_true", help="all nodes in one process on one executor")
    ap.add_argument("--out", type=Path, help="where to write floor.json and the bag (default: a temporary folder)")
    ap.add_argument("--no-recorder", action="store_true", help="leave the recorder out")
    ap.add_argument("--node", help=argparse.SUPPRESS)          # (internal: the nodes of one process)
    args = ap.parse_args(argv)
    if args.node:
        spin(args.node.split(","), args.out, args.steps, recorder=not args.no_recorder)
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp)
        out.mkdir(parents=True, exist_ok=True)
        floor = run_floor(args.steps, args.composed, out, recorder=not args.no_recorder)
    print(json.dumps({"mode": "composed" if args.composed else "processes", "recorder": not args.no_recorder,
                      **floor}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
