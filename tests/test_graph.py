"""The real ROS 2 graph, one process per node, checked from this separate test process."""
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml

from graph_helpers import (
    MODES,
    ONE_AT_A_TIME,
    ROOT,
    SHARED_STEPS,
    TOPICS,
    Probe,
    alive,
    interrupt,
    running_graph,
    start_graph,
    wait_for_step,
    wait_graph_info,
)
from hk_bringup.bag import read_arrays, read_bag
from hk_bringup.batch import Run
from hk_bringup.params import load_experiment
from hk_bringup.processes import fastdds_shm_files, leftover_shm_files
from hk_bringup.results import motor_columns, read_trace

pytestmark = [pytest.mark.graph, pytest.mark.timeout(240)]


@pytest.fixture(scope="module")
def live(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("live")
    shm_before = fastdds_shm_files()
    proc = start_graph(run_dir, "--steps", "19000")
    info = wait_graph_info(run_dir, proc)
    probe = Probe(info["domain_id"])
    for topic in TOPICS:
        probe.listen(f"/hk/{topic}")
    wait_for_step(run_dir, proc, probe, 0)
    probe.wait_matched()                             # the graph runs fast: count only from when all topics reach us
    wait_for_step(run_dir, proc, probe, max(700, probe.last_step + 300))   # past the H1-only minute: b changes
    probe.spin(1.0)                                  # take in what the other topics delivered meanwhile
    yield {"proc": proc, "info": info, "probe": probe, "run_dir": run_dir, "shm_before": shm_before}
    probe.close()
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)


@ONE_AT_A_TIME
def test_every_documented_topic_exists_with_its_type_and_labels(live):
    probe = live["probe"]
    types = dict(probe.node.get_topic_names_and_types())
    for topic, labels in TOPICS.items():
        assert types.get(f"/hk/{topic}") == ["std_msgs/msg/Float64MultiArray"], topic
        msg = probe.messages[f"/hk/{topic}"][-1]
        assert msg.layout.dim[0].label == ",".join(labels)
        assert len(msg.data) == len(labels)
    assert types.get("/clock") == ["rosgraph_msgs/msg/Clock"]
    assert types.get("/diagnostics") == ["diagnostic_msgs/msg/DiagnosticArray"]
    nodes = {name for name, ns in probe.node.get_node_names_and_namespaces() if ns == "/hk"}
    assert {"hk_sim", "hk_pre", "hk_h1", "hk_post", "hk_h2"} <= nodes


@ONE_AT_A_TIME
def test_observed_messages_satisfy_the_papers_equations(live):
    probe = live["probe"]
    by_step = {}
    for topic in ("wheel_velocities", "sensors_c", "motors_c", "motor_commands", "b"):
        for msg in probe.messages[f"/hk/{topic}"]:
            by_step.setdefault(int(msg.data[0]), {})[topic] = np.array(msg.data[1:])
    checked = 0
    for k, row in by_step.items():
        prev = by_step.get(k - 1, {})
        if k > 0 and {"wheel_velocities", "sensors_c"} <= set(row) and "b" in prev:
            assert np.allclose(row["sensors_c"] * prev["b"], row["wheel_velocities"], rtol=1e-12, atol=1e-15)
            checked += 1
        if {"motors_c", "motor_commands", "b"} <= set(row):
            assert np.allclose(row["motor_commands"], row["b"] * row["motors_c"], rtol=1e-12, atol=1e-15)
            checked += 1
    assert checked > 200
    b_values = {tuple(row["b"]) for row in by_step.values() if "b" in row}
    assert len(b_values) > 1, "H2 never changed b: the equations were only checked for b = 1"


