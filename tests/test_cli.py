"""scripts/hkros2.py against a live graph: the verbs of the stock ros2 CLI, finding the graph, and its errors."""
import json
import os
import subprocess
import sys
import time

import pytest

from graph_helpers import ROOT, interrupt, start_graph, wait_graph_info

pytestmark = pytest.mark.timeout(240)
HKROS2 = str(ROOT / "scripts" / "hkros2.py")


def hkros2(*args, env=None):
    proc = subprocess.run([sys.executable, HKROS2, *args], capture_output=True, text=True, timeout=90, env=env)
    return proc.returncode, proc.stdout, proc.stderr


def cli(run_dir, *args):
    code, out, _ = hkros2("--run", str(run_dir), *args)
    return code, out


@pytest.fixture(scope="module")
def graph(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("cli")
    proc = start_graph(run_dir, "--steps", "19000")
    wait_graph_info(run_dir, proc)
    yield run_dir
    interrupt(proc)


def test_node_and_topic_verbs(graph):
    info = json.loads((graph / "graph.json").read_text())
    code, out = cli(graph, "node", "list")
    # Every node the run names, the recorder too, however long discovery takes.
    assert code == 0 and set(out.split()) == {f"/hk/{n}" for n in info["nodes"]} and "/hk/hk_recorder" in out
    code, out = cli(graph, "node", "info", "/hk/hk_h1")
    assert code == 0 and out.startswith("/hk/hk_h1\n  Subscribers:\n    /hk/sensors_c: std_msgs/msg/Float64MultiArray")
    assert "  Publishers:\n" in out and "    /hk/motors_c: std_msgs/msg/Float64MultiArray" in out
    assert "    /hk/hk_h1/set_parameters: rcl_interfaces/srv/SetParameters" in out
    code, out = cli(graph, "topic", "list", "-t")
    assert code == 0 and "/hk/b [std_msgs/msg/Float64MultiArray]" in out and "/clock [rosgraph_msgs/msg/Clock]" in out
    code, out = cli(graph, "topic", "info", "/hk/motor_commands")
    assert code == 0 and "Publisher count: 1" in out
    code, out = cli(graph, "topic", "echo", "/hk/b", "--once")
    assert code == 0 and "step,b_fl,b_fr,b_rl,b_rr" in out and "data:" in out
    code, out = cli(graph, "topic", "hz", "/hk/pose", "--window", "1.5")
    assert code == 0 and float(out.split("average rate:")[1].split()[0]) > 10.0


def test_an_unknown_topic_or_node_is_named_once_the_graph_is_known(graph):
    t0 = time.monotonic()
    code, _, err = hkros2("--run", str(graph), "--timeout", "60", "topic", "echo", "/hk/nosuch", "--once")
    assert code == 1 and "Unknown topic '/hk/nosuch'" in err
    assert time.monotonic() - t0 < 30.0          # answered when the run's nodes were found, not at the timeout
    code, _, err = hkros2("--run", str(graph), "node", "info", "/hk/nosuch")
    assert code == 1 and "Unable to find node '/hk/nosuch'" in err


def test_param_verbs(graph):
    code, out = cli(graph, "param", "list", "/hk/hk_h1")
    assert code == 0 and "  eps" in out.splitlines()
    assert cli(graph, "param", "get", "/hk/hk_h1", "eps") == (0, "Double value is: 0.1\n")
    code, out = cli(graph, "param", "set", "/hk/hk_h1", "eps", "-1.0")
    assert code == 1 and "failed" in out
    code, out = cli(graph, "param", "set", "/hk/hk_h1", "eps", "1")
    assert code == 1 and "write 1.0 for a floating-point parameter" in out
    assert cli(graph, "param", "set", "/hk/hk_h1", "eps", "0.07") == (0, "Set parameter successful\n")
    # rclpy's own parameters are rclpy's to check: the node's validation leaves them alone.
    assert cli(graph, "param", "set", "/hk/hk_h1", "use_sim_time", "false") == (0, "Set parameter successful\n")
    assert cli(graph, "param", "get", "/hk/hk_h1", "eps") == (0, "Double value is: 0.07\n")


def test_without_a_run_or_domain_it_finds_the_running_graph(graph):
    env = {k: v for k, v in os.environ.items() if k != "ROS_DOMAIN_ID"}
    code, out, err = hkros2("node", "list", env=env)
    # The one running graph is taken and named; with others running too, all are listed to pick from.
    assert str(graph.resolve()) in err, err
    assert (code == 0 and "/hk/hk_sim" in out) or (code == 1 and "graphs are running" in err)


def test_a_bad_run_directory_or_command_is_a_clear_error(tmp_path):
    code, out, err = hkros2("--run", str(tmp_path / "nonexistent"), "node", "list")
    assert code == 1 and "no readable graph.json" in err and "Traceback" not in err
    code, out, err = hkros2("--run", str(tmp_path), "node", "info")
    assert code == 2 and "'node info' takes 1 argument(s), got 0" in err


def test_a_run_that_has_ended_is_refused_not_mistaken_for_the_graph_now_on_its_domain(tmp_path):
    run_dir = tmp_path / "ended"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--quiet", "--steps", "10",
                           "--run-dir", str(run_dir)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    t0 = time.monotonic()
    code, out, err = hkros2("--run", str(run_dir), "node", "list")
    assert code == 1 and "its run has ended" in err and out == "" and "Traceback" not in err
    assert time.monotonic() - t0 < 10
