#!/usr/bin/env python3
"""The paper's experiment on a robot the project never simulated: the MuJoCo four-wheeler (hk_mujoco) through the
robot bridge (hk_robot), paradigms h, p and m, the paper's schedule, both tests (docs/robots.md).

    .venv/bin/python scripts/robots.py                  # h, p, m x seeds 1-10: table, figure 3, report
    .venv/bin/python scripts/robots.py --quick          # the quick schedule, seeds 1 2: the smoke variant

Each run is run_graph.py with config/mujoco.yaml and config/mujoco_graph.yaml, the robot at --factor times real
time, --jobs runs at a time (default 1: one process per node takes both cores; a composed graph takes one), one
process per node or --composed; the defect is the
bridge's (the chosen wheel's command and reading inverted from defect_time). Resumable: a run whose summary says
complete is not run again. Writes results.csv (goals and late steps per run), goals.png (figure 3 for the robot),
behaviour.csv (what each of p's actions did to the wheels and the turn in each run's normal test), turning.csv
(the turn each body gives for the same wheel commands, open loop: the MuJoCo robot against the Nimm4 of hk_sim)
and report.md into --out.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

import numpy as np
import yaml

from hk_bringup.behaviour import ACTIONS, action_effects
from hk_bringup.experiments import goals, mann_whitney, spread, write_table
from hk_bringup.graph import load_run_config, users_sections
from hk_bringup.params import load_experiment
from hk_bringup.results import read_trace
from hk_bringup.sweep import ParadigmsArgument, SeedsArgument
from hk_common.config import ConfigError
from hk_common.files import write_atomic
from hk_common.schedule import Schedule
from hk_mujoco.model import WHEELS, ModelParams
from hk_mujoco.node import PARAMETERS as ROBOT_PARAMETERS
from hk_mujoco.robot import MujocoRobot
from hk_robot.config import BridgeParams
from hk_sim.trace import plot_goals

ROOT = Path(__file__).resolve().parents[1]
MODEL_KEYS = {f.name for f in dataclasses.fields(ModelParams)}
GRAPH = ROOT / "config" / "mujoco_graph.yaml"
CONFIG = ROOT / "config" / "mujoco.yaml"
PARADIGMS = ("h", "p", "m")
PAPER = {"h": 2.5, "p": 27.0, "m": 34.0}               # the paper's mean goals in the normal test (its figure 3)
COLUMNS = ("paradigm", "seed", "goals_normal", "goals_defect", "late_commands", "steps", "pace_x_real_time",
           "wall_s")
# A left turn's wheel commands (left, right): at H1's usual amplitude on the MuJoCo robot (behaviour.csv: y^R of
# about 0.30 and 0.41), at twice that, and the action at full command (0.5, 1); a right turn mirrors them.
TURN_COMMANDS = ((0.30, 0.41), (0.60, 0.82), (0.50, 1.00))
TURN_SETTLE_S, TURN_MEASURE_S = 3.0, 3.0
HK_SIM_BEHAVIOUR = ROOT / "docs" / "generality_behaviour.csv"   # the Nimm4's in hk_sim (scripts/generality.py)


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "robots", help="where the runs and results go")
    ap.add_argument("--seeds", action=SeedsArgument, help="seeds, e.g. 1-10 or 1,3,5 (default 1-10; 1 2 with "
                    "--quick)")
    ap.add_argument("--factor", type=float, default=4.0, help="the robot's real-time factor (default 4: "
                    "docs/performance.md has the highest the graph keeps up with)")
    ap.add_argument("--composed", action="store_true", help="each graph in one process (run_graph.py --composed)")
    ap.add_argument("--jobs", type=int, default=1, help="runs at a time (default 1; a composed graph keeps one core "
                    "busy, so on 2 cores --composed --jobs 2 uses both)")
    ap.add_argument("--quick", action="store_true", help="the quick schedule, two seeds unless --seeds is given")
    ap.add_argument("--paradigms", action=ParadigmsArgument, among=PARADIGMS, default=list(PARADIGMS),
                    help="the paradigms "
                    "to run (default all three)")
    ap.add_argument("--robot", metavar="KEY=VALUE", action="append", default=[], help="a parameter of the MuJoCo "
                    "robot's node for every run, e.g. wheel_friction=0.3 (repeatable; a variant of the robot, so "
                    "give it its own --out)")
    ap.add_argument("--h2", metavar="KEY=VALUE", action="append", default=[], help="a parameter of H2 for every run, "
                    "e.g. b_actions=[0.25,1.0,0.25,1.0,1.0,1.0,1.0,1.0,1.0,0.25,1.0,0.25] (repeatable; a variant "
                    "of the framework, so give it its own --out)")
    ap.add_argument("--publish", nargs="?", const="robots", metavar="PREFIX", help="also write the results into "
                    "docs/ as PREFIX_results.csv, PREFIX_goals.png, PREFIX_behaviour.csv, PREFIX_turning.csv and "
                    "PREFIX_report.md (default prefix: robots, as the documentation shows them)")
    args = ap.parse_args(argv)
    if not args.factor > 0:
        ap.error("--factor must be positive")
    if args.jobs < 1:
        ap.error("--jobs must be at least 1")
    args.robot_params = {"real_time_factor": args.factor, **settings(ap, "--robot", args.robot)}
    args.h2_params = settings(ap, "--h2", args.h2)
    unknown = set(args.robot_params) - set(ROBOT_PARAMETERS)
    if unknown:
        ap.error(f"--robot: {', '.join(sorted(unknown))} is no parameter of the MuJoCo robot's node; it has "
                 f"{', '.join(ROBOT_PARAMETERS)}")
    args.seeds = args.seeds or ([1, 2] if args.quick else list(range(1, 11)))
    return args


def settings(ap, option: str, items: list[str]) -> dict:
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            ap.error(f"{option} {item!r}: give KEY=VALUE")
        out[key] = yaml.safe_load(value)
    return out


def config_file(args) -> Path:
    """config/mujoco.yaml, or with --h2 a copy with H2's parameters set, in --out (ConfigError if they are bad)."""
    if not args.h2_params:
        return CONFIG
    doc = yaml.safe_load(CONFIG.read_text())
    doc.setdefault("/**/hk_h2", {"ros__parameters": {}})["ros__parameters"].update(args.h2_params)
    path = args.out / "config.yaml"
    write_atomic(path, "# config/mujoco.yaml with robots.py --h2 " + " ".join(args.h2) + "\n"
                 + yaml.safe_dump(doc, sort_keys=False))
    load_experiment(path, swapped=users_sections(GRAPH))
    return path


