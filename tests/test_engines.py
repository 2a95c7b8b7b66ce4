"""The MuJoCo engine (hk_sim.engines): the same bodies in-process from the MuJoCo robot's model source,
deterministic, the graph bit for bit the batch runner in both modes; its contact settings against the ODE
reference; the defects in MuJoCo's terms; and every bad input refused in one line before anything starts."""
import json
import math

import numpy as np
import pytest

from graph_helpers import MODES, ROOT, refused_at_once, start_graph
from hk_bringup.batch import Run
from hk_bringup.params import load_experiment
from hk_bringup.results import motor_columns, read_trace
from hk_common.config import ConfigError, build
from hk_sim.config import SimConfig
from hk_sim.engines import simulator

CONFIG = ROOT / "config" / "mujoco_engine.yaml"
STEPS = 700                     # past the H1-only minute: H2 steers and b changes
ODE_YAW, ODE_RADIUS = 0.674, 1.55       # the authors' body in ODE, commands (0.3, 0.6, 0.3, 0.6) (docs/physics.md)


def sim_config(**values):
    return build(SimConfig, {"engine": "mujoco", "noise_strength": 0.0, **values})


def steady_turn(cfg):
    with simulator(cfg) as sim:
        sim.reset(0)
        late = [sim.step([0.3, 0.6, 0.3, 0.6]) for _ in range(300)][150:]
    yaw = float(np.mean([o.velocity[2] for o in late]))
    return yaw, float(np.mean([math.hypot(*o.velocity[:2]) for o in late])) / yaw


def test_the_slip_contact_turns_as_the_ode_reference_and_mujocos_own_friction_does_not():
    yaw, radius = steady_turn(sim_config(contact="slip"))
    assert abs(yaw / ODE_YAW - 1) < 0.10 and abs(radius / ODE_RADIUS - 1) < 0.10, (yaw, radius)
    own_yaw, _ = steady_turn(sim_config(contact="mujoco"))
    assert abs(own_yaw / ODE_YAW - 1) > 0.10                   # (docs/engines.md: the two settings side by side)


def test_the_engine_builds_the_bodys_model_from_the_mujoco_robots_source():
    from hk_mujoco.robot import MujocoRobot
    from hk_sim.bodies.nimm2 import Nimm2
    from hk_sim.mujoco_world import geometry, model_params
    sim = simulator(sim_config(robot="nimm2"))
    assert isinstance(sim.robot, MujocoRobot) and sim.robot.joints == Nimm2.MOTORS
    m = sim.robot.model
    assert math.isclose(m.body("base_link").mass[0], Nimm2.BODY_MASS)
    assert np.allclose(m.body("l").pos, Nimm2.WHEEL_OFFSETS[0]) and geometry(Nimm2).ride_height == Nimm2.RIDE_HEIGHT
    assert model_params(sim.cfg).timestep == sim.cfg.physics_dt and m.opt.timestep == 0.01
    sim.reset(3)
    first = [sim.step([0.5, 1.0]).velocity.tolist() for _ in range(50)]
    sim.reset(3)
    assert [sim.step([0.5, 1.0]).velocity.tolist() for _ in range(50)] == first      # deterministic
    assert np.mean([v[2] for v in first[10:]]) > 0.3                                   # a left turn


@pytest.mark.parametrize("defect, what", [("weak_motor", "torque"), ("stuck_wheel", "brake"),
                                          ("floor_friction", "floor"), ("heavy_chassis", "mass")])
def test_a_physical_defect_acts_in_mujocos_terms(defect, what):
    def run(**values):
        with simulator(sim_config(start_x=-12.0, **values)) as sim:
            sim.reset(0)
            return [sim.step([1.0, 0.6, 1.0, 0.6]) for _ in range(60)]
    healthy, broken = run(), run(defect=defect, defect_time=0.0)
    assert broken[-1].defect and not healthy[-1].defect
    m = simulator(sim_config(defect=defect, defect_time=0.0))
    m.reset(0)
    m.step([0.0] * 4)
    model, robot = m.robot.model, m.robot
    if what in ("torque", "brake"):
        limit = model.actuator_forcerange[robot.actuator["fr"]][1]
        assert limit == pytest.approx(1.5 * (0.5 if what == "torque" else 20.0))
        assert abs(broken[-1].joints[1][1]) < 0.2 if what == "brake" else True       # the seized wheel stands
    elif what == "floor":      # (its cap on the friction binds only where a wheel skids: on both engines not here)
        assert model.pair_friction[0, 0] == pytest.approx(2.4 * 0.5)
        return
    else:
        assert model.body_mass[robot.base] == pytest.approx(8.0 * 3.0)
    assert not np.allclose(healthy[-1].pose, broken[-1].pose)


