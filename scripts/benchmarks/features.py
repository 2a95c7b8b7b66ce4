"""What each of a run's guarantees costs the lock-step step, beside the floor: the gap as a sum of named parts."""
from __future__ import annotations

import json
import statistics
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from hk_bringup.without import FEATURES

from .common import ROOT, bench, spread, timed

# The floor graph's process in the place of each of the graph's (the supervisor records, as the floor's recorder).
FLOOR_PROCESS = {"supervisor": "hk_recorder"}


def graph_run(steps: int, mode: str, without: str | None) -> tuple[float, dict[str, float]]:
    """(control steps per second, CPU us a step of each of its processes) of a lock-step run of config/paper.yaml,
    composed or one process per node."""
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--quiet", "--no-figure", "--steps",
                        str(steps), "--run-dir", tmp, *(["--composed"] if mode == "composed" else []),
                        *(["--without", without] if without else [])], check=True)
        summary = json.loads((Path(tmp) / "summary.json").read_text())
    return summary["steps_per_s"], {p: cpu / steps * 1e6 for p, cpu in summary["cpu_s"].items()}


def floor_run(steps: int, mode: str) -> tuple[float, dict[str, float]]:
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "floor_graph.py"), "--steps", str(steps),
                          *(["--composed"] if mode == "composed" else [])], check=True, capture_output=True, text=True)
    floor = json.loads(out.stdout)
    return floor["steps_per_s"], {p: cpu / steps * 1e6 for p, cpu in floor["cpu_s"].items()}


@bench
def features(args) -> dict:
    """The graph as it runs beside the graph without each feature of hk_bringup.without in turn (run_graph.py
    --without NAME) and beside its floor (floor_graph.py, which pays the run's partition and its /parameter_events
    recording as the graph does), in both modes; ``--graph-rounds`` rounds. Each comparison is a pair of runs one
    after the other (which first turns with the round, the pairs' order too): this machine's speed drifts by more
    between runs a minute apart than most features cost. Shares are of the graph's step, within a pair, in wall
    time and in the CPU time of all the run's processes (``*_cpu_*``; what one process per node on two cores is
    bound by): a feature's share is what leaving it out saves (``*_share_<feature>``), the gap is what the floor
    does not spend (``*_gap_to_floor``), and ``*_unnamed`` what the named parts leave of the gap, all medians over
    the rounds. One process per node, the CPU gap by process: what each of the graph's processes spends a step
    beyond the floor's in its place (``processes_cpu_over_floor_<process>_us``; the supervisor's against the
    floor's recorder). Then, free of the graph's noise, the CPU of what cannot be left out (``step_*_us``,
    ``watch_*``), and of the work that one process per node moves out of the simulator's process (``work_*``)."""
    others = [*FEATURES, "floor"]
    rounds: dict[str, list[float]] = {}

    def note(key: str, value: float) -> None:
        rounds.setdefault(key, []).append(value)

    def run(mode: str, variant: str | None) -> tuple[float, float]:
        return floor_run(args.graph_steps, mode) if variant == "floor" else graph_run(args.graph_steps, mode, variant)
    for r in range(args.graph_rounds):
        for mode in ("composed", "processes"):
            shares = {"": {}, "_cpu": {}}
            for other in others[r % len(others):] + others[:r % len(others)]:
                pair = (None, other) if r % 2 == 0 else (other, None)
                runs = {v: run(mode, v) for v in pair}
                (rate, by_process), (other_rate, other_by_process) = runs[None], runs[other]
                cpu, other_cpu = sum(by_process.values()), sum(other_by_process.values())
                note(f"{mode}_steps_per_s", rate)
                note(f"{mode}_cpu_us_per_step", cpu)
                for kind, full, without in (("", 1 / rate, 1 / other_rate), ("_cpu", cpu, other_cpu)):
                    shares[kind][other] = (full - without) / full
                if other == "floor":
                    note(f"{mode}_vs_floor", rate / other_rate)
                    note(f"{mode}_floor_cpu_us_per_step", other_cpu)
                    if mode == "processes":
                        for process, us in by_process.items():
                            note(f"processes_cpu_over_floor_{process}_us",
                                 us - other_by_process[FLOOR_PROCESS.get(process, process)])
            for kind, share in shares.items():
                gap = share.pop("floor")
                note(f"{mode}{kind}_gap_to_floor", gap)
                for name, value in share.items():
                    note(f"{mode}{kind}_share_{name}", value)
                note(f"{mode}{kind}_unnamed", gap - sum(share.values()))
    out = {"steps": args.graph_steps, "rounds": args.graph_rounds}
    out.update({key: spread(values) for key, values in rounds.items()})
    out.update(step_cpu(args.repeats))
    out.update(work_by_node(args.steps))
    out["target"] = ">= 0.95 of the floor in both modes; each feature's share of the step named"
    return out


