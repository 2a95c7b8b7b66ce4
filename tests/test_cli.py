"""scripts/hkros2.py against a live graph: the verbs of the stock ros2 CLI."""
import subprocess
import sys

import pytest

from graph_helpers import ROOT, interrupt, start_graph, wait_graph_info

pytestmark = pytest.mark.timeout(240)


def cli(run_dir, *args):
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "hkros2.py"), "--run", str(run_dir), *args],
                          capture_output=True, text=True, timeout=60)
    return proc.returncode, proc.stdout


@pytest.fixture(scope="module")
def graph(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("cli")
    proc = start_graph(run_dir, "--steps", "19000")
    wait_graph_info(run_dir, proc)
    yield run_dir
    interrupt(proc)


def test_node_and_topic_verbs(graph):
    code, out = cli(graph, "node", "list")
    assert code == 0 and {"/hk/hk_sim", "/hk/hk_pre", "/hk/hk_h1", "/hk/hk_post", "/hk/hk_h2"} <= set(out.split())
    code, out = cli(graph, "topic", "list", "-t")
    assert code == 0 and "/hk/b [std_msgs/msg/Float64MultiArray]" in out and "/clock [rosgraph_msgs/msg/Clock]" in out
    code, out = cli(graph, "topic", "info", "/hk/motor_commands")
    assert code == 0 and "Publisher count: 1" in out
    code, out = cli(graph, "topic", "echo", "/hk/b", "--once")
    assert code == 0 and "step,b_fl,b_fr,b_rl,b_rr" in out and "data:" in out
    code, out = cli(graph, "topic", "hz", "/hk/pose", "--window", "1.5")
    assert code == 0 and float(out.split("average rate:")[1].split()[0]) > 10.0


def test_param_verbs(graph):
    code, out = cli(graph, "param", "list", "/hk/hk_h1")
    assert code == 0 and "  eps" in out.splitlines()
    assert cli(graph, "param", "get", "/hk/hk_h1", "eps") == (0, "Double value is: 0.1\n")
    code, out = cli(graph, "param", "set", "/hk/hk_h1", "eps", "-1.0")
    assert code == 1 and "failed" in out
    assert cli(graph, "param", "set", "/hk/hk_h1", "eps", "0.07") == (0, "Set parameter successful\n")
    assert cli(graph, "param", "get", "/hk/hk_h1", "eps") == (0, "Double value is: 0.07\n")