def test_the_obstacles_are_built_and_touched():
    with simulator(sim_config(obstacles_on=True, start_x=-13.0, start_y=0.0)) as sim:    # a box at (-10, 0)
        sim.reset(0)
        touched = any(sim.step([1.0] * 4).contact for _ in range(40))
    assert touched and sim.robot.model.geom("box0").size[0] == pytest.approx(1.5)


def test_bad_input_is_refused_in_one_line_before_anything_starts(tmp_path, monkeypatch):
    text = CONFIG.read_text()

    def refused(old, new, run):
        path = tmp_path / f"{run}.yaml"
        path.write_text(text.replace(old, new))
        return refused_at_once(tmp_path / run, "--config", str(path))
    assert "'engine' = 'mujuco' is not one of pybullet, mujoco" in refused("    engine: mujoco", "    engine: mujuco",
                                                                             "r1")
    assert "builds the wheeled bodies, not the Hexapod: run it on pybullet" in refused(
        "    engine: mujoco", "    engine: mujoco\n    robot: hexapod", "r2")
    assert "'surface_slip' is read by engine pybullet only, and this run's engine is mujoco with contact slip" in \
        refused("    contact: slip", "    contact: slip\n    surface_slip: 0.02", "r3")
    assert "'mujoco_wheel_friction' is read by engine mujoco with contact mujoco only" in refused(
        "    contact: slip", "    contact: slip\n    mujoco_wheel_friction: 0.5", "r4")
    assert "'contact' is read by engine mujoco" in refused("    engine: mujoco", "    engine: pybullet", "r5")
    monkeypatch.setenv("DISPLAY", ":99")                      # (without a display --gui is refused for that first)
    assert "--gui opens pybullet's window, and the run simulates in mujoco" in refused_at_once(
        tmp_path / "r6", "--config", str(CONFIG), "--gui")
    with pytest.raises(ConfigError, match="'contact' = 'ode' is not one of mujoco, slip"):
        sim_config(contact="ode")


def test_a_run_records_what_its_engine_reads_and_the_engines_version(tmp_path):
    import yaml

    from hk_bringup.batch import run_batch
    from hk_bringup.manifest import write_manifest
    cfg = load_experiment(CONFIG, seed=1).with_changes(task={"test_defect_end": 30.0, "test_defect_start": 25.0,
                                                              "test_normal_end": 20.0, "test_normal_start": 15.0,
                                                              "decay_end": 15.0, "constant_end": 10.0,
                                                              "h1_only_end": 5.0})
    run_batch(cfg, tmp_path / "run")
    write_manifest(tmp_path / "run")                          # (as run_batch's callers do)
    sim = yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())["/**/hk_sim"]["ros__parameters"]
    assert sim["engine"] == "mujoco" and sim["contact"] == "slip" and "surface_slip" not in sim
    manifest = json.loads((tmp_path / "run" / "manifest.json").read_text())
    import mujoco
    assert manifest["libraries"]["mujoco"] == mujoco.__version__
    assert load_experiment(tmp_path / "run" / "config.yaml").sim == cfg.sim           # it reads back as it ran


@pytest.mark.graph
@pytest.mark.timeout(300)
def test_the_graph_on_mujoco_is_bit_for_bit_the_batch_runner_in_both_modes(tmp_path):
    procs = {mode: start_graph(tmp_path / mode, "--config", str(CONFIG), "--steps", str(STEPS), *args)
             for mode, args in MODES.items()}
    run = Run(load_experiment(CONFIG, seed=1))
    batch = np.array([run.step() for _ in range(STEPS)])
    run.close()
    for mode, proc in procs.items():
        _, err = proc.communicate(timeout=240)
        assert proc.returncode == 0, err
        graph = read_trace(tmp_path / mode / "trajectory.csv")
        assert graph.shape == batch.shape and np.array_equal(graph, batch), mode
    assert len({tuple(b) for b in motor_columns(batch, "b")}) > 1       # H2 steered: b changed during the run
    import subprocess
    import sys
    verify = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--verify",
                             str(tmp_path / "processes"), "--run-dir", str(tmp_path / "verify"), "--quiet",
                             "--no-figure"], capture_output=True, text=True, timeout=200)
    assert verify.returncode == 0 and "identical" in verify.stdout, verify.stderr


