"""run_graph.py --without: a run without the guarantees the step's accounting leaves out (hk_bringup.without)
lacks exactly those, and says so; a name it does not know is refused before anything starts."""
import json
from collections import Counter

import pytest

from graph_helpers import refused_at_once, start_graph
from hk_bringup.bag import read_bag


def test_a_feature_it_does_not_know_is_refused_in_one_line(tmp_path):
    line = refused_at_once(tmp_path / "run", "--steps", "20", "--without", "views,partiton")
    assert line == "error: --without 'views,partiton': 'partiton' is not one of views, partition, parameter_events\n"
    assert "needs the name of one or more of views" in refused_at_once(tmp_path / "run", "--without", " , ")


@pytest.mark.graph
@pytest.mark.timeout(180)
@pytest.mark.parametrize("mode", [[], ["--composed"]])
def test_a_run_without_them_lacks_them_and_says_so(tmp_path, mode):
    proc = start_graph(tmp_path, "--steps", "60", "--without", "views,partition,parameter_events", *mode)
    assert proc.wait(timeout=150) == 0, proc.stderr.read()
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["without"] == ["views", "partition", "parameter_events"]
    assert summary["isolated"] is False and summary["complete"] and summary["steps"] == 60
    counts = Counter(topic for topic, _, _ in read_bag(tmp_path / "bag"))
    assert counts["/hk/pose"] == 60 and counts["/clock"] >= 60
    assert not {"/hk/joint_states", "/hk/odom", "/hk/markers", "/parameter_events"} & set(counts)
    assert not any((tmp_path / "bag").parent.glob("hk_run_*.xml"))        # no partition profile was written
    # Each process's CPU time during the steps is reported beside it.
    assert set(summary["cpu_s"]) == ({"container"} if mode else {"hk_sim", "hk_h2", "hk_pre", "hk_h1", "hk_post"}) | {
        "supervisor"} and all(s > 0 for s in summary["cpu_s"].values())