@ONE_AT_A_TIME
def test_a_bad_parameter_is_refused_at_run_time_with_its_reason(live):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import GetParameters, SetParameters
    probe = live["probe"]

    def set_param(node, name, value: ParameterValue):
        req = SetParameters.Request(parameters=[Parameter(name=name, value=value)])
        return probe.call(SetParameters, f"/hk/{node}/set_parameters", req).results[0]

    bad = set_param("hk_h1", "eps", ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=-1.0))
    assert not bad.successful and "eps" in bad.reason
    wrong_type = set_param("hk_h1", "eps", ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="x"))
    assert not wrong_type.successful
    fixed = set_param("hk_h2", "paradigm", ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="m"))
    assert not fixed.successful
    good = set_param("hk_h1", "eps", ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=0.05))
    assert good.successful
    got = probe.call(GetParameters, "/hk/hk_h1/get_parameters", GetParameters.Request(names=["eps"]))
    assert got.values[0].double_value == 0.05
    step = probe.last_step
    wait_for_step(live["run_dir"], live["proc"], probe, step + 20)   # and the graph runs on


@ONE_AT_A_TIME
def test_sigint_stops_every_node_and_leaves_a_readable_run(live):
    proc, info, run_dir = live["proc"], live["info"], live["run_dir"]
    live["probe"].close()                      # the probe's own DDS participant has shared memory too
    took = interrupt(proc)
    assert proc.returncode == 130
    assert took < 5.0 + 1.0
    time.sleep(0.2)
    assert not any(alive(pid) for pid in info["pids"].values())
    assert not leftover_shm_files(live["shm_before"])
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["complete"] is False and summary["steps"] > 150
    assert len(read_trace(run_dir / "trajectory.csv")) == summary["steps"]
    topics = {t for t, _, _ in read_bag(run_dir / "bag")}
    assert "/hk/pose" in topics and "/clock" in topics


@pytest.mark.smoke                   # the fast tier's graph run: the whole chain, both modes, against the batch runner
@pytest.mark.parametrize("mode", MODES)
def test_lockstep_graph_is_bit_identical_to_the_batch_runner(shared_graph_runs, shared_batch, mode):
    graph = read_trace(shared_graph_runs[mode].dir / "trajectory.csv")
    batch, _ = shared_batch
    assert graph.shape == batch.shape == (SHARED_STEPS, batch.shape[1])
    assert np.array_equal(graph, batch)
    assert len({tuple(b) for b in motor_columns(graph, "b")}) > 1       # H2 steered: b changed during the run


def test_the_realtime_factor_can_be_changed_during_the_run(tmp_path):
    proc = start_graph(tmp_path, "--realtime", "--factor", "1", "--steps", "100000")
    try:
        info = wait_graph_info(tmp_path, proc)
        probe = Probe(info["domain_id"])
        probe.listen("/hk/pose")
        wait_for_step(tmp_path, proc, probe, 5)

        def rate(seconds: float) -> float:
            first = probe.last_step
            t0 = time.monotonic()
            probe.spin(seconds)
            return (probe.last_step - first) / (time.monotonic() - t0)
        slow = rate(2.0)
        out = subprocess.run([sys.executable, str(ROOT / "scripts" / "hkros2.py"), "--run", str(tmp_path), "param",
                              "set", "/hk/hk_sim", "realtime_factor", "10.0"], capture_output=True, text=True,
                             timeout=60)
        assert out.returncode == 0 and "successful" in out.stdout
        probe.spin(0.5)
        fast = rate(2.0)
        probe.close()
        assert 5 < slow < 15 and fast > 3 * slow, (slow, fast)      # 10 steps/s, then 100 on an idle machine
    finally:
        interrupt(proc)
    assert "realtime_factor 10: a control step every 0.01 s" in (tmp_path / "logs" / "hk_sim.log").read_text()


