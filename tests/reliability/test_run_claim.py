"""A run directory is claimed by one supervisor at a time, says while it runs that it does, and a run whose
supervisor was killed hard reads as interrupted to every tool until `run_graph.py --finish` writes what it
recorded: a bag that a reader not our own opens, and the trajectory up to the last whole step."""
import json
import os
import signal
import subprocess
import sys
import time

import pytest
from rosbags.rosbag2 import Reader

from graph_helpers import MODES, ROOT, start_graph, wait_graph_info
from hk_bringup.manifest import check_manifest
from hk_bringup.results import read_trace
from hk_bringup.rundir import LOCK, is_held

pytestmark = [pytest.mark.graph, pytest.mark.timeout(400)]
SCRIPTS = ROOT / "scripts"
SUPERVISORS = 6


def script(name, *args, timeout=120):
    return subprocess.run([sys.executable, str(SCRIPTS / name), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


@pytest.mark.parametrize("mode", MODES)
def test_many_supervisors_started_at_once_on_one_directory_exactly_one_runs(tmp_path, mode):
    run_dir = tmp_path / "run"
    procs = [start_graph(run_dir, "--steps", "1500", *MODES[mode]) for _ in range(SUPERVISORS)]
    ends = [(proc.wait(timeout=300), proc.stderr.read()) for proc in procs]
    codes = sorted(code for code, _ in ends)
    assert codes == [0] + [2] * (SUPERVISORS - 1), ends
    for code, err in ends:
        if code == 2:
            assert err.startswith(f"error: run directory {run_dir} is in use by pid ") and err.count("\n") == 1, err
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["complete"] and summary["steps"] == 1500
    assert len(list(run_dir.glob("hk_run_*.xml"))) == 1
    with Reader(run_dir / "bag") as reader:              # one recorder wrote it: its index reads
        assert reader.message_count > 1500
    status = json.loads((run_dir / "status.json").read_text())
    assert status["state"] == "complete" and status["pid"] in {p.pid for p in procs}
    check_manifest(run_dir, leave_out=(LOCK,))


def start_killed(run_dir, mode):
    """A long run, its supervisor killed with SIGKILL once its bag holds a few hundred steps (the nodes follow it);
    on the way, an --overwrite of the held directory is refused."""
    proc = start_graph(run_dir, "--steps", "19000", *MODES[mode])
    wait_graph_info(run_dir, proc)
    refused = script("run_graph.py", "--quiet", "--steps", "10", "--run-dir", run_dir, "--overwrite")
    assert refused.returncode == 2 and "is in use by pid" in refused.stderr, refused.stderr
    bag, deadline = run_dir / "bag" / "bag_0.mcap", time.monotonic() + 120
    while time.monotonic() < deadline and (not bag.exists() or bag.stat().st_size < 200_000):
        assert proc.poll() is None, proc.stderr.read()
        time.sleep(0.2)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    deadline = time.monotonic() + 30
    while is_held(run_dir) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not is_held(run_dir)


@pytest.mark.parametrize("mode", MODES)
def test_a_run_killed_hard_is_interrupted_to_every_tool_and_finish_writes_what_it_recorded(tmp_path, mode):
    run_dir = tmp_path / "run"
    start_killed(run_dir, mode)
    status = json.loads((run_dir / "status.json").read_text())
    assert status["state"] == "running" and not (run_dir / "summary.json").exists()
    for tool in (("bag_to_csv.py", run_dir / "bag"), ("plot_bag.py", run_dir / "bag"),
                 ("hkros2.py", "--run", run_dir, "node", "list"),
                 ("run_graph.py", "--rerun", run_dir, "--run-dir", tmp_path / "again"),
                 ("run_graph.py", "--steps", "10", "--run-dir", run_dir)):
        proc = script(*tool)
        assert proc.returncode in (1, 2), (tool, proc.stderr)
        assert "its run was interrupted (supervisor pid" in proc.stderr and "--finish" in proc.stderr, proc.stderr
        assert "Traceback" not in proc.stderr
    finished = script("run_graph.py", "--finish", run_dir)
    assert finished.returncode == 0, finished.stderr
    assert "finished" in finished.stdout and "reached step" in finished.stdout
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["complete"] is False and summary["steps"] > 100
    assert summary["interrupted"]["pid"] == status["pid"]
    trace = read_trace(run_dir / "trajectory.csv")
    assert len(trace) == summary["steps"]
    with Reader(run_dir / "bag") as reader:
        assert reader.message_count > summary["steps"]
    ended = json.loads((run_dir / "status.json").read_text())
    assert ended["state"] == "interrupted" and ended["reached_step"] == summary["steps"] - 1
    assert ended["pid"] == status["pid"] and ended["started"] == status["started"]
    check_manifest(run_dir, leave_out=(LOCK,))
    assert script("bag_to_csv.py", run_dir / "bag").returncode == 0
    again = script("run_graph.py", "--finish", run_dir)
    assert again.returncode == 2 and "not an interrupted run (it was finished already; status.json: interrupted)" \
        in again.stderr
