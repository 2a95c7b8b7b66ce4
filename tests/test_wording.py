"""What a newcomer's mistakes are told, in one line each: the flag or the section that is wrong (not the file or the
first node that happened to read it), YAML's errors with the file's lines, the folder a tool wants."""
import subprocess
import sys

from graph_helpers import ROOT, refused_at_once

SCRIPTS = ROOT / "scripts"


def test_a_bad_seed_flag_is_blamed_on_the_flag_and_a_bad_shared_key_on_its_section(tmp_path):
    assert "the seed given (--seed) must be an integer in [0, 2^32), got -3" in refused_at_once(
        tmp_path / "r1", "--seed", "-3")
    bad = tmp_path / "bad.yaml"
    bad.write_text('/**:\n  ros__parameters:\n    seed: "one"\n')
    said = refused_at_once(tmp_path / "r2", "--config", str(bad))
    assert "/**: 'seed' must be an integer, got str 'one'" in said and "hk_sim" not in said


def test_malformed_yaml_is_told_with_its_line_not_pyyamls_unicode_string(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("/**:\n  ros__parameters:\n    seed: [1\n")
    said = refused_at_once(tmp_path / "r", "--config", str(bad))
    assert f"parameters file {bad}: malformed YAML" in said and "at line 3, column 11" in said
    assert "<unicode string>" not in said


def test_verify_names_itself_and_the_bridge_is_named_for_a_user(tmp_path):
    assert "error: --verify " in refused_at_once(tmp_path / "r1", "--verify", str(tmp_path / "nothere"))
    bad = tmp_path / "robot.yaml"
    bad.write_text((ROOT / "config" / "mujoco.yaml").read_text().replace("    pose_topic:", "    pose_topik:"))
    said = refused_at_once(tmp_path / "r2", "--config", str(bad), "--graph", str(ROOT / "config" / "mujoco_graph.yaml"),
                           "--realtime")
    assert "the robot bridge (hk_robot) has: " in said and "BridgeParams" not in said


def test_the_video_and_plot_tools_say_which_folder_they_want(tmp_path):
    run = tmp_path / "run"
    (run / "bag").mkdir(parents=True)
    (run / "bag" / "bag_0.mcap").write_bytes(b"")
    video = subprocess.run([sys.executable, str(SCRIPTS / "render_video.py"), str(run / "bag")], capture_output=True,
                           text=True, timeout=60)
    assert video.returncode == 2 and f"{run / 'bag'} is a run's bag folder: give its run directory, {run}" in \
        video.stderr
    plot = subprocess.run([sys.executable, str(SCRIPTS / "plot_bag.py"), str(run)], capture_output=True, text=True,
                          timeout=60)
    assert plot.returncode != 0 and f"that is a run directory; its bag is {run / 'bag'}" in plot.stderr


def test_the_sweeps_speak_the_config_files_dialect_and_every_script_takes_both_spellings_of_a_list():
    import pytest
    import reproduce
    import sweep

    from hk_bringup.params import load_experiment
    from hk_bringup.sweep import grid_key
    from hk_common.config import ConfigError
    cfg = load_experiment(ROOT / "config" / "paper.yaml")
    assert grid_key(cfg, "hk_h1.eps") == grid_key(cfg, "h1.eps") == ("h1", "eps")
    assert grid_key(cfg, "hk_pre.learning_hold") == ("prepost", "learning_hold")
    for key, said in (("h1.epss", "(did you mean 'eps'?)"), ("hk_h11.eps", "(did you mean 'hk_h1'?)"),
                      ("epss", "(did you mean 'eps'?)")):
        with pytest.raises(ConfigError) as err:
            grid_key(cfg, key)
        assert said in str(err.value)
    for words in (["p,h"], ["p", "h"]):
        assert sweep.parse_args(["config/paper.yaml", "--paradigms", *words]).paradigms == ["p", "h"]
        assert reproduce.parse_args(["--paradigms", *words]).paradigms == ["p", "h"]
    with pytest.raises(SystemExit):
        reproduce.parse_args(["--paradigms", "p,s"])             # (its paradigms are the paper's three)
