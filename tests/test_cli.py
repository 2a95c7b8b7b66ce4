"""scripts/hkros2.py against a live graph: the verbs of the stock ros2 CLI with its manners (the README's table,
row by row), finding the graph, and its errors."""
import json
import os
import queue
import re
import signal
import subprocess
import sys
import threading
import time

import pytest
import yaml

from graph_helpers import ROOT, interrupt, start_graph, wait_graph_info

pytestmark = [pytest.mark.graph, pytest.mark.timeout(240)]
HKROS2 = str(ROOT / "scripts" / "hkros2.py")


# A log line of Fast DDS itself (its console log goes to stdout), such as the shared-memory transport's "Failed
# init_port ...: open_and_lock_file failed" when two participants start at once: it is Fast DDS's, not the verb's
# output (the stock ros2 CLI shows the same), and the transport falls back to another port.
FAST_DDS_LOG = re.compile(r"^(\x1b\[[0-9;]*m)*\d{4}-\d\d-\d\d [\d:.]+ .*\[.*(RTPS|DDS)_\w+.* (Error|Warning|Info)\]")


def hkros2(*args, env=None):
    proc = subprocess.run([sys.executable, HKROS2, *args], capture_output=True, text=True, timeout=90, env=env)
    out = "".join(line for line in proc.stdout.splitlines(keepends=True) if not FAST_DDS_LOG.match(line))
    return proc.returncode, out, proc.stderr


def cli(run_dir, *args):
    code, out, _ = hkros2("--run", str(run_dir), *args)
    return code, out


def until_signal(run_dir, sig, seen: str, times: int, *args, target=None):
    """Run a verb that goes on until it is stopped; stop it with ``sig`` once ``times`` lines of its output have
    held ``seen`` (not after a fixed time: on a loaded machine its start alone can take seconds). ``target``: the
    options that point at the graph (default --run RUN_DIR)."""
    proc = subprocess.Popen([sys.executable, HKROS2, *(target or ("--run", str(run_dir))), *args],
                            stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    lines = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in proc.stdout] + [lines.put(None)],
                     daemon=True).start()
    out, found, deadline = [], 0, time.monotonic() + 60.0
    while found < times and time.monotonic() < deadline:
        try:
            line = lines.get(timeout=1.0)
        except queue.Empty:
            continue
        if line is None:
            break
        out.append(line)
        found += seen in line
    proc.send_signal(sig)
    proc.wait(timeout=30)
    while (line := lines.get(timeout=5)) is not None:
        out.append(line)
    return proc.returncode, "".join(out), proc.stderr.read()


