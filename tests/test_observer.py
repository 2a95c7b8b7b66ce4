"""A ROS user's own observer, started before the graph, receives every step of every topic when the run is told
to wait for it (run_graph.py --wait-for)."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from graph_helpers import start_graph

OBSERVER = Path(__file__).parent / "foreign" / "observer.py"
PER_STEP = ("wheel_velocities", "pose", "task", "sensors_c", "motors_c", "motor_commands", "b", "h2_status")
STEPS = 200


@pytest.mark.timeout(300)
def test_an_observer_started_before_the_graph_sees_every_step_five_runs_of_five(tmp_path):
    for k in range(5):
        domain = 220 + k
        env = {**os.environ, "ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
        observer = subprocess.Popen([sys.executable, str(OBSERVER), "/hk", str(STEPS - 1), "60", *PER_STEP,
                                     "--", "h1_state"],
                                    stdout=subprocess.PIPE, text=True, env=env)
        assert observer.stdout.readline().strip() == "subscribed"
        proc = start_graph(tmp_path / f"run{k}", "--domain-id", str(domain), "--steps", str(STEPS), "--wait-for", "*")
        assert proc.wait(timeout=90) == 0, proc.stderr.read()
        received = json.loads(observer.communicate(timeout=60)[0])
        for topic in PER_STEP:
            assert received[topic] == list(range(STEPS)), f"run {k}: {topic} missed steps"
        assert received["h1_state"] == list(range(0, STEPS, 10)), f"run {k}: h1_state missed steps"   # every 10th


def test_a_wait_for_pattern_that_matches_nothing_is_refused_before_anything_starts(tmp_path):
    proc = start_graph(tmp_path, "--wait-for", "nosuch*", "--steps", "10")
    assert proc.wait(timeout=30) == 2
    assert "matches no topic" in proc.stderr.read()
    assert not (tmp_path / "graph.json").exists()