def step_cpu(repeats: int) -> dict:
    """What a lock-step step spends on the views and the checks, in CPU us, in this process: the simulator's
    publishing of its per-step views (to no subscriber) and the recorder's taking of them; every node's reading of
    its inputs (decoded and checked: hk_common.topics.reader) and the recorder's of every topic. And what the
    watching costs a second, whatever the rate of steps: a node's look at its inputs' publishers and its report on
    /diagnostics (``watch_node_graph_us_per_s``: four looks and a report a second), the supervisor's look for
    publishers outside the graph (``watch_foreign_us_per_s``: one every 2 s)."""
    import rclpy

    from hk_bringup.params import load_experiment
    from hk_bringup.recorder import Recorder, view_step
    from hk_common.cdr import encode
    from hk_common.dataflow import STEP, periodic, reads
    from hk_common.topics import STAMPED_EVERY_STEP, label, reader, topic_table
    from hk_sim.views import StandardViews
    from hk_sim.world import Simulator
    cfg = load_experiment(ROOT / "config" / "paper.yaml")
    layouts = topic_table(cfg.sim.motors)
    rclpy.init()
    node = rclpy.create_node("bench_step_cpu", namespace="/hk")
    try:
        views = StandardViews(node, cfg.sim, cfg.task)
        with Simulator(cfg.sim, cfg.task.goal_points) as sim:
            obs = [sim.reset(1)] + [sim.step([0.5, 0.4, 0.5, 0.4]) for _ in range(199)]
        publish = timed(lambda: [views.publish(o, 0) for o in obs], repeats) / len(obs)
        sent = []
        views._joint_states, views._odom = (
            lambda raw, t=t: sent.append((t, raw)) for t in STAMPED_EVERY_STEP)
        for o in obs:
            views.publish(o, 0)
        with tempfile.TemporaryDirectory() as tmp:
            recorder = Recorder(node, Path(tmp) / "bag", layouts, lambda *a: None, cfg.sim.control_dt)
            dt_ns = cfg.sim.control_dt * 1e9

            def record():
                for topic, raw in sent:
                    recorder.record(f"/hk/{topic}", raw)
                    view_step(topic, raw, dt_ns)
            take = timed(record, repeats) / len(obs)
            recorder.close()
        looks = watching_cpu(node, cfg, repeats)
    finally:
        node.destroy_node()
        rclpy.shutdown()
    # A message of each topic as the graph sends it; a step's reads: each node's inputs, and the recorder's.
    messages = {t: encode(label(layout), [7.0] + [0.25] * (len(layout) - 1)) for t, layout in layouts.items()}
    node_reads = [t for n in STEP for t in reads(n) if t in messages]
    readers = {t: reader(t, layouts[t]) for t in messages}

    def read(topics):
        for _ in range(100):
            for t in topics:
                readers[t](messages[t])
    per_step = 1e6 / 100
    return {"step_views_publish_us": publish * 1e6, "step_views_recording_us": take * 1e6,
            "step_node_input_checks_us": timed(lambda: read(node_reads), repeats) * per_step,
            **looks, "step_recorder_reading_us": timed(lambda: read([t for t in messages if t not in periodic()]),
                                             repeats) * per_step}


def watching_cpu(node, cfg, repeats: int) -> dict:
    """A node's graph check (hk_common.node.HkNode: its look at its inputs' publishers, and the report it sends
    once a second) and the supervisor's look for foreign publishers (hk_bringup.foreign_watch), CPU us a second."""
    import yaml

    from hk_bringup.foreign_watch import ForeignWatch
    from hk_prepost.post_node import NODE as PostNode
    with tempfile.TemporaryDirectory() as tmp:
        params = Path(tmp) / "params.yaml"
        params.write_text(yaml.safe_dump(cfg.to_params()))
        post = PostNode(cli_args=["--ros-args", "--params-file", str(params), "-r", "__node:=hk_post",
                                  "-r", "__ns:=/hk"])
        look = timed(post._check_graph, repeats * 20)

        def report():
            post._reported = None
            post._check_graph()
        reported = timed(report, repeats * 20)
        post.destroy_node()
        watch = ForeignWatch([f"/hk/{t}" for t in cfg.topics], set(), Path(tmp), "/clock", lambda line: None)
        foreign = timed(lambda: watch.note(node), repeats * 20)
    return {"watch_node_graph_us_per_s": (3 * look + reported) * 1e6,      # (four looks a second, one reports)
            "watch_foreign_us_per_s": foreign * 1e6 / 2.0}


