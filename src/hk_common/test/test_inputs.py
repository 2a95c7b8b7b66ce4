"""The files and values users hand the project are read within a budget: no input hangs, exhausts or crashes a
run; each is refused with a ConfigError naming it."""
import os
import time

import pytest

from hk_common.config import ConfigError
from hk_common.inputs import MAX_BYTES, load_json_file, load_yaml_file, parse_yaml


def laughs(levels: int = 9) -> str:
    """The billion laughs: each level an anchored list of nine aliases of the one before (under 2 KB)."""
    lines = ['l0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels):
        lines.append(f"l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 9)}]")
    return "\n".join(lines) + "\n"


def test_an_alias_bomb_is_refused_at_once():
    text = laughs()
    assert len(text) < 2000
    t0 = time.perf_counter()
    with pytest.raises(ConfigError, match="aliases expanded"):
        parse_yaml(text, "bomb.yaml")
    assert time.perf_counter() - t0 < 1.0


def test_aliases_within_the_budget_are_read():
    assert parse_yaml("a: &a {x: 1}\nb: *a\nc: [*a, *a]\n", "f") == {"a": {"x": 1}, "b": {"x": 1},
                                                                    "c": [{"x": 1}, {"x": 1}]}


@pytest.mark.parametrize("text, match", [
    ("[" * 2000 + "]" * 2000, "nested deeper than"),
    ("{a: " * 100 + "1" + "}" * 100, "nested deeper than"),
    ("x: [" + ", ".join(["*a"] * 101) + "]", "more than 100 aliases|undefined alias"),
    ("x: " + "y" * (MAX_BYTES + 1), "larger than"),
    ("a: [1, 2\n", "malformed YAML"),
])
def test_documents_beyond_the_budget_or_malformed_are_refused(text, match):
    with pytest.raises(ConfigError, match=match):
        parse_yaml(text, "f.yaml")


def test_floats_are_read_as_yaml_1_2_and_ros_2_read_them():
    doc = parse_yaml("a: 1e-2\nb: 1\nc: -2.5E3\nd: .inf\ne: '1e-2'\nf: 1.0\ng: yes\nh: 0x10\n", "f")
    assert doc == {"a": 0.01, "b": 1, "c": -2500.0, "d": float("inf"), "e": "1e-2", "f": 1.0, "g": True, "h": 16}
    assert isinstance(doc["b"], int) and isinstance(doc["a"], float)


def test_files_that_are_not_regular_utf_8_files_are_refused(tmp_path):
    os.mkfifo(tmp_path / "fifo")
    (tmp_path / "latin1.yaml").write_bytes("a: 'caf\xe9'\n".encode("latin-1"))
    for path, match in [(tmp_path / "fifo", "not a regular file"), ("/dev/zero", "not a regular file"),
                        (tmp_path, "not a regular file"), (tmp_path / "missing.yaml", "cannot read"),
                        (tmp_path / "latin1.yaml", "not UTF-8")]:
        with pytest.raises(ConfigError, match=match):
            load_yaml_file(path)
    (tmp_path / "big.json").write_text("[" + "0, " * 1000 + "0]")
    with pytest.raises(ConfigError, match="larger than 100 bytes"):
        load_json_file(tmp_path / "big.json", "Q-table file", max_bytes=100)


def test_deep_json_is_refused_not_a_recursion_error(tmp_path):
    (tmp_path / "deep.json").write_text("[" * 200_000 + "]" * 200_000)
    with pytest.raises(ConfigError, match="nested too deeply"):
        load_json_file(tmp_path / "deep.json", "policy file")