def test_a_short_run_says_what_it_covered_and_counts_no_test_it_did_not_reach(shared_graph_runs):
    run = shared_graph_runs["processes"]                      # 700 steps
    summary = json.loads((run.dir / "summary.json").read_text())
    assert summary["stages"] == ["H1 alone", "learning"]
    assert summary["test_windows"] == {"normal": "not reached", "defect": "not reached"}
    assert summary["goals_normal"] is None and summary["goals_defect"] is None
    assert summary["late_commands"] is None               # lock-step: no step goes without its own command
    # No banner of pybullet's anywhere: not on the command line, not in the simulator's log.
    assert "pybullet build time" not in run.stderr + (run.dir / "logs" / "hk_sim.log").read_text()
    assert "t = 60.0 s (step 600): learning" in (run.dir / "logs" / "hk_sim.log").read_text()


def test_the_command_line_refuses_what_would_be_ignored(capsys):

    import run_graph
    assert run_graph.main(["--factor", "2", "--steps", "10"]) == 2
    assert "--factor sets the pace of --realtime stepping" in capsys.readouterr().err
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--help"], capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0 and "one step is 0.1 s of simulated time" in " ".join(out.stdout.split())
    assert "pybullet build time" not in out.stdout + out.stderr


def test_realtime_stepping_follows_the_wall_clock(tmp_path):
    proc = start_graph(tmp_path, "--realtime", "--factor", "10", "--steps", "100")
    assert proc.wait(timeout=120) == 0, proc.stderr.read()
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["stepping"] == "realtime" and summary["steps"] >= 90
    assert 0.9 <= summary["stepping_s"] <= 5.0          # 10 simulated s at 10x real time take about 1 s
    log = (tmp_path / "logs" / "hk_sim.log").read_text()
    assert f"late commands held over: {summary['late_commands']}" in log


def test_a_realtime_run_that_falls_behind_says_so_while_it_runs_and_counts_it(tmp_path):
    # 200x real time is far beyond what the graph keeps up with (about 12x on a 2-core machine): most commands come
    # late, and the progress line, not only hk_sim's log, says so
    cmd = [sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--run-dir", str(tmp_path), "--no-figure",
           "--realtime", "--factor", "200", "--steps", "1500"]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    late = summary["late_commands"]
    assert late > 0 and f"late commands held over: {late}" in (tmp_path / "logs" / "hk_sim.log").read_text()
    assert "late commands held over" in out.stdout and "lower --factor" in out.stdout, out.stdout


def test_two_graphs_side_by_side_do_not_see_each_other(shared_graph_runs):
    a, b = shared_graph_runs.values()                          # (started together: one per mode)
    assert a.domain_id != b.domain_id
    # Crosstalk would double or mix messages; each run is exactly what one graph alone gives.
    assert np.array_equal(read_trace(a.dir / "trajectory.csv"), read_trace(b.dir / "trajectory.csv"))
    assert len(read_trace(a.dir / "trajectory.csv")) == SHARED_STEPS


def test_a_node_only_parameter_of_the_file_reaches_the_run_and_the_node(tmp_path):
    """`state_period` is hk_h1's own parameter, not part of any core configuration: it must not be dropped."""
    config = tmp_path / "params.yaml"
    config.write_text((ROOT / "config" / "paper.yaml").read_text()
                      + "/**/hk_h1:\n  ros__parameters:\n    state_period: 5\n")
    proc = start_graph(tmp_path / "run", "--config", str(config), "--steps", "40")
    assert proc.wait(timeout=90) == 0, proc.stderr.read()
    assert yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())["/**/hk_h1"]["ros__parameters"][
        "state_period"] == 5
    arrays, _ = read_arrays(tmp_path / "run" / "bag", {"h1_state": TOPICS["h1_state"]})
    assert [int(d[0]) for _, d in arrays["h1_state"]] == list(range(0, 40, 5))


