"""The experiment-parameters parser and the graph-description loader on their own (elsewhere reached only
through graph runs)."""
from pathlib import Path

import pytest

from hk_bringup.graph import load_graph
from hk_bringup.params import load_experiment
from hk_common.config import ConfigError


def write(tmp_path, text, name="p.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


# -- parameters ----------------------------------------------------------------------------------------------------
def test_the_task_is_set_once_under_the_wildcard_for_every_node(tmp_path):
    cfg = load_experiment(write(tmp_path, "/**:\n  ros__parameters:\n    seed: 4\n    goals: [-8.0, -8.0, 8.0, 8.0]\n"
                                          "    test_defect_end: 1900.0\n"))
    assert cfg.seed == 4 and cfg.task.goals == (-8.0, -8.0, 8.0, 8.0) and cfg.steps == 19000
    params = cfg.to_params()
    assert params["/**"]["ros__parameters"]["goals"] == [-8.0, -8.0, 8.0, 8.0]
    assert not any("goals" in params[n]["ros__parameters"] for n in params if n != "/**")
    assert load_experiment(write(tmp_path, "", "empty.yaml")).task == cfg.with_changes(task={
        "goals": [-10.0, -10.0, 10.0, 10.0, 10.0, -10.0, -10.0, 10.0], "test_defect_end": 1960.0}).task


@pytest.mark.parametrize("text, match", [
    ("/**/hk_h2:\n  ros__parameters:\n    goals: [-8.0, -8.0, 8.0, 8.0]\n", "hk_h2: goals belong to the goal task"),
    ("/**:\n  ros__parameters:\n    goals: [-20.0, 0.0]\n", "goal 0 at .* outside the arena"),
    ("/**:\n  ros__parameters:\n    goals: [1.0, 2.0, 3.0]\n", "goals.*multiple of 2"),
    ("/**/hk_h1:\n  ros__parameters:\n    state_period: -1\n", "node hk_h1: 'state_period' = -1 is out of range"),
    ("/**/hk_sim:\n  ros__parameters:\n    realtime_factor: 0.0\n", "'realtime_factor' = 0.0 is out of range"),
    ("/**:\n  ros__parameters:\n    gaols: [1.0, 2.0]\n", r"/\*\*: unknown key 'gaols'"),
    ("/**/hk_h1:\n  ros__parameters:\n    state_perod: 5\n", "node hk_h1.*unknown key.*state_perod"),
    ("/**/hk_sim:\n  ros__parameters:\n    defect_tme: 1300.0\n",
     r"node hk_sim: unknown key\(s\) 'defect_tme' \(did you mean 'defect_time'\?\)"),
    ("/**/hk_sim:\n  ros__parameters:\n    noise_strenght: 0.1\n", r"'noise_strenght' \(did you mean 'noise_strength'"),
    ("/**/hk_sim:\n  ros__parameters:\n    wheel_sped: 3.0\n", r"'wheel_sped' \(did you mean 'wheel_speed'"),
    ("/**/hk_pre:\n  ros__parameters:\n    initial_b: [1.0, 0.5, 1.0, 1.0]\n", "hk_pre and hk_post must share"),
])
def test_a_bad_key_is_refused_naming_the_file_the_node_and_the_key(tmp_path, text, match):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError, match=match) as err:
        load_experiment(path)
    assert str(path) in str(err.value)


def test_a_paradigm_chosen_by_name_is_the_papers_whatever_file_it_is_applied_to():
    config = Path(__file__).resolve().parents[3] / "config"
    assert load_experiment(config / "paper.yaml", paradigm="m") == load_experiment(config / "paper_m.yaml")
    assert load_experiment(config / "paper_m.yaml", paradigm="p") == load_experiment(config / "paper.yaml")
    assert load_experiment(config / "paper.yaml", paradigm="m").h2.learning is False


def test_another_bodys_key_under_hk_sim_passes_as_its_node_lets_it(tmp_path):
    cfg = load_experiment(write(tmp_path, "/**/hk_sim:\n  ros__parameters:\n    servo_torque: 12.0\n"))
    assert cfg.sim.robot == "nimm4" and not hasattr(cfg.sim, "servo_torque")


def test_node_only_parameters_are_kept_for_the_nodes(tmp_path):
    cfg = load_experiment(write(tmp_path, "/**/hk_h1:\n  ros__parameters:\n    state_period: 5\n"
                                          "/**/hk_sim:\n  ros__parameters:\n    realtime_factor: 2.0\n"))
    assert cfg.node_params == {"hk_h1": {"state_period": 5}, "hk_sim": {"realtime_factor": 2.0}}
    assert cfg.to_params()["/**/hk_h1"]["ros__parameters"]["state_period"] == 5
    assert load_experiment(None).node_params == {}


# -- graph descriptions --------------------------------------------------------------------------------------------
def test_a_graph_description_resolves_files_beside_it(tmp_path):
    ns, nodes = load_graph(write(tmp_path, "namespace: /robot\nnodes:\n"
                                           "  - {name: hk_sim, module: hk_sim.node}\n"
                                           "  - {name: hk_h1, module: my_h1.py, framework: true}\n"
                                           "  - {name: hk_h2, executable: ./my_h2}\n", "g.yaml"))
    assert ns == "/robot" and [n.name for n in nodes] == ["hk_sim", "hk_h1", "hk_h2"]
    assert nodes[0].module == "hk_sim.node" and nodes[1].module == str(tmp_path / "my_h1.py")
    assert nodes[1].framework and not nodes[0].framework and nodes[2].executable == str(tmp_path / "my_h2")


@pytest.mark.parametrize("text, match", [
    ("nodes: {}\n", "'nodes' must be a list of nodes"),
    ("namespace: hk\nnodes: []\n", "absolute name"),
    ("nodes:\n  - {name: a}\n", "exactly one of 'module' or 'executable'"),
    ("nodes:\n  - {name: a, module: m, executable: e}\n", "exactly one"),
    ("nodes:\n  - {name: a, module: m, colour: red}\n", "node a: unknown key\\(s\\) 'colour'; a node has: name,"),
    ("nodes:\n  - {name: hk_h1, modul: m}\n", "node hk_h1: unknown key\\(s\\) 'modul' \\(did you mean 'module'\\?\\)"),
    ("namespce: /hk\nnodes: []\n", "unknown key\\(s\\) 'namespce' \\(did you mean 'namespace'\\?\\)"),
    ("nodes:\n  - {module: m}\n", "node 1 \\(counting from 1\\) must be a mapping with a 'name'"),
    ("nodes:\n  - {name: a, module: m}\n  - {name: a, module: n}\n", "unique"),
    ("nodes:\n  - {name: a, module: m, remap: [x]}\n", "'remap' must be a mapping"),
    ("nodes: [\n", "malformed YAML"),
])
def test_a_bad_graph_description_is_refused_naming_the_file(tmp_path, text, match):
    path = write(tmp_path, text, "g.yaml")
    with pytest.raises(ConfigError, match=match) as err:
        load_graph(path)
    assert str(path) in str(err.value)