def work_by_node(steps: int) -> dict:
    """The batch runner's work of a step, CPU us in this process, by the node that does it in the graph
    (``work_<node>_us``: hk_sim the physics and the referee, hk_pre and hk_post the framework's division and
    multiplication, hk_h1 the controller's step, hk_h2 the goal controller's decision). In the floor graph all of
    it runs in the simulator's process; one process per node runs each part in a process of its own, woken once a
    step, where it finds its caches taken by the others: ``work_h1_woken_us`` is H1's step so, in a process that a
    second one wakes through a pipe after each physics step, beside the same steps in a loop
    (``work_h1_loop_us``): what a process of its own costs the same work, with no ROS in between."""
    from hk_bringup.batch import Run
    from hk_bringup.params import load_experiment
    run = Run(load_experiment(ROOT / "config" / "paper.yaml"))
    spent: dict[str, int] = {}

    def counted(node: str, fn):
        def call(*args):
            t = time.thread_time_ns()
            try:
                return fn(*args)
            finally:
                spent[node] = spent.get(node, 0) + time.thread_time_ns() - t
        return call
    controller, prepost = run.framework.controller, run.framework.prepost
    for node, owner, name in (("hk_sim", run.sim, "step"), ("hk_sim", run.referee, "follow"),
                              ("hk_h2", run.h2, "step"), ("hk_pre", prepost, "pre"), ("hk_post", prepost, "post"),
                              ("hk_h1", controller, "step"), ("hk_h1", controller, "step_no_learning")):
        setattr(owner, name, counted(node, getattr(owner, name)))
    try:
        for _ in range(steps):
            run.step()
    finally:
        run.close()
    out = {f"work_{node}_us": ns / steps / 1e3 for node, ns in spent.items()}
    out.update(h1_woken(steps))
    return out


def paper_h1():
    """H1 as the paper's run makes it, and the sensors it is stepped with here."""
    from hk_bringup.batch import make_framework
    from hk_bringup.params import load_experiment
    h1 = make_framework(load_experiment(ROOT / "config" / "paper.yaml")).controller
    return h1, np.full(h1.sensors, 0.3)


def woken_h1() -> None:
    """The process of its own for H1's step (h1_woken): a byte on stdin wakes it for one step, and it answers with
    the CPU ns the step took, until stdin ends."""
    h1, x = paper_h1()
    n = 0
    while sys.stdin.buffer.read(1) == b"s":
        t = time.thread_time_ns()
        h1.step(x + n * 1e-4)
        sys.stdout.buffer.write(struct.pack("<q", time.thread_time_ns() - t))
        sys.stdout.flush()
        n += 1


def h1_woken(steps: int, blocks: int = 10) -> dict:
    """H1's step in a loop and in a process of its own woken after each physics step (see work_by_node), CPU us:
    the two in turn, ``blocks`` blocks of each, since this machine's speed drifts between one minute and the next;
    medians over the blocks, and the median of the blocks' ratios."""
    from hk_bringup.params import load_experiment
    from hk_sim.world import Simulator
    h1, x = paper_h1()
    cfg = load_experiment(ROOT / "config" / "paper.yaml")
    child = subprocess.Popen([sys.executable, "-c", "import sys; sys.path.insert(0, sys.argv[1]); "
                              "from benchmarks.features import woken_h1; woken_h1()", str(ROOT / "scripts")],
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    per_block = max(1, steps // blocks)
    loops, wokens = [], []
    try:
        with Simulator(cfg.sim, cfg.task.goal_points) as sim:
            sim.reset(1)
            for _ in range(blocks):
                t = time.thread_time_ns()
                for n in range(per_block):
                    h1.step(x + n * 1e-4)
                loops.append((time.thread_time_ns() - t) / per_block / 1e3)
                spent = 0
                for _ in range(per_block):
                    sim.step([0.5, 0.4, 0.5, 0.4])
                    child.stdin.write(b"s")
                    child.stdin.flush()
                    spent += struct.unpack("<q", child.stdout.read(8))[0]
                wokens.append(spent / per_block / 1e3)
    finally:
        child.stdin.close()
        child.wait()
    return {"work_h1_loop_us": statistics.median(loops), "work_h1_woken_us": statistics.median(wokens),
            "work_h1_woken_vs_loop": statistics.median(w / lo for w, lo in zip(wokens, loops))}