def graph_file(args) -> Path:
    """config/mujoco_graph.yaml with the robot's parameters of this study, in --out."""
    graph = yaml.safe_load(GRAPH.read_text())
    graph["nodes"][0]["params"] = args.robot_params
    path = args.out / "graph.yaml"
    write_atomic(path, yaml.safe_dump(graph, sort_keys=False))
    return path


def run_one(args, paradigm: str, seed: int) -> dict:
    """One run's row; the run itself only if its directory holds no complete one."""
    run_dir = args.out / "runs" / f"{paradigm}_s{seed}"
    summary_file = run_dir / "summary.json"
    if not (summary_file.exists() and json.loads(summary_file.read_text()).get("complete")):
        cmd = [sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--config", str(args.config),
               "--graph", str(args.graph), "--realtime", "--paradigm", paradigm, "--seed", str(seed),
               "--run-dir", str(run_dir), "--overwrite", "--quiet", "--no-figure", *(["--quick"] if args.quick else []),
               *(["--composed"] if args.composed else [])]
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            raise SystemExit(f"run {paradigm} seed {seed} failed (exit {done.returncode}): {done.stderr.strip()}")
    ran_with = yaml.safe_load((run_dir / "graph.yaml").read_text())["nodes"][0].get("params", {})
    if {**ran_with, "real_time_factor": args.factor} != args.robot_params:
        raise SystemExit(f"{run_dir} ran the robot with {ran_with}, not {args.robot_params}: give this variant "
                         f"its own --out")
    ran, want = (load_run_config(run_dir / "config.yaml").h2,
                 load_experiment(args.config, swapped=users_sections(GRAPH), paradigm=paradigm).h2)
    if ran != want:
        raise SystemExit(f"{run_dir} ran H2 with other parameters than this call's (--h2 "
                         f"{' '.join(args.h2) or 'none'}): give this variant its own --out")
    s = json.loads(summary_file.read_text())
    return {"paradigm": paradigm, "seed": seed, "goals_normal": s["goals_normal"], "goals_defect": s["goals_defect"],
            "late_commands": s["late_commands"], "steps": s["steps"],
            "pace_x_real_time": round(s["simulated_s"] / s["stepping_s"], 2), "wall_s": round(s["wall_s"], 1)}


def behaviour(args, seed: int) -> dict:
    """What p's actions did in the run's normal test (hk_bringup.behaviour)."""
    run_dir = args.out / "runs" / f"p_s{seed}"
    cfg = load_run_config(run_dir / "config.yaml")
    a, b = Schedule(cfg.task, cfg.sim.control_dt).windows["normal"]
    return {"body": "mujoco", "seed": seed, **action_effects(read_trace(run_dir / "trajectory.csv")[a:b], cfg)}


