"""The shipped Foxglove layout is the one the code makes, and every path in it names an entry that exists."""
import json
import re
from pathlib import Path

import pytest

from hk_common.topics import topic_table
from hk_sim.bodies import body_class
from hk_view.layout import main

DOCS = Path(__file__).resolve().parents[3] / "docs" / "foxglove_layout.json"


def panels(node):
    if node.get("type") == "panel":
        yield node
    for item in node.get("items", []):
        yield from panels(item["content"])


def test_the_shipped_layout_is_made_by_the_code(tmp_path):
    assert main([str(tmp_path / "layout.json")]) == 0
    assert (tmp_path / "layout.json").read_text() == DOCS.read_text(), \
        "docs/foxglove_layout.json is stale: python -m hk_view.layout docs/foxglove_layout.json"


@pytest.mark.parametrize("robot", ["nimm4", "hexapod"])
def test_every_plotted_path_is_an_entry_of_its_topic(tmp_path, robot):
    motors = body_class(robot).MOTORS
    table = topic_table(motors)
    assert main([str(tmp_path / "layout.json"), "--robot", robot]) == 0
    doc = json.loads((tmp_path / "layout.json").read_text())
    found = {p["panelType"]: p for p in panels(doc["content"])}
    assert set(found) == {"ThreeDee", "Plot"}
    plotted = set()
    for panel in panels(doc["content"]):
        for series in panel["config"].get("paths", []):
            topic, index = re.fullmatch(r"/hk/(\w+)\.data\[(\d+)\]", series["value"]).groups()
            assert 1 <= int(index) < len(table[topic]) and table[topic][int(index)] == series["label"]
            plotted.add(topic)
    assert plotted == {"wheel_velocities", "b", "motor_commands", "h1_state", "task", "h2_status"}
    three_d = found["ThreeDee"]["config"]
    assert three_d["followTf"] == "base_link" and set(three_d["topics"]) == {"/hk/scene", "/hk/trace"}


def test_another_namespace(tmp_path, capsys):
    assert main(["--namespace", "/robot2"]) == 0
    assert "/robot2/b.data[1]" in capsys.readouterr().out
    assert main(["--namespace", "robot2"]) == 2
