"""The framework on a robot it never simulated: the MuJoCo four-wheeler (hk_mujoco, standard interfaces only)
steered through the robot bridge (hk_robot) in the simulator's place, from a parameters file and a graph file."""
import json
import subprocess
import sys

import mujoco
import numpy as np
import pytest
import yaml

from graph_helpers import ROOT, refused_at_once
from hk_bringup.graph import users_sections
from hk_bringup.params import load_experiment
from hk_bringup.results import columns, motor_columns, read_trace
from hk_mujoco import model
from hk_mujoco.robot import MujocoRobot
from hk_sim.bodies.nimm4 import Nimm4

CONFIG, GRAPH = ROOT / "config" / "mujoco.yaml", ROOT / "config" / "mujoco_graph.yaml"


def test_the_mujoco_robot_has_the_nimm4s_dimensions_and_masses():
    robot = MujocoRobot()
    m = robot.model
    assert np.isclose(m.body("base_link").mass[0], Nimm4.BODY_MASS)
    for name, offset in zip(model.WHEELS, Nimm4.WHEEL_OFFSETS):      # fl, fr, rl, rr
        body = m.body(name.removesuffix("_joint"))
        assert np.isclose(body.mass[0], Nimm4.WHEEL_MASS) and np.allclose(body.pos, offset)
        assert np.isclose(m.geom_size[m.body_geomadr[body.id]][0], Nimm4.WHEEL_RADIUS)
    assert np.isclose(model.RIDE_HEIGHT, Nimm4.RIDE_HEIGHT)
    robot.command({j: 15.0 for j in model.WHEELS})                    # full command: 15 rad/s, as the Nimm4's
    robot.step(400)
    (x, y, _), _, linear, _ = robot.base_pose()
    _, rates, _ = robot.joint_states()
    assert np.allclose(rates, 15.0, atol=0.5) and x > 2.0 and abs(y) < 0.1 and linear[0] > 2.0
    assert mujoco.__version__ == "4.0.0"


def test_the_bridges_parameters_are_read_from_the_experiments_file_and_checked_before_anything_starts(tmp_path):
    cfg = load_experiment(CONFIG, swapped=users_sections(GRAPH))
    bridge = cfg.node_params["hk_sim"]
    assert bridge["joints"][0] == "front_left_wheel_joint" and bridge["use_sim_time"] is True
    assert cfg.motors == ("fl", "fr", "rl", "rr")
    text = CONFIG.read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("    pose_topic:", "    pose_topik:"))
    assert "unknown key(s) 'pose_topik' (did you mean 'pose_topic'?)" in refused_at_once(
        tmp_path / "r1", "--config", str(bad), "--graph", str(GRAPH), "--realtime")
    bad.write_text(text.replace("rear_right_wheel_joint]\n    max", "]\n    max").replace(
        ", rear_right_wheel_joint]\n    max_wheel_rate", "]\n    max_wheel_rate"))
    assert "'joints' must name one joint per motor (4: fl, fr, rl, rr)" in refused_at_once(
        tmp_path / "r2", "--config", str(bad), "--graph", str(GRAPH), "--realtime")
    assert "keeps its own time: run it with --realtime" in refused_at_once(
        tmp_path / "r3", "--config", str(CONFIG), "--graph", str(GRAPH))
    # The bridge's keys belong to the bridge: with the simulator in the graph they are nobody's.
    assert "unknown key(s)" in refused_at_once(tmp_path / "r4", "--config", str(CONFIG))
    graph = yaml.safe_load(GRAPH.read_text())
    graph["nodes"][1]["name"] = "bridge"
    (tmp_path / "g.yaml").write_text(yaml.safe_dump(graph))
    assert "hk_robot.node takes the place of node hk_sim: name it so" in refused_at_once(
        tmp_path / "r5", "--config", str(CONFIG), "--graph", str(tmp_path / "g.yaml"), "--realtime")
    # A robot keeps its own pace: the simulator's --factor is refused, not recorded and ignored.
    assert "--factor is the simulator's, and " in refused_at_once(
        tmp_path / "r6", "--config", str(CONFIG), "--graph", str(GRAPH), "--realtime", "--factor", "4")
    bad.write_text(text.replace("    pose_topic: /odom", "    pose_topic: /odom\n    realtime_factor: 4.0"))
    assert "unknown key(s) 'realtime_factor'" in refused_at_once(
        tmp_path / "r7", "--config", str(bad), "--graph", str(GRAPH), "--realtime")
    # A defect of the robot's physics is the robot's to give: refused before anything starts, not by the node.
    bad.write_text(text.replace("    defect_time: 1300.0", "    defect_time: 1300.0\n    defect: stuck_wheel"))
    assert "node hk_sim: 'defect' = 'stuck_wheel' is not in what the bridge forwards" in refused_at_once(
        tmp_path / "r8", "--config", str(bad), "--graph", str(GRAPH), "--realtime")