@pytest.mark.parametrize("mode", ["composed", "processes"])
def test_the_benchmarks_floor_graph_carries_the_graphs_messages(tmp_path, mode):
    """scripts/floor_graph.py, the floor bench.py sets beside the graph: the same topics, one message of each per
    step (h1_state every 10th), recorded as the graph records them."""
    steps = 100
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "floor_graph.py"), "--steps", str(steps), "--out",
                          str(tmp_path), *(["--composed"] if mode == "composed" else [])],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    floor = json.loads(out.stdout)
    assert floor["mode"] == mode and floor["steps_per_s"] > 0 and floor["work_us_per_step"] > 0
    counts = {}
    for topic, _, _ in read_bag(tmp_path / "bag"):
        counts[topic] = counts.get(topic, 0) + 1
    assert set(counts) == {f"/hk/{t}" for t in TOPICS} | {"/clock"}
    for topic, n in counts.items():
        want = steps // 10 if topic == "/hk/h1_state" else steps
        assert want - 1 <= n <= want, (topic, n)          # (the last step's may come after the stop)


def test_an_interrupted_composed_run_keeps_its_trajectory_from_the_containers_bag(tmp_path):
    """Composed, the recorder is in the container and the supervisor reads the trajectory from its bag: after a
    SIGINT the trace holds every step the bag holds whole, and they are the batch runner's."""
    with running_graph(tmp_path, 150, "--composed", "--seed", "2") as (proc, _, _):   # under way: past step 150
        interrupt(proc)
    assert proc.returncode == 130, proc.stderr.read()
    summary = json.loads((tmp_path / "summary.json").read_text())
    graph = read_trace(tmp_path / "trajectory.csv")
    assert summary["complete"] is False and summary["steps"] == len(graph) > 100
    run = Run(load_experiment(ROOT / "config" / "paper.yaml", seed=2))
    batch = np.array([run.step() for _ in range(len(graph))])
    run.close()
    assert np.array_equal(graph, batch)


def test_the_learned_h2_runs_in_the_graph_by_one_line_and_equals_the_batch_runner(tmp_path):
    """config/learned.yaml differs from the paper's by `paradigm: c`: the H2 node runs the policy that
    scripts/train_h2.py trained in the Gymnasium environment."""
    config = ROOT / "config" / "learned.yaml"
    assert "paradigm: c" in config.read_text()
    steps = 700
    proc = start_graph(tmp_path, "--config", str(config), "--steps", str(steps))
    assert proc.wait(timeout=180) == 0, proc.stderr.read()
    graph = read_trace(tmp_path / "trajectory.csv")
    run = Run(load_experiment(config))
    batch = np.array([run.step() for _ in range(steps)])
    run.close()
    assert np.array_equal(graph, batch)
    b = motor_columns(graph, "b")[600:]                   # set by the policy after the H1 minute
    assert len(np.unique(b.round(6), axis=0)) > 3


@pytest.mark.timeout(240)
def test_a_stopped_run_says_stopped_everywhere_and_verify_reruns_the_steps_it_reached(tmp_path):
    with running_graph(tmp_path / "run", 200) as (proc, info, probe):
        interrupt(proc)
    assert proc.returncode == 130
    err = proc.stderr.read()
    assert "stopped by a signal (status.json: stopped)" in err and "it needs no --finish" in err
    run = tmp_path / "run"
    assert json.loads((run / "status.json").read_text())["state"] == "stopped"
    reached = json.loads((run / "summary.json").read_text())["steps"]
    assert reached == len(read_trace(run / "trajectory.csv")) >= 200
    script = [sys.executable, str(ROOT / "scripts" / "run_graph.py")]
    finish = subprocess.run([*script, "--finish", str(run)], capture_output=True, text=True, timeout=60)
    assert finish.returncode == 2 and "not an interrupted run (it was stopped by a signal and ended whole; " \
        "status.json: stopped)" in finish.stderr
    verify = subprocess.run([*script, "--verify", str(run), "--run-dir", str(tmp_path / "again"), "--quiet",
                             "--no-figure"], capture_output=True, text=True, timeout=200)
    assert verify.returncode == 0, verify.stderr
    assert f"was stopped after {reached} steps (status.json): the rerun runs those {reached}" in verify.stderr
    assert f"identical to {run}'s ({reached} steps)" in verify.stdout