def turning(robot_params: dict) -> list[dict]:
    """The mean wheel ratio (left / right), yaw rate and speed each body gives for TURN_COMMANDS held from rest,
    over TURN_MEASURE_S after TURN_SETTLE_S: the Nimm4 of hk_sim (config/paper.yaml's body) and the MuJoCo robot
    (hk_mujoco's model with the study's ``robot_params``), in the middle of their arenas."""
    from hk_sim.world import Simulator

    sim_cfg = load_experiment(ROOT / "config" / "paper.yaml", paradigm="h").sim
    bridge = load_experiment(ROOT / "config" / "mujoco.yaml", swapped=users_sections(GRAPH)).node_params["hk_sim"]
    full_rate = bridge.get("max_wheel_rate", BridgeParams.max_wheel_rate)          # rad/s at command 1
    settle, steps = round(TURN_SETTLE_S / sim_cfg.control_dt), round((TURN_SETTLE_S + TURN_MEASURE_S) /
                                                                     sim_cfg.control_dt)
    rows = []
    for left, right in TURN_COMMANDS:
        with Simulator(sim_cfg) as sim:
            sim.reset(1)
            obs = [sim.step([left, right, left, right]) for _ in range(steps)][settle:]
        wheel = np.array([o.wheel for o in obs])
        velocity = np.array([o.velocity for o in obs])
        rows.append({"body": "hk_sim nimm4", "cmd_left": left, "cmd_right": right,
                     "wheel_ratio": (wheel[:, 0] + wheel[:, 2]).mean() / (wheel[:, 1] + wheel[:, 3]).mean(),
                     "yaw_rate": velocity[:, 2].mean(), "speed": np.hypot(velocity[:, 0], velocity[:, 1]).mean()})
        robot = MujocoRobot(ModelParams(**{k: v for k, v in robot_params.items() if k in MODEL_KEYS}))
        robot.command({j: full_rate * (left if "left" in j else right) for j in WHEELS})
        per_step = round(sim_cfg.control_dt / robot.model.opt.timestep)
        samples = []
        for k in range(steps):
            robot.step(per_step)
            if k >= settle:
                _, rate, _ = robot.joint_states()
                _, _, linear, angular = robot.base_pose()
                samples.append((rate[0] + rate[2], rate[1] + rate[3], angular[2], np.hypot(*linear[:2])))
        lsum, rsum, yaw, speed = np.array(samples).mean(axis=0)
        rows.append({"body": "mujoco", "cmd_left": left, "cmd_right": right, "wheel_ratio": lsum / rsum,
                     "yaw_rate": yaw, "speed": speed})
    return rows


def behaviour_lines(actions: list[dict], turns: list[dict]) -> list[str]:
    """The report's account of what p's actions did on this body and on the Nimm4 in hk_sim."""
    import csv
    nimm4 = [{k: float(v) for k, v in r.items() if k.startswith(("share_", "command_", "left_right_", "yaw_"))}
             for r in csv.DictReader(HK_SIM_BEHAVIOUR.open()) if r["form"] == "homeokinetic" and r["paradigm"] == "p"]

    def cell(rows, key):
        v = np.array([r[key] for r in rows if key in r], dtype=float)
        v = v[np.isfinite(v)]
        return f"{v.mean():.2f} [{v.min():.2f}, {v.max():.2f}]" if len(v) else "-"

    lines = ["What p's actions did in the normal test (behaviour.csv; the Nimm4 in hk_sim from "
             f"{HK_SIM_BEHAVIOUR.relative_to(ROOT)}): share of the steps, the wheels' left/right ratio, the yaw "
             "rate in rad/s (positive to the left of the motion); mean [min, max] over the seeds:", "",
             "| action | share, MuJoCo | share, hk_sim | y^R ratio asked, MuJoCo | wheel ratio, MuJoCo | wheel ratio, "
             "hk_sim | yaw, MuJoCo | yaw, hk_sim |", "|---|---|---|---|---|---|---|---|"]
    for a in ACTIONS:
        lines.append(f"| {a} | {cell(actions, f'share_{a}')} | {cell(nimm4, f'share_{a}')} | "
                     f"{cell(actions, f'command_ratio_{a}')} | {cell(actions, f'left_right_{a}')} | "
                     f"{cell(nimm4, f'left_right_{a}')} | {cell(actions, f'yaw_{a}')} | {cell(nimm4, f'yaw_{a}')} |")
    lines += ["", "The turn each body gives for the same wheel commands, held from rest (turning.csv; "
              f"{TURN_SETTLE_S:g} s to settle, the mean over the next {TURN_MEASURE_S:g} s):", "",
              "| command left / right | wheel ratio, hk_sim | yaw rad/s, hk_sim | wheel ratio, MuJoCo | yaw rad/s, "
              "MuJoCo | speed m/s (hk_sim / MuJoCo) |", "|---|---|---|---|---|---|"]
    for left, right in TURN_COMMANDS:
        sim, muj = (next(r for r in turns if r["body"] == body and (r["cmd_left"], r["cmd_right"]) == (left, right))
                    for body in ("hk_sim nimm4", "mujoco"))
        lines.append(f"| {left:.2f} / {right:.2f} | {sim['wheel_ratio']:.2f} | {sim['yaw_rate']:.2f} | "
                     f"{muj['wheel_ratio']:.2f} | {muj['yaw_rate']:.2f} | {sim['speed']:.2f} / {muj['speed']:.2f} |")
    return lines + [""]