@pytest.mark.graph
@pytest.mark.timeout(300)
def test_the_paper_s_graph_steers_the_mujoco_robot_through_the_bridge(tmp_path):
    run_dir = tmp_path / "run"
    graph = yaml.safe_load(GRAPH.read_text())
    graph["nodes"][0]["params"]["real_time_factor"] = 2.0     # (half the file's 4x: the suite loads both cores)
    graph_file = tmp_path / "graph.yaml"
    graph_file.write_text(yaml.safe_dump(graph))
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--config", str(CONFIG),
                          "--graph", str(graph_file), "--realtime", "--quick", "--steps", "500", "--run-dir",
                          str(run_dir), "--quiet", "--no-figure"], capture_output=True, text=True, timeout=280)
    assert out.returncode == 0, out.stderr
    summary = json.loads((run_dir / "summary.json").read_text())
    trace = read_trace(run_dir / "trajectory.csv")
    assert summary["complete"] and summary["steps"] == 500 == len(trace)
    assert isinstance(summary["late_commands"], int) and summary["late_commands"] < 250
    assert {n["name"]: n["module"] for n in summary["node_sources"]}["hk_sim"] == "hk_robot.node"
    x, y = columns(trace, "x", "y").T
    assert np.sum(np.hypot(np.diff(x), np.diff(y))) > 5.0                  # H1 found motion on the robot
    assert np.ptp(motor_columns(trace, "b")) > 0                           # and H2 steered it (learning from 20 s)
    assert not (run_dir / "robot.urdf").exists()                          # the robot describes itself
    assert "wheels stopped: the run is over" in (run_dir / "logs" / "hk_sim.log").read_text()


@pytest.mark.graph
@pytest.mark.timeout(300)
def test_a_robot_started_by_hand_before_the_graph_is_steered_and_stopped_at_the_end(tmp_path):
    import os
    import signal

    from graph_helpers import domain_for_a_robot
    domain = domain_for_a_robot(tmp_path)
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    robot = subprocess.Popen([sys.executable, "-m", "hk_mujoco.node", "--ros-args", "-p", "real_time_factor:=4.0",
                              "-p", "defect:=heavy_chassis", "-p", "defect_time:=10.0"],  # (a fault of its own)
                             env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             start_new_session=True)
    try:
        out = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--config", str(CONFIG),
                              "--graph", str(ROOT / "config" / "robot_graph.yaml"), "--realtime", "--quick",
                              "--steps", "300", "--domain-id", str(domain), "--run-dir", str(tmp_path / "run"),
                              "--quiet", "--no-figure"], capture_output=True, text=True, timeout=240)
        assert out.returncode == 0, out.stderr
        trace = read_trace(tmp_path / "run" / "trajectory.csv")
        assert len(trace) == 300 and np.ptp(columns(trace, "x")) > 0.5
    finally:
        os.killpg(robot.pid, signal.SIGINT)
        robot.wait(timeout=30)
    assert "defect in force at 10.0" in robot.stdout.read()


def test_the_mujoco_robot_refuses_a_fault_it_does_not_have_in_one_line():
    out = subprocess.run([sys.executable, "-m", "hk_mujoco.node", "--ros-args", "-p", "defect:=weak_motr"],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode != 0
    assert "bad parameters: defect must be one of invert, invert_side" in out.stderr + out.stdout


@pytest.mark.graph
@pytest.mark.timeout(300)
@pytest.mark.parametrize("stop", ["hk_sim", "hk_pre", "hk_h1", "hk_post", "hk_h2", "interrupt"])
def test_the_robot_gets_zero_commands_when_a_node_dies_or_the_run_is_interrupted(tmp_path, stop):
    """hk_sim is the bridge itself, killed hard: the supervisor commands zero on the robot's topic."""
    import os
    import signal
    import time

    from std_msgs.msg import Float64MultiArray

    from graph_helpers import Probe, start_graph, wait_graph_info
    from hk_robot.node import RELIABLE
    proc = start_graph(tmp_path, "--config", str(CONFIG), "--graph", str(GRAPH), "--realtime", "--quick",
                       "--steps", "100000")
    info = wait_graph_info(tmp_path, proc)
    probe = Probe(info["domain_id"])
    got = []          # (when the bridge sent it, on the system clock; its rates): the probe's own latency aside
    probe.node.create_subscription(Float64MultiArray, "/wheel_velocity_controller/commands",
                                   lambda m, info: got.append((info["source_timestamp"] * 1e-9, list(m.data))),
                                   RELIABLE)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and sum(any(c) for _, c in got) < 30:    # the chain is driving
            probe.spin(0.1)
        assert sum(any(c) for _, c in got) >= 30, "the robot got no commands"
        stopped = time.time()
        if stop == "interrupt":
            os.killpg(proc.pid, signal.SIGINT)
        else:
            os.kill(info["pids"][stop], signal.SIGKILL)
        while time.time() < stopped + 3 and not [c for t, c in got if t > stopped and not any(c)]:
            probe.spin(0.02)
        zeros = [t for t, c in got if t > stopped and not any(c)]
        assert zeros, "no zero command within 3 s"
        zero = zeros[0]
        # Within the watchdog period (0.3 s) and one control period (0.1 s of the robot's clock at 4x: 0.025 s),
        # with a margin for this shared machine's scheduling.
        assert zero - stopped < 0.3 + 0.025 + 0.2, zero - stopped
        proc.wait(timeout=30)
        probe.spin(0.3)
        assert not any(got[-1][1])                     # and the last word the robot got was zero
    finally:
        probe.close()
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)