@pytest.fixture(scope="module")
def graph(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("cli")
    # Paced, not lock-step: the verbs need a graph that runs, and one running flat out would take both cores
    # from the rest of the suite for the module's minute and a half.
    proc = start_graph(run_dir, "--realtime", "--factor", "5", "--steps", "19000")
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


def test_echo_prints_block_yaml_as_ros2_does_and_flow_style_on_request(graph):
    code, out = cli(graph, "topic", "echo", "/hk/b", "--once")
    assert code == 0 and out.endswith("---\n")
    message = yaml.safe_load(out.split("---")[0])
    assert message["layout"]["dim"][0]["label"] == "step,b_fl,b_fr,b_rl,b_rr" and len(message["data"]) == 5
    assert "\ndata:\n- " in out and "[" not in out                  # block style: one entry a line
    code, out = cli(graph, "topic", "echo", "/hk/b", "--once", "--flow-style")
    assert code == 0 and "data: [" in out and yaml.safe_load(out.split("---")[0])["data"][1] > 0


def test_echo_goes_on_until_ctrl_c_and_ends_quietly_with_ros2s_status(graph):
    code, out, err = until_signal(graph, signal.SIGINT, "---", 2, "topic", "echo", "/hk/pose")
    assert code == 2 and out.count("---\n") >= 2 and "Traceback" not in err, err
    code, out, err = until_signal(graph, signal.SIGTERM, "---", 2, "topic", "echo", "/hk/pose")
    assert code == 15 and out.count("---\n") >= 2 and "Traceback" not in err, err


def test_echo_waits_for_a_topic_that_is_not_there_yet_where_no_run_says_which_it_has(graph):
    domain = json.loads((graph / "graph.json").read_text())["domain_id"]
    code, out, err = until_signal(graph, signal.SIGINT, "WARNING", 1, "topic", "echo", "/hk/not_yet",
                                  target=("--domain-id", str(domain)))
    assert code == 2 and "WARNING: topic [/hk/not_yet] does not appear to be published yet" in out, (out, err)
    assert "Traceback" not in err


def test_echo_of_a_topic_the_run_does_not_have_is_answered_at_once_with_the_nearest(graph):
    t0 = time.monotonic()
    code, _, err = hkros2("--run", str(graph), "topic", "echo", "b")
    assert code == 1 and f"topic [b] is not published, and the run of {graph} has no such topic (did you mean " \
        "'/hk/b'?)" in err, err
    assert time.monotonic() - t0 < 30.0


def test_hz_reports_every_second_until_ctrl_c_with_ros2s_figures(graph):
    code, out, err = until_signal(graph, signal.SIGINT, "average rate:", 3,
                                  "topic", "hz", "/hk/pose", "--window", "50")
    reports = [line for line in out.splitlines() if line.startswith("average rate:")]
    assert code == 2 and len(reports) >= 3 and "Traceback" not in err, (out, err)
    detail = out.splitlines()[out.splitlines().index(reports[-1]) + 1]
    assert all(k in detail for k in ("min:", "max:", "std dev:", "window: 50")), detail
    assert float(reports[-1].split()[-1]) > 10.0


def test_an_unknown_topic_or_node_is_an_error_once_the_runs_graph_is_known_not_at_the_timeout(graph):
    # With --run the CLI knows the run's nodes and topics, so it answers once they are discovered: well before a
    # discovery timeout of 60 s, which is what waiting for a name that will never appear would take.
    for args, message in ((("topic", "info", "/hk/nosuch"), "Unknown topic '/hk/nosuch'"),
                          (("node", "info", "/hk/nosuch"), "Unable to find node '/hk/nosuch'"),
                          (("param", "get", "/hk/nosuch", "eps"), "Node not found"),
                          (("param", "list", "/hk/nosuch"), "Node not found")):
        t0 = time.monotonic()
        code, _, err = hkros2("--run", str(graph), "--timeout", "60", *args)
        took = time.monotonic() - t0
        assert code == 1 and message in err and "warning" not in err, (args, err)
        assert took < 30.0, (args, took)       # (about 1 s on an idle machine, 5 s on a loaded one)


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
    # a mistyped name is named, with the nearest the node declares
    assert cli(graph, "param", "set", "/hk/hk_h1", "epss", "0.05") == (
        1, "Setting parameter failed: /hk/hk_h1 has no parameter epss (did you mean 'eps'?)\n")
    code, _, err = hkros2("--run", str(graph), "param", "get", "/hk/hk_h1", "epss")
    assert code == 1 and err == "Parameter not set: epss (did you mean 'eps'?)\n"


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
    assert code == 2 and "the following arguments are required: NODE" in err and "Traceback" not in err


def test_a_run_that_has_ended_is_refused_not_mistaken_for_the_graph_now_on_its_domain(tmp_path):
    run_dir = tmp_path / "ended"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--quiet", "--steps", "10",
                           "--run-dir", str(run_dir)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    t0 = time.monotonic()
    code, out, err = hkros2("--run", str(run_dir), "node", "list")
    assert code == 1 and "its run has ended" in err and out == "" and "Traceback" not in err
    assert time.monotonic() - t0 < 10


def test_a_verb_waiting_for_a_mistyped_topic_stops_when_its_graph_ends(tmp_path):
    proc = start_graph(tmp_path, "--realtime", "--factor", "5", "--steps", "500")     # about 10 s
    info = wait_graph_info(tmp_path, proc)
    code, out, err = hkros2("--domain-id", str(info["domain_id"]), "topic", "echo", "/hk/bb", "--once")
    assert proc.wait(timeout=60) == 0
    assert "WARNING: topic [/hk/bb] does not appear to be published yet (did you mean '/hk/b'?)" in out, out
    assert code == 1 and err == f"every node of ROS domain {info['domain_id']} is gone: stopped waiting for " \
        "/hk/bb to be published\n"