def report(path: Path, args, rows: list[dict], wall: float, actions: list[dict], turns: list[dict]) -> None:
    changed = {**{k: v for k, v in args.robot_params.items() if k != "real_time_factor"}, **args.h2_params}
    lines = ["# The paper's experiment on the MuJoCo robot, through the robot bridge", "",
             f"Seeds {args.seeds}, {'the quick schedule' if args.quick else 'the paper schedule'}, the robot at "
             f"{args.factor:g}x real time{f' with {changed}' if changed else ''}, "
             f"{'composed' if args.composed else 'one process per node'}, {args.jobs} run(s) at a time; this "
             f"invocation took {wall:.0f} s (runs already done are not rerun), the runs "
             f"{sum(r['wall_s'] for r in rows):.0f} s between them.", "",
             "| paradigm | normal test: mean +- sd [min, max] | defective test | paper (normal) | late steps per run | "
             "pace (x real time) |", "|---|---|---|---|---|---|"]
    for p in args.paradigms:
        late = np.array([r["late_commands"] / r["steps"] for r in rows if r["paradigm"] == p])
        lines.append(f"| {p} | {spread(goals(rows, p, 'normal'))} | {spread(goals(rows, p, 'defect'))} | "
                     f"{PAPER[p]:g} | {100 * late.mean():.2f} % (max {100 * late.max():.2f} %) | "
                     f"{np.mean([r['pace_x_real_time'] for r in rows if r['paradigm'] == p]):.1f} |")
    tests = [line for a, b, case in (("h", "p", "normal"), ("h", "p", "defect"), ("p", "m", "defect"))
             if (line := mann_whitney(rows, a, b, case))]
    lines += ["", "Two-sided Mann-Whitney U tests on goals per run:", "", *(tests or ["- (too few runs)"]), "",
              "![goals](goals.png)", "", *(behaviour_lines(actions, turns) if actions else [])]
    write_atomic(path, "\n".join(lines))


def main(argv=None) -> int:
    args = parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    try:
        args.config = config_file(args)
    except ConfigError as err:
        raise SystemExit(f"--h2: {err}") from None
    args.graph = graph_file(args)
    t0 = time.perf_counter()
    # Seed by seed, so that an interrupted study has every paradigm of its first seeds; each run a subprocess.
    todo = [(p, seed) for seed in args.seeds for p in args.paradigms]
    with ThreadPoolExecutor(args.jobs) as pool:
        futures = {pool.submit(run_one, args, p, seed): (p, seed) for p, seed in todo}
        done = {}
        for future in as_completed(futures):
            row = done[futures[future]] = future.result()
            print(f"{row['paradigm']} seed {row['seed']}: goals {row['goals_normal']} normal, {row['goals_defect']} "
                  f"defective, {row['late_commands']} late steps", flush=True)
    rows = [done[task] for task in todo]
    write_table(args.out / "results.csv", rows, COLUMNS)
    window = "1 min" if args.quick else "10 min"
    plot_goals(args.out / "goals.png", [(f"{p}{'*' if case == 'defect' else ''}", goals(rows, p, case))
                                        for case in ("normal", "defect") for p in args.paradigms],
               f"Goals per test on the MuJoCo robot through the bridge ({len(args.seeds)} seeds; * defective)",
               reference=None if args.quick else PAPER, window=window)
    written = ["results.csv", "goals.png"]
    actions = [behaviour(args, seed) for seed in args.seeds] if "p" in args.paradigms else []
    turns = turning(args.robot_params) if actions else []
    if actions:
        write_table(args.out / "behaviour.csv", actions, list(actions[0]))
        write_table(args.out / "turning.csv", turns, list(turns[0]))
        written += ["behaviour.csv", "turning.csv"]
    report(args.out / "report.md", args, rows, time.perf_counter() - t0, actions, turns)
    print(f"results: {args.out} ({', '.join(written)}, report.md)")
    if args.publish:
        import shutil
        for name in written:
            shutil.copyfile(args.out / name, ROOT / "docs" / f"{args.publish}_{name}")
        report_text = (args.out / "report.md").read_text().replace("](goals.png)", f"]({args.publish}_goals.png)")
        write_atomic(ROOT / "docs" / f"{args.publish}_report.md", report_text)
        print(f"published: {', '.join(f'docs/{args.publish}_{n}' for n in [*written, 'report.md'])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