def test_the_docs_parameters_files_for_a_robot_load_as_written(tmp_path):
    import re
    blocks = re.findall(r"```yaml\n(.*?)```", (ROOT / "docs" / "robots.md").read_text(), re.S)
    assert len(blocks) == 2
    for i, block in enumerate(blocks):
        path = tmp_path / f"robot{i}.yaml"
        path.write_text(block)
        cfg = load_experiment(path, swapped=users_sections(ROOT / "config" / "robot_graph.yaml"))
        assert len(cfg.node_params["hk_sim"]["joints"]) == len(cfg.motors)


@pytest.mark.graph
@pytest.mark.slow
@pytest.mark.timeout(400)
def test_the_study_script_runs_h_p_and_m_resumably_and_tabulates_them(tmp_path):
    import robots
    out = tmp_path / "study"
    args = ["--quick", "--seeds", "1", "--factor", "8", "--composed", "--out", str(out)]
    assert robots.main(args) == 0
    rows = (out / "results.csv").read_text().splitlines()
    assert rows[0] == ",".join(robots.COLUMNS) and len(rows) == 1 + 3
    assert {r.split(",")[0] for r in rows[1:]} == {"h", "p", "m"}
    report = (out / "report.md").read_text()
    assert "the quick schedule" in report and "| p |" in report and (out / "goals.png").stat().st_size > 10_000
    stamps = {p: (out / "runs" / f"{p}_s1" / "summary.json").stat().st_mtime_ns for p in robots.PARADIGMS}
    assert robots.main(args) == 0                                          # resumed: nothing run again
    assert stamps == {p: (out / "runs" / f"{p}_s1" / "summary.json").stat().st_mtime_ns for p in robots.PARADIGMS}
    behaviour = (out / "behaviour.csv").read_text().splitlines()
    assert behaviour[0].startswith("body,seed,share_left") and len(behaviour) == 2
    assert "| straight |" in (out / "report.md").read_text()
    with pytest.raises(SystemExit, match="its own --out"):      # another robot's runs are not mixed into these
        robots.main([*args, "--robot", "wheel_friction=0.3"])


def test_the_study_script_refuses_a_robot_parameter_the_robot_does_not_have(capsys):
    import robots
    for bad, says in ((["--robot", "wheel_fricton=0.3"], "wheel_fricton is no parameter of the MuJoCo robot"),
                      (["--robot", "wheel_friction"], "give KEY=VALUE"), (["--factor", "0"], "must be positive")):
        with pytest.raises(SystemExit):
            robots.parse_args(bad)
        assert says in capsys.readouterr().err


def test_the_turn_response_compares_both_bodies_for_every_command_and_follows_the_robots_friction():
    import robots
    rows = robots.turning({})
    assert [(r["body"], r["cmd_left"], r["cmd_right"]) for r in rows] == [
        (body, *cmd) for cmd in robots.TURN_COMMANDS for body in ("hk_sim nimm4", "mujoco")]
    assert all(np.isfinite([r["wheel_ratio"], r["yaw_rate"], r["speed"]]).all() for r in rows)
    assert all(r["yaw_rate"] > 0 for r in rows)                               # the left side slower: a left turn
    slippery = robots.turning({"wheel_friction": 0.3})
    assert [r["yaw_rate"] for r in slippery if r["body"] == "hk_sim nimm4"] == [
        r["yaw_rate"] for r in rows if r["body"] == "hk_sim nimm4"]
    assert [r["yaw_rate"] for r in slippery if r["body"] == "mujoco"] != [
        r["yaw_rate"] for r in rows if r["body"] == "mujoco"]


def test_its_faults_are_the_simulators_by_name_and_strength():
    from hk_mujoco.faults import BRAKE_GAIN as ROBOT_BRAKE
    from hk_mujoco.faults import STRENGTHS
    from hk_sim.defects import BRAKE_GAIN, DEFECTS
    assert {n: (d.strength, None if d.strength is None else d.bounds) for n, d in DEFECTS.items()} == STRENGTHS
    assert ROBOT_BRAKE == BRAKE_GAIN


def test_the_progress_line_on_a_robot_names_what_can_help_and_the_defect_in_force(tmp_path):
    from hk_bringup.supervisor import Supervisor
    cfg = load_experiment(CONFIG, swapped=users_sections(GRAPH)).with_changes(sim={"defect_time": 0.0})
    said = []
    sup = Supervisor(cfg, tmp_path / "run", GRAPH, stepping="realtime", progress=said.append)
    sup.reports["hk_sim"] = {"late_commands": "5"}
    sup.trajectory.newest = 100
    sup.report(0.0)
    assert "on the robot" in said[-1] and "the defect in force" in said[-1]
    assert "the chain answers slower than the robot's control period" in said[-1] and "--factor" not in said[-1]
