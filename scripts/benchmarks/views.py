"""The standard views: their cost in the lock-step graph and in CPU."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from hk_sim.world import Simulator

from .common import ROOT, bench, spread, timed


@bench
def views(args) -> dict:
    """Lock-step control steps per second of the graph with the standard views (joint_states, odom, markers,
    robot_description, each step recorded into the bag) against the same graph without them (hk_sim's
    standard_views false), in both modes. ``--graph-rounds`` rounds, each running both in an order that turns with
    the round; the ratio is taken within a round; median [min, max]."""
    import tempfile

    import yaml
    rounds: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as configs:
        paper = yaml.safe_load((ROOT / "config" / "paper.yaml").read_text())
        paper.setdefault("/**/hk_sim", {}).setdefault("ros__parameters", {})["standard_views"] = False
        without = Path(configs) / "without_views.yaml"
        without.write_text(yaml.safe_dump(paper))
        variants = {"with": ROOT / "config" / "paper.yaml", "without": without}
        for r in range(args.graph_rounds):
            for mode, extra in (("processes", []), ("composed", ["--composed"])):
                rate = {}
                for name in (list(variants) if r % 2 == 0 else list(variants)[::-1]):
                    with tempfile.TemporaryDirectory() as tmp:
                        subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--quiet", "--steps",
                                        str(args.graph_steps), "--run-dir", tmp, "--config", str(variants[name]),
                                        *extra], check=True)
                        rate[name] = json.loads((Path(tmp) / "summary.json").read_text())["steps_per_s"]
                rounds.setdefault(f"{mode}_steps_per_s_without", []).append(rate["without"])
                rounds.setdefault(f"{mode}_with_views_vs_without", []).append(rate["with"] / rate["without"])
    out = {"steps": args.graph_steps, "rounds": args.graph_rounds}
    out.update({key: spread(values) for key, values in rounds.items()})
    out.update(views_cpu(args.repeats))
    out["target"] = "with the standard views: within 3 % of the speed without (ratio >= 0.97)"
    return out


def views_cpu(repeats: int) -> dict:
    """What the standard views cost a step in CPU, free of the graph's noise: the simulator's publishing of the
    three per-step views (to no subscriber), and the recorder's handling of the three messages (its bag writes
    and the step of each), in this process."""
    import tempfile

    import rclpy

    from hk_bringup.params import load_experiment
    from hk_bringup.recorder import Recorder, view_step
    from hk_common.topics import STAMPED_EVERY_STEP, topic_table
    from hk_sim.views import StandardViews
    cfg = load_experiment(ROOT / "config" / "paper.yaml")
    rclpy.init()
    node = rclpy.create_node("bench_views", namespace="/hk")
    try:
        views = StandardViews(node, cfg.sim, cfg.task)
        with Simulator(cfg.sim, cfg.task.goal_points) as sim:
            obs = [sim.reset(1)] + [sim.step([0.5, 0.4, 0.5, 0.4]) for _ in range(199)]
        publish = timed(lambda: [views.publish(o, 0) for o in obs], repeats) / len(obs)
        sent = []
        views._joint_states, views._odom, views._markers = (
            lambda raw, t=t: sent.append((t, raw)) for t in STAMPED_EVERY_STEP)
        for o in obs:
            views.publish(o, 0)
        with tempfile.TemporaryDirectory() as tmp:
            recorder = Recorder(node, Path(tmp) / "bag", topic_table(cfg.sim.motors), lambda *a: None,
                                cfg.sim.control_dt)
            messages = sent
            dt_ns = cfg.sim.control_dt * 1e9

            def record():
                for topic, raw in messages:
                    recorder.record(f"/hk/{topic}", raw)
                    view_step(topic, raw, dt_ns)
            take = timed(record, repeats) / len(obs)
            recorder.close()
    finally:
        node.destroy_node()
        rclpy.shutdown()
    return {"views_publish_us_per_step": publish * 1e6, "views_recording_us_per_step": take * 1e6}


# The floor of a call that lists nodes: a bare rclpy process that waits until it sees the run's nodes (rmw_fastrtps
# learns node names from its transient-local ros_discovery_info topic, the topics from DDS discovery itself).