def test_the_contact_page_is_its_csv_and_its_prose_holds_to_it(tmp_path):
    import shutil

    import contact_table
    docs = ROOT / "docs"
    rows = {r["setting"]: r for r in contact_table.read_rows(docs / "engines_contact.csv")}
    page = (docs / "engines.md").read_text()
    assert "\n".join(contact_table.table(list(rows.values()))) in page
    ode, slip = rows["ODE (the authors' simulator)"], rows["mujoco slip"]
    for key in ("turn_yaw", "turn_radius"):                         # "within 2 % of the reference's"
        assert abs(float(slip[key]) / float(ode[key]) - 1) < 0.02
    third = float(rows["mujoco own friction"]["turn_yaw"]) / float(rows["pybullet"]["turn_yaw"])
    half = float(rows["mujoco own friction, 0.005 s (the MuJoCo robot's)"]["turn_yaw"]) / float(
        rows["pybullet"]["turn_yaw"])
    assert 0.30 < third < 0.40 and 0.45 < half < 0.55                 # "about a third ... half as fast"
    assert f"`mujoco_slip_damping` ({SimConfig().mujoco_slip_damping:g} per s)" in page
    # The script as its docstring gives it, into a copy of docs/.
    (tmp_path / "docs").mkdir()
    shutil.copy(docs / "engines.md", tmp_path / "docs" / "engines.md")
    assert contact_table.main(["--out", str(tmp_path / "out"), "--publish"], docs=tmp_path / "docs") == 0
    again = {r["setting"]: r for r in contact_table.read_rows(tmp_path / "docs" / "engines_contact.csv")}
    assert {k: {c: v for c, v in r.items() if c != "seconds"} for k, r in again.items()} == \
        {k: {c: v for c, v in r.items() if c != "seconds"} for k, r in rows.items()}       # deterministic


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_the_study_scripts_take_the_engine_and_a_sweep_takes_it_in_its_grid(tmp_path):
    import csv
    import subprocess
    import sys

    import reproduce

    from hk_bringup.experiments import run_changes
    from hk_bringup.sweep import Sweep, Task
    for contact in ("slip", "mujoco"):
        assert reproduce.main(["--engine", "mujoco", "--contact", contact, "--quick", "--out",
                               str(tmp_path / f"reproduce_mujoco_{contact}"), "--jobs", "1", "--paradigms", "p"]) == 0
    args = reproduce.parse_args(["--engine", "mujoco", "--quick", "--out", str(tmp_path / "reproduce_mujoco_slip"),
                                 "--paradigms", "p"])
    run = reproduce.sweep(args).config(Task((), "p", 1))
    assert (run.sim.engine, run.sim.contact) == ("mujoco", "slip")
    assert "# Reproduction of figure 3 on MuJoCo, contact slip" in (
        tmp_path / "reproduce_mujoco_slip" / "report.md").read_text()
    (tmp_path / "docs").mkdir()
    reproduce.publish(args, tmp_path / "docs")
    published = (tmp_path / "docs" / "reproduction_mujoco_slip.md").read_text()
    assert "](figure3_mujoco_slip.png)" in published and (tmp_path / "docs" / "figure3_mujoco_slip.png").exists()
    with pytest.raises(SystemExit):
        reproduce.parse_args(["--contact", "mujoco"])                      # a contact without its engine
    # engine_study.py over those runs, into a copy of the docs' kept results
    import shutil

    import engine_study
    for kept in (ROOT / "docs").glob("*.csv"):
        shutil.copyfile(kept, tmp_path / "docs" / kept.name)
    shutil.copyfile(ROOT / "docs" / "engines.md", tmp_path / "docs" / "engines.md")
    assert engine_study.main(["--runs", str(tmp_path), "--out", str(tmp_path / "study"), "--publish"],
                             docs=tmp_path / "docs") == 0
    measured = engine_study.read(tmp_path / "docs" / "engines_behaviour.csv")
    assert [(r["setting"], r["seed"]) for r in measured] == [("slip", "1"), ("mujoco", "1")]
    assert "| MuJoCo, contact slip |" in (tmp_path / "docs" / "engines.md").read_text()
    import defects
    d = defects.parse_args(["--engine", "mujoco", "--contact", "mujoco", "--quick"])
    assert run_changes(d)["sim"] == {"defect_time": 155.0, "engine": "mujoco", "contact": "mujoco"}
    assert Sweep(tmp_path / "d", [Task((("sim.defect", "weak_motor"),), "p", 1)], {"*": ROOT / "config" /
                 "paper.yaml"}, run_changes(d)).config(Task((("sim.defect", "weak_motor"),), "p", 1)).sim.engine \
        == "mujoco"
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "sweep.py"), str(ROOT / "config" / "paper.yaml"),
                          "--grid", "sim.engine=pybullet,mujoco", "--seeds", "1", "--quick", "--workers", "1",
                          "--out", str(tmp_path / "sweep")], capture_output=True, text=True, timeout=240)
    assert out.returncode == 0, out.stderr
    rows = list(csv.DictReader(open(tmp_path / "sweep" / "results.csv")))
    assert [r["sim.engine"] for r in rows] == ["pybullet", "mujoco"]


