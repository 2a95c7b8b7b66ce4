"""Every command a config file's header gives runs as written (here on the quick schedule and a few hundred steps);
on a robot, the run directory says what ran on the robot's side: the bridge's parameters, every one, and none of
the simulator's that it ignores; and the defect of the defective test is said before the run starts. (A simulated
body's run is only run: its graph's tests are tests/test_graph.py's and tests/test_engines.py's.)"""
import json
import re
import shlex
import subprocess
import sys

import numpy as np
import pytest
import yaml

from graph_helpers import ROOT
from hk_bringup.results import columns, motor_columns, read_trace
from hk_robot.config import BridgeParams

PLACEHOLDER = "my_robot.yaml"          # config/robot_graph.yaml's command: for a robot of your own (docs/robots.md)
STEPS = 300


def header_commands() -> list[str]:
    """The run_graph.py commands of every config file's header comment, once each, continuation lines joined."""
    found = {}
    for path in sorted((ROOT / "config").glob("*.yaml")):
        text = re.sub(r"\\\n#\s*", " ", path.read_text())
        for line in text.splitlines():
            m = re.match(r"#\s+(\.venv/bin/python scripts/run_graph\.py .*)$", line)
            if m:
                found.setdefault(" ".join(m[1].split()), path.name)
    return list(found)


COMMANDS = header_commands()


def test_the_config_headers_give_their_commands():
    assert len(COMMANDS) >= 5 and all("--realtime" in c for c in COMMANDS if "--graph" in c)
    assert [c for c in COMMANDS if PLACEHOLDER in c] == [
        ".venv/bin/python scripts/run_graph.py --config my_robot.yaml --graph config/robot_graph.yaml --realtime "
        "--domain-id 42"]


@pytest.mark.graph
@pytest.mark.timeout(200)
@pytest.mark.parametrize("command", [c for c in COMMANDS if PLACEHOLDER not in c])
def test_a_config_headers_command_runs_as_written(tmp_path, command):
    args = shlex.split(command)[2:]
    config = args[args.index("--config") + 1]
    no_defect = config.endswith("_sides.yaml")             # (one of them also shows --no-defect)
    run_dir = tmp_path / "run"
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), *args, "--quick", "--steps",
                          str(STEPS), "--run-dir", str(run_dir), "--no-figure",
                          *(["--no-defect"] if no_defect else [])],
                         cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert out.returncode == 0, out.stderr
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["complete"] and summary["steps"] == STEPS
    trace = read_trace(run_dir / "trajectory.csv")
    assert np.ptp(motor_columns(trace, "wheel")) > 0                      # the robot's wheels, read
    if "--graph" not in args:                                             # a simulated body: no robot side
        return
    sim = yaml.safe_load((run_dir / "config.yaml").read_text())["/**/hk_sim"]["ros__parameters"]
    # The robot's side as it ran: what the bridge reads of the simulator's section and every parameter of its own.
    own = [k for k in BridgeParams.__dataclass_fields__ if k not in ("seed", "stepping", "motors")]
    assert set(sim) - {"use_sim_time"} == set(BridgeParams.SIM_KEYS) | {k for k in own if sim.get(k, []) != []}
    for key in ("watchdog_s", "stale_s", "max_wheel_accel", "start_timeout_s", "estop_topic", "pose_frame"):
        assert key in sim
    assert not {"wheel_speed", "max_torque", "obstacles", "realtime_factor", "gui"} & set(sim)
    notice = "on the robot: the defect 'invert' on motor 1"
    if no_defect:
        assert sim["defect_time"] == -1.0 and notice not in out.stdout
    else:
        assert sim["defect_time"] == 155.0 and f"{notice} (fr) from 155 s" in out.stdout
    if "joint_motors" in sim:                               # two motors, each over its side's two wheels
        header = (run_dir / "trajectory.csv").read_text().partition("\n")[0].split(",")
        assert [c for c in header if c.startswith("cmd_")] == ["cmd_l", "cmd_r"]
        x, y = columns(trace, "x", "y").T
        assert np.sum(np.hypot(np.diff(x), np.diff(y))) > 1.0


@pytest.mark.graph
@pytest.mark.timeout(60)
def test_the_kinematic_robot_started_by_hand_as_its_docstring_says_publishes_its_wheels(tmp_path):
    import os
    import signal
    import time

    from sensor_msgs.msg import JointState

    import hk_robot.kinematic_robot as kinematic
    from graph_helpers import Probe
    from hk_bringup.processes import DomainLock
    command = next(line.strip() for line in kinematic.__doc__.splitlines() if line.strip().startswith(".venv/"))
    lock = DomainLock(None, tmp_path)
    env = {**os.environ, "ROS_DOMAIN_ID": str(lock.domain_id), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    robot = subprocess.Popen([sys.executable, *shlex.split(command)[1:]], cwd=ROOT, env=env, text=True,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
    probe = Probe(lock.domain_id)
    got = []
    probe.node.create_subscription(JointState, "/joint_states", got.append, 10)
    try:
        deadline = time.monotonic() + 30
        while not got and time.monotonic() < deadline:
            probe.spin(0.1)
        assert got and list(got[-1].name) == kinematic.JOINTS
    finally:
        probe.close()
        os.killpg(robot.pid, signal.SIGINT)
        robot.wait(timeout=20)
        lock.release()
    assert "following their commands exactly, at 4x real time" in robot.stdout.read()
