"""A bad configuration stops run_graph.py before anything starts, naming the file and the key."""
import subprocess
import sys

import pytest

from graph_helpers import ROOT
from hk_bringup.bag import BagError, read_bag

CASES = [
    ("/**/hk_sim:\n  ros__parameters:\n    defect_time: 1300\n", "defect_time.*1300.0"),        # int for float
    ("/**/hk_h1:\n  ros__parameters:\n    epsilon: 0.1\n", "unknown key.*epsilon"),
    ("/**/hk_h2:\n  ros__parameters:\n    paradigm: q\n", "paradigm"),
    ("/**/hk_sim:\n  ros__parameters:\n    goals: [1.0, 2.0, 3.0]\n", "goals"),
    ("/**/hk_sim: [1, 2\n", "malformed YAML"),
    ("/**/hk_nope:\n  ros__parameters: {}\n", "unknown node"),
    ("/**:\n  ros__parameters:\n    seed: -4\n", "seed"),
    ("/**/hk_h2:\n  ros__parameters:\n    goals: [-8.0, -8.0, 8.0, 8.0]\n", "goals belong to the goal task"),
]


@pytest.mark.parametrize("text, match", CASES)
def test_bad_config_is_refused_before_anything_starts(tmp_path, text, match):
    import re
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(text)
    run_dir = tmp_path / "run"
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--config", str(cfg),
                           "--run-dir", str(run_dir)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert str(cfg) in proc.stderr and re.search(match, proc.stderr), proc.stderr
    assert not run_dir.exists()                            # nothing was started or written


def test_a_corrupt_bag_is_refused(tmp_path):
    (tmp_path / "bag_0.mcap").write_bytes(b"\x89MCAP0\r\n" + b"\x00garbage" * 10)
    with pytest.raises(BagError, match="corrupt|truncated"):
        list(read_bag(tmp_path))
    with pytest.raises(BagError, match="corrupt|truncated"):
        list(read_bag(tmp_path, recover=True))                 # not MCAP records at all: refused either way
    with pytest.raises(BagError, match="no bag_0.mcap"):
        list(read_bag(tmp_path / "missing"))


def test_a_bag_cut_short_is_refused_unless_recovered_up_to_its_last_whole_chunk(tmp_path):
    from hk_bringup.bag import BagWriter
    writer = BagWriter(tmp_path / "whole", {"/hk/b": "std_msgs/msg/Float64MultiArray"})
    for k in range(20000):
        writer.write("/hk/b", k.to_bytes(8, "little") * 8, log_ns=k)
    writer.close()
    data = (tmp_path / "whole" / "bag_0.mcap").read_bytes()
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / "bag_0.mcap").write_bytes(data[: len(data) * 2 // 3])   # the writer killed mid-run: no footer
    with pytest.raises(BagError, match="truncated"):
        list(read_bag(cut))
    recovered = [t for _, t, _ in read_bag(cut, recover=True)]
    assert 0 < len(recovered) < 20000 and recovered == list(range(len(recovered)))   # a clean prefix