def test_the_engines_page_says_what_its_kept_files_hold():
    import engine_study
    from benchmarks import engines
    from benchmarks.tables import between
    page = (ROOT / "docs" / "engines.md").read_text()
    figures = json.loads((ROOT / "docs" / "bench" / "engines.json").read_text())["figures"]
    assert between(page, engines.SPEED_START, engines.SPEED_END,
                   engines.speed_text(figures).rstrip("\n").split("\n")) == page          # bench.py wrote it
    assert between(page, engine_study.TABLE_START, engine_study.TABLE_END,
                   engine_study.table(ROOT / "docs")) == page                            # engine_study.py wrote it
    rows = engine_study.read(ROOT / "docs" / "engines_behaviour.csv")
    pybullet = engine_study.read(ROOT / "docs" / "generality_behaviour.csv", {"form": "homeokinetic",
                                                                            "paradigm": "p"})
    slip = [r for r in rows if r["setting"] == "slip"]
    # "p's turning actions turn this body about half as much", "goes straight a quarter of the time, 58 %"
    ratio = np.mean([abs(engine_study.column(slip, f"yaw_{a}").mean() / engine_study.column(pybullet,
                                                                                            f"yaw_{a}").mean())
                     for a in ("left", "right")])
    assert 0.3 < ratio < 0.6
    assert 0.2 < engine_study.column(slip, "share_straight").mean() < 0.3
    assert round(100 * engine_study.column(pybullet, "share_straight").mean()) == 58
    # "p reaches about a third of its goals": against pybullet's, in the normal test
    goals = {f: engine_study.column(engine_study.read(ROOT / "docs" / f), "goals_normal", "p").mean()
             for f in ("results.csv", "results_mujoco_slip.csv")}
    assert 0.25 < goals["results_mujoco_slip.csv"] / goals["results.csv"] < 0.45
    # contact mujoco against the bridge study: "agree for h and m, and p reaches more through the bridge"
    own, bridge = (engine_study.read(ROOT / "docs" / f) for f in ("results_mujoco_mujoco.csv", "robots_results.csv"))
    for p in ("h", "m"):
        assert engine_study.column(own, "goals_normal", p).mean() < 1 and \
            engine_study.column(bridge, "goals_normal", p).mean() < 1
    assert engine_study.column(bridge, "goals_normal", "p").mean() > engine_study.column(own, "goals_normal",
                                                                                         "p").mean()


def test_the_gymnasium_environment_and_the_alternatives_script_run_on_mujoco():
    import alternatives
    import gymnasium as gym

    import hk_bringup.env  # noqa: F401  (registers hk/GoalEnv-v0)
    from hk_sim.mujoco_world import MujocoSimulator
    env = gym.make("hk/GoalEnv-v0", config=str(CONFIG))
    env.reset(seed=1)
    first = [env.step(np.array([0.5, 1.0]))[0].tolist() for _ in range(5)]
    assert isinstance(env.unwrapped.run.sim, MujocoSimulator)
    env.reset(seed=1)
    assert [env.step(np.array([0.5, 1.0]))[0].tolist() for _ in range(5)] == first        # deterministic
    env.close()
    args = alternatives.parse_args(["--engine", "mujoco", "--contact", "mujoco"])
    assert args.out.name == "alternatives_mujoco_mujoco.csv" and args.engine_keys["contact"] == "mujoco"
