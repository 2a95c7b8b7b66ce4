"""The graph on the MuJoCo robot through the bridge: late steps per real-time factor, a node's death to the
zero command, the bridge's CPU."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from .common import ROOT, bench, spread, timed

ROBOT_FACTORS = (2.0, 4.0, 6.0, 8.0, 12.0, 16.0)


def _robot_run(tmp: Path, factor: float, steps: int, composed: bool) -> dict:
    """One run of config/mujoco.yaml on the MuJoCo robot at real-time ``factor``: its summary."""

    import yaml
    graph = yaml.safe_load((ROOT / "config" / "mujoco_graph.yaml").read_text())
    graph["nodes"][0]["params"]["real_time_factor"] = factor
    (tmp / "graph.yaml").write_text(yaml.safe_dump(graph))
    run_dir = tmp / f"run_{factor:g}_{'composed' if composed else 'processes'}"
    subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--config",
                    str(ROOT / "config" / "mujoco.yaml"), "--graph", str(tmp / "graph.yaml"), "--realtime",
                    "--steps", str(steps), "--run-dir", str(run_dir), "--quiet", "--no-figure",
                    *(["--composed"] if composed else [])], check=True, capture_output=True)
    return json.loads((run_dir / "summary.json").read_text())


def _zero_after_death(tmp: Path, node: str) -> float:
    """Wall seconds from SIGKILL of ``node`` to the MuJoCo robot's first all-zero command."""

    from std_msgs.msg import Float64MultiArray

    from hk_robot.node import RELIABLE
    sys.path.insert(0, str(ROOT / "tests"))
    from graph_helpers import Probe
    run_dir = tmp / f"death_{node}_{time.monotonic_ns()}"
    config = ROOT / "config"
    proc = subprocess.Popen([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--config",
                             str(config / "mujoco.yaml"), "--graph", str(config / "mujoco_graph.yaml"), "--realtime",
                             "--steps", "100000", "--run-dir", str(run_dir), "--quiet", "--no-figure"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        while not (run_dir / "graph.json").exists():
            time.sleep(0.1)
        info = json.loads((run_dir / "graph.json").read_text())
        probe = Probe(info["domain_id"])
        got = []
        probe.node.create_subscription(Float64MultiArray, "/wheel_velocity_controller/commands",
                                       lambda m: got.append((time.monotonic(), any(m.data))), RELIABLE)
        deadline = time.monotonic() + 120
        while sum(moving for _, moving in got) < 100:
            if time.monotonic() > deadline:
                raise RuntimeError("the MuJoCo robot got no commands within 120 s")
            probe.spin(0.1)
        killed = time.monotonic()
        os.kill(info["pids"][node], signal.SIGKILL)
        while not [t for t, moving in got if t > killed and not moving]:
            if time.monotonic() > killed + 10:
                raise RuntimeError(f"no zero command within 10 s of killing {node}")
            probe.spin(0.005)
        probe.close()
        return next(t for t, moving in got if t > killed and not moving) - killed
    finally:
        proc.wait(timeout=30)


@bench
def robot(args) -> dict:
    """The graph on the MuJoCo robot through the bridge: for each real-time factor, the share of late steps (a
    command that came after its step's time) in a run of --steps steps, one process per node and composed, and the
    highest factor under 1 %; beside them the MuJoCo robot's own ceiling (stepping and publishing, in one process,
    nothing reading) and MuJoCo stepping the model alone; the bridge's CPU a control step (its tick and its command,
    in one process, publishing to nobody); and the wall time from a node's death to the robot's zero command."""
    import tempfile

    from hk_mujoco.robot import MujocoRobot
    out: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for composed in (False, True):
            mode = "composed" if composed else "processes"
            best = 0.0
            for factor in ROBOT_FACTORS:
                summary = _robot_run(tmp, factor, args.steps, composed)
                late = summary["late_commands"] / summary["steps"]
                out[f"late_share_{mode}_at_{factor:g}x"] = late
                out[f"pace_{mode}_at_{factor:g}x"] = summary["simulated_s"] / summary["stepping_s"]   # what it got
                if late < 0.01:
                    best = factor
            out[f"highest_factor_under_1pct_late_{mode}"] = best
        robot_ = MujocoRobot()
        steps_per_period = round(0.01 / robot_.model.opt.timestep)
        alone = timed(lambda: robot_.step(steps_per_period * 1000), 1)
        out["mujoco_alone_x_real_time"] = 10.0 / alone               # 1000 periods of 0.01 s
        out["robot_node_ceiling_x_real_time"] = 0.01 / _robot_node_period_s()
        deaths = [_zero_after_death(tmp, node) for node in ("hk_h1", "hk_h2", "hk_pre")]
        out["node_death_to_zero_command_s"] = spread(deaths)
    out["bridge_cpu_per_step_us"] = _bridge_step_us()
    out["target"] = ("the 30-run study (2100 s simulated each) within an hour on 2 cores: 30 x 2100 s at the "
                     "highest factor, two runs at a time")
    return out


def _robot_node_period_s() -> float:
    """Wall seconds the MuJoCo robot node spends on one 0.01 s period (its steps and its three messages)."""
    import rclpy

    from hk_mujoco.node import MujocoRobotNode
    rclpy.init()
    try:
        node = MujocoRobotNode()
        node.factor = 1e9                                          # as fast as it can: on_timer catches up
        t0, n = time.perf_counter(), 0
        while time.perf_counter() - t0 < 2.0:
            node.on_timer()
            n += 10
        period = (time.perf_counter() - t0) / n
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
    return period


def _bridge_step_us() -> float:
    """CPU microseconds of the bridge's work a control step: publishing x^R, pose and task, and sending one command."""
    import rclpy
    from rclpy.parameter import Parameter

    from hk_robot.bridge import Pose
    from hk_robot.node import RobotBridge
    rclpy.init()
    try:
        joints = ["a", "b", "c", "d"]
        node = RobotBridge(parameter_overrides=[Parameter(k, value=v) for k, v in {
            "motors": ["fl", "fr", "rl", "rr"], "stepping": "realtime", "joints": joints}.items()])
        node.reading, node.pose = np.zeros(4), Pose(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        node.reading_at = node.pose_at = node.wall_now()
        node.started_at, node.step = node.wall_now(), None
        t0, n = time.process_time(), 2000
        for k in range(n):
            node.on_tick()
            node.on_command(k, [0.3, 0.3, 0.3, 0.3])
        cost = (time.process_time() - t0) / n * 1e6
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
    return cost
