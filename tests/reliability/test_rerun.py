"""A run directory says what ran, swapped nodes included (module or file, its sha256, a copy of a user's file),
holds the graph file it ran and a manifest of every file it wrote, and `run_graph.py --rerun RUN_DIR` checks it
against that manifest, repeats it and says whether the trajectory is the same, byte for byte; `--verify` exits 0
only when both hold."""
import hashlib
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from graph_helpers import MODES, ROOT, refused_at_once
from hk_bringup.manifest import MANIFEST, sha256, write_manifest
from hk_bringup.rundir import LOCK

RUN = [sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--quiet"]


def run(*args, code=0):
    proc = subprocess.run([*RUN, *map(str, args)], capture_output=True, text=True, timeout=180)
    assert proc.returncode == code, proc.stderr
    return proc


@pytest.mark.graph
@pytest.mark.timeout(400)
@pytest.mark.parametrize("mode", MODES)
def test_a_swapped_h1_travels_with_its_run_and_a_rerun_repeats_it_byte_for_byte_after_its_file_changed(tmp_path,
                                                                                                        mode):
    doc = yaml.safe_load((ROOT / "config" / "graph.yaml").read_text())
    doc["nodes"] = [n if n["name"] != "hk_h1" else {"name": "hk_h1", "module": "tanh_h1.py", "framework": True}
                    for n in doc["nodes"]]
    users = tmp_path / "mine"
    users.mkdir()
    shutil.copy(ROOT / "tests" / "foreign" / "tanh_h1.py", users)
    (users / "graph.yaml").write_text(yaml.safe_dump(doc))
    original = hashlib.sha256((users / "tanh_h1.py").read_bytes()).hexdigest()
    first, second = tmp_path / "first", tmp_path / "second"
    run("--graph", users / "graph.yaml", "--steps", "200", "--seed", "4", "--run-dir", first, *MODES[mode])
    kept = first / "nodes" / "hk_h1" / "tanh_h1.py"
    assert kept.read_bytes() == (users / "tanh_h1.py").read_bytes()
    sources = {n["name"]: n for n in json.loads((first / "graph.json").read_text())["node_sources"]}
    h1 = sources["hk_h1"]
    assert h1["file"] == str(kept.resolve()) and h1["copied_from"] == str(users / "tanh_h1.py")
    assert h1["sha256"] == original and not h1["stock"]
    assert sources["hk_sim"]["stock"] and sources["hk_sim"]["module"] == "hk_sim.node"
    summary = json.loads((first / "summary.json").read_text())
    assert summary["swapped"] == ["hk_h1"] and summary["node_sources"] == list(sources.values())
    ran = yaml.safe_load((first / "graph.yaml").read_text())
    assert {n["name"]: n.get("module") for n in ran["nodes"]}["hk_h1"] == "nodes/hk_h1/tanh_h1.py"
    # the user goes on working on the file: the run still holds, and reruns, what ran
    edited = (users / "tanh_h1.py").read_text().replace("{\"gain\": 0.8}", "{\"gain\": 0.9}")
    assert edited != (users / "tanh_h1.py").read_text()
    (users / "tanh_h1.py").write_text(edited)
    proc = run("--rerun", first, "--run-dir", second)
    assert f"identical to {first}'s (200 steps)" in proc.stdout
    assert (second / "trajectory.csv").read_bytes() == (first / "trajectory.csv").read_bytes()
    assert json.loads((second / "summary.json").read_text())["swapped"] == ["hk_h1"]


@pytest.mark.graph
@pytest.mark.timeout(300)
def test_a_stock_run_reruns_byte_for_byte_and_a_bad_rerun_is_refused(tmp_path):
    first, second = tmp_path / "first", tmp_path / "second"
    run("--steps", "150", "--seed", "7", "--run-dir", str(first))
    assert json.loads((first / "summary.json").read_text())["swapped"] == []
    run("--rerun", str(first), "--run-dir", str(second))
    assert (second / "trajectory.csv").read_bytes() == (first / "trajectory.csv").read_bytes()
    bad = subprocess.run([*RUN, "--rerun", str(tmp_path), "--run-dir", str(tmp_path / "x")], capture_output=True,
                         text=True, timeout=60)
    assert bad.returncode == 2 and "not a run directory" in bad.stderr


def copy_of(shared_graph_runs, mode, tmp_path):
    """A copy of the session's shared run in ``mode`` (the tests here change what they are given)."""
    return Path(shutil.copytree(shared_graph_runs[mode].dir, tmp_path / "received"))


@pytest.mark.parametrize("mode", MODES)
def test_the_manifest_lists_every_file_the_run_wrote_with_its_versions(shared_graph_runs, mode):
    run_dir = shared_graph_runs[mode].dir
    manifest = json.loads((run_dir / MANIFEST).read_text())
    written = sorted(str(p.relative_to(run_dir)) for p in run_dir.rglob("*") if p.is_file())
    assert sorted(manifest["files"]) == [f for f in written if f not in (LOCK, MANIFEST)]
    for name, entry in manifest["files"].items():
        assert entry == {"sha256": sha256(run_dir / name), "bytes": (run_dir / name).stat().st_size}, name
    assert {"bag/bag_0.mcap", "bag/metadata.yaml", "config.yaml", "graph.yaml", "graph.json", "trajectory.csv",
            "summary.json", "status.json", "trace.png", "q_tables.json", "h1_state.json",
            "robot.urdf"} <= set(manifest["files"])
    assert any(name.startswith("logs/") for name in manifest["files"])
    assert len(manifest["project"]["commit"]) == 40 and isinstance(manifest["project"]["modified"], bool)
    assert set(manifest["libraries"]) == {"python", "numpy", "pybullet", "mujoco", "rclpy"}
    assert json.loads((run_dir / "status.json").read_text())["state"] == "complete"


@pytest.mark.timeout(400)
@pytest.mark.parametrize("mode", MODES)
def test_verify_of_a_stock_run_holds_and_one_byte_changed_in_its_trajectory_fails_naming_it(shared_graph_runs, mode,
                                                                                          tmp_path):
    received = copy_of(shared_graph_runs, mode, tmp_path)
    proc = run("--verify", received, "--run-dir", tmp_path / "verified", "--no-figure")
    assert "identical" in proc.stdout and "verified" in proc.stdout, proc.stdout
    csv = bytearray((received / "trajectory.csv").read_bytes())
    at = csv.index(b"\n", len(csv) // 2) - 1          # the last digit of a row in the middle
    csv[at] = ord("1") if csv[at] != ord("1") else ord("2")
    (received / "trajectory.csv").write_bytes(bytes(csv))
    proc = run("--verify", received, "--run-dir", tmp_path / "again", code=1)
    assert proc.stderr == f"verify: {received / 'trajectory.csv'}: changed since the run wrote it (its sha256 is " \
                          f"not the manifest's)\n"
    assert not (tmp_path / "again").exists()


def test_a_rerun_of_an_edited_run_directory_is_refused_naming_the_file_unless_as_is(shared_graph_runs, tmp_path):
    received = copy_of(shared_graph_runs, "processes", tmp_path)
    config = (received / "config.yaml").read_text()
    assert config.count("eps: 0.1\n") == 1
    (received / "config.yaml").write_text(config.replace("eps: 0.1\n", "eps: 0.05\n"))
    err = refused_at_once(tmp_path / "new", "--rerun", str(received))
    assert f"{received / 'config.yaml'}: changed since the run wrote it" in err and "--as-is" in err
    (received / MANIFEST).unlink()
    assert "no manifest.json" in refused_at_once(tmp_path / "new", "--rerun", str(received))


@pytest.mark.timeout(300)
def test_as_is_reruns_an_edited_run_directory_and_says_where_the_trajectories_part(shared_graph_runs, tmp_path):
    received = copy_of(shared_graph_runs, "processes", tmp_path)
    config = (received / "config.yaml").read_text()
    (received / "config.yaml").write_text(config.replace("eps: 0.1\n", "eps: 0.05\n"))
    proc = run("--rerun", received, "--as-is", "--run-dir", tmp_path / "new", "--no-figure")
    assert "config.yaml: changed since the run wrote it" in proc.stderr and "--as-is" in proc.stderr
    assert f"rerun: trajectory.csv differs from {received}'s at step " in proc.stderr


def test_a_rerun_refuses_an_executable_that_is_not_what_the_run_ran(shared_graph_runs, tmp_path):
    received = copy_of(shared_graph_runs, "processes", tmp_path)
    program = tmp_path / "my_h1"
    program.write_text("#!/bin/sh\necho mine\n")
    program.chmod(0o755)
    info = json.loads((received / "graph.json").read_text())
    info["node_sources"].append({"name": "my_h1", "executable": str(program), "file": str(program),
                                 "sha256": sha256(program), "stock": False})
    (received / "graph.json").write_text(json.dumps(info))
    write_manifest(received, leave_out=(LOCK,))          # (the run as if it had run that executable)
    program.write_text("#!/bin/sh\necho changed\n")
    err = refused_at_once(tmp_path / "new", "--rerun", str(received))
    assert f"node my_h1: {program} is not what the run ran" in err
