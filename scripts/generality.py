#!/usr/bin/env python3
"""The paper's claim tested: does the framework steer every self-organizing H1 it wraps (docs/generality.md)?

    .venv/bin/python scripts/generality.py             # every H1 form alone (h) and in the framework (p), 10 seeds
    .venv/bin/python scripts/generality.py --quick     # a short schedule, 2 seeds: the smoke variant

The forms of H1, each on the paper's schedule and arena: the paper's homeokinetic controller (config/paper.yaml);
Sox and DEP as published (the paper's experiment with the one line `controller: sox` or `controller: dep`); and
Sox and DEP as they are steerable (config/sox.yaml, config/dep.yaml: the values each needs, with the reasons). The
runs are one sweep per form on dask.distributed (hk_bringup.sweep), resumable: rerunning the same command skips
every finished run. OUT gets results.csv (a row per run, with its form), behaviour.csv (what H1 did in each run's
normal test: speed, time moving, reversals, how many 10 s windows it rolled, oscillated or stood; in p, the turn
actions' wheel ratio and yaw rate), traces.png (every form's median run), goals.png (figure 3 with a group per
form, the CPG hexapod's from docs/hexapod_results.csv beside them), mechanisms.png (what stops the published
forms, from runs of seed 1) and report.md (the table, Mann-Whitney U tests of p against h).
"""
from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from hk_bringup.batch import Run
from hk_bringup.behaviour import action_effects
from hk_bringup.experiments import (
    TABLE,
    add_run_arguments,
    goals,
    mann_whitney,
    median_run,
    run_all,
    run_changes,
    seeds_of,
    spread,
    test_length,
    write_table,
)
from hk_bringup.params import load_experiment
from hk_bringup.results import STEP_COLUMNS, columns, motor_columns, read_trace
from hk_bringup.sweep import Sweep, Task, tasks_of
from hk_common.files import write_atomic
from hk_common.schedule import Schedule
from hk_common.topics import sides
from hk_sim.trace import plot_goals, plot_traces

ROOT = Path(__file__).resolve().parents[1]
PARADIGMS = ("h", "p")
# form -> (its label in tables, in the figure, its parameters file: a path, or the controller that the paper's
# experiment runs as published, with nothing else changed)
FORMS = {"homeokinetic": ("homeokinetic (the paper's H1)", "HK", ROOT / "config" / "paper.yaml"),
         "sox_published": ("Sox as published", "Sox pub.", "sox"),
         "sox": ("Sox, steerable (config/sox.yaml)", "Sox", ROOT / "config" / "sox.yaml"),
         "dep_published": ("DEP as published", "DEP pub.", "dep"),
         "dep": ("DEP, steerable (config/dep.yaml)", "DEP", ROOT / "config" / "dep.yaml")}
HEXAPOD = ROOT / "docs" / "hexapod_results.csv"
MOVING = 0.2            # m/s: faster than this the robot counts as moving
WINDOW_S = 10.0         # the windows a test is classed in: stood, rolled, oscillated
OSCILLATING = 2         # more reversals than this in a window that moved: it oscillated


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "generality")
    ap.add_argument("--forms", nargs="+", choices=list(FORMS), default=list(FORMS))
    add_run_arguments(ap)
    args = ap.parse_args(argv)
    args.seeds = seeds_of(args)
    return args


def config_file(out: Path, form: str) -> Path:
    """The form's parameters file; for a published form, the paper's experiment with its controller named, written
    into OUT/configs/."""
    source = FORMS[form][2]
    if isinstance(source, Path):
        return source
    doc = yaml.safe_load((ROOT / "config" / "paper.yaml").read_text())
    doc.setdefault("/**/hk_h1", {"ros__parameters": {}})["ros__parameters"]["controller"] = source
    path = out / "configs" / f"{form}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, f"# The paper's experiment with H1 = {source} as published (scripts/generality.py).\n"
                 + yaml.safe_dump(doc, sort_keys=False))
    return path


def sweep(args, form: str) -> Sweep:
    changes = run_changes(args)
    return Sweep(args.out / form, tasks_of([], PARADIGMS, args.seeds), {"*": config_file(args.out, form)}, changes)


def behaviour(form: str, run: dict, runs: Sweep) -> dict:
    """What H1 did in the run's normal test (from its trajectory)."""
    task = Task((), run["paradigm"], run["seed"])
    cfg = runs.config(task)
    a, b = Schedule(cfg.task, cfg.sim.control_dt).windows["normal"]
    trace = read_trace(runs.run_dir(task) / "trajectory.csv")[a:b]
    speed = np.hypot(*columns(trace, "vx", "vy").T)
    wheel = motor_columns(trace, "wheel")
    direction = np.where(wheel.mean(axis=1) >= 0, 1.0, -1.0)
    reversed_ = direction[1:] != direction[:-1]
    minutes = len(trace) * cfg.sim.control_dt / 60
    width = round(WINDOW_S / cfg.sim.control_dt)
    stood = rolled = oscillated = 0
    for k in range(0, len(trace) - width + 1, width):
        if speed[k:k + width].mean() < MOVING:
            stood += 1
        elif reversed_[k:k + width - 1].sum() > OSCILLATING:
            oscillated += 1
        else:
            rolled += 1
    row = {"form": form, "paradigm": run["paradigm"], "seed": run["seed"], "speed": speed.mean(),
           "moving": (speed > MOVING).mean(), "reversals_per_min": reversed_.sum() / minutes,
           "windows_rolled": rolled, "windows_oscillated": oscillated, "windows_stood": stood}
    if run["paradigm"] == "p":
        row.update(action_effects(trace, cfg))
    return row


def couplings(config: Path, paradigm: str, seed: int, seconds: float) -> tuple[np.ndarray, np.ndarray]:
    """Time and Sox's mean same-side and cross-side coupling (off-diagonal C) over a run's first ``seconds``."""
    cfg = load_experiment(config, seed=seed, paradigm=paradigm)
    left, right = sides(cfg.motors)
    same = [(i, j) for group in (left, right) for i in group for j in group if i != j]
    cross = [(i, j) for i in left for j in right] + [(j, i) for i in left for j in right]
    run, out = Run(cfg), []
    for _ in range(round(seconds / cfg.sim.control_dt)):
        run.step()
        c = run.framework.controller.C
        out.append((np.mean([c[i, j] for i, j in same]), np.mean([c[i, j] for i, j in cross])))
    run.close()
    return np.arange(len(out)) * cfg.sim.control_dt, np.array(out)


def wheel_rates(config: Path, seed: int, changes: dict, start: float, seconds: float) -> tuple[np.ndarray, np.ndarray]:
    """Time and the wheels' rates x^R (H1 alone, b = 1) over ``seconds`` from ``start``."""
    cfg = load_experiment(config, seed=seed, paradigm="h").with_changes(h1=changes)
    run = Run(cfg)
    trace = np.array([run.step() for _ in range(round((start + seconds) / cfg.sim.control_dt))])
    run.close()
    part = trace[round(start / cfg.sim.control_dt):]
    return columns(part, "time")[:, 0], motor_columns(part, "wheel")


def switching(config: Path, seed: int, until: float, seconds: float) -> tuple[np.ndarray, ...]:
    """Time, b, x^R, x^C and y^C of the front left wheel in the framework while H2 explores (paradigm p), over
    the ``seconds`` before ``until`` in which that wheel turned fastest."""
    cfg = load_experiment(config, seed=seed, paradigm="p")
    run, rows = Run(cfg), []
    for k in range(round(until / cfg.sim.control_dt)):
        row = run.step()
        rows.append((k * cfg.sim.control_dt, run.framework.prepost.b[0], row[len(STEP_COLUMNS)],
                     run.framework.x_c[0], run.framework.y_c[0]))
    run.close()
    rows = np.array(rows[round(cfg.task.h1_only_end / cfg.sim.control_dt):])
    width = round(seconds / cfg.sim.control_dt)
    fastest = int(np.argmax(np.convolve(np.abs(rows[:, 2]), np.ones(width), "valid")))
    return tuple(rows[fastest:fastest + width].T)


def plot_mechanisms(path: Path, out: Path, seed: int = 1) -> None:
    """What stops the published forms (docs/generality.md): Sox's couplings, DEP's flip, x^C after b changes."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sox, dep = config_file(out, "sox_published"), config_file(out, "dep_published")
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.0))
    ax = axes[0]
    for paradigm, style in (("h", ":"), ("p", "-")):
        t, c = couplings(sox, paradigm, seed, 600.0)
        ax.plot(t, c[:, 0], style, color="tab:blue", label=f"same side, {paradigm}")
        ax.plot(t, c[:, 1], style, color="tab:red", label=f"between the sides, {paradigm}")
    ax.axvspan(0, 60, color="tab:gray", alpha=0.15, lw=0, label="H1 alone (b = 1)")
    ax.set(xlabel="time (s)", ylabel="mean off-diagonal C", title="Sox as published: its couplings\n"
           "(h: alone; p: in the framework, H2 exploring)")
    ax.legend(fontsize=7, frameon=False)
    ax = axes[1]
    for time_dist, colour in ((1, "tab:red"), (2, "tab:green")):
        t, x = wheel_rates(dep, seed, {"time_dist": time_dist}, 100.0, 3.0)
        ax.plot(t, x[:, 0], ".-", color=colour, label=f"time_dist {time_dist}")
    ax.set(xlabel="time (s)", ylabel="front left wheel x^R", title="DEP alone (b = 1): the wheel's rate\n"
           "at time_dist 1 (published) and 2")
    ax.legend(fontsize=7, frameon=False)
    ax = axes[2]
    t, b, x_r, x_c, y_c = switching(ROOT / "config" / "paper.yaml", seed, 360.0, 5.0)
    ax.step(t, b, where="post", color="k", label="b (front left)")
    ax.plot(t, x_r, ".-", color="tab:gray", label="x^R")
    ax.plot(t, x_c, ".-", color="tab:blue", label="x^C = x^R / b")
    ax.plot(t, y_c, ".-", color="tab:orange", label="y^C")
    ax.set(xlabel="time (s)", title="The framework while H2 explores: x^C jumps\nwhen b changes (the paper's H1)")
    ax.legend(fontsize=7, frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_form_traces(path: Path, sweeps: dict[str, Sweep], results: dict[str, list[dict]]) -> None:
    """The median run of every form in the normal test: alone (h) in the first row, in the framework (p) below."""
    panels, cfg = [], None
    for p in PARADIGMS:
        for form, rows in results.items():
            runs = sweeps[form]
            row = median_run(rows, p, "normal")
            cfg = runs.config(Task((), p, row["seed"]))
            a, b = Schedule(cfg.task, cfg.sim.control_dt).windows["normal"]
            trace = read_trace(runs.run_dir(Task((), p, row["seed"])) / "trajectory.csv")
            panels.append((f"{FORMS[form][1]} {p}: seed {row['seed']} (median), normal test, "
                           f"{row['goals_normal']} goals", columns(trace[a:b], "x", "y")))
    plot_traces(path, cfg.sim, panels, cfg.task, "Every H1 on the Nimm4, alone (h, top) and in the framework with "
                "Q-learning (p, bottom): the median run's normal test", columns=len(results))


def hexapod_rows() -> list[dict]:
    with open(HEXAPOD, newline="") as f:
        return [{**r, "seed": int(r["seed"]), "goals_normal": int(r["goals_normal"]),
                 "goals_defect": int(r["goals_defect"])} for r in csv.DictReader(f)]


def mean(rows: list[dict], key: str, digits: int = 2) -> str:
    values = np.array([r[key] for r in rows], dtype=float)
    return f"{np.nanmean(values):.{digits}f}" if np.isfinite(values).any() else "-"


def report(path: Path, args, results: dict[str, list[dict]], behaviours: list[dict], wall: float) -> None:
    lines = ["# Does the framework steer every self-organizing H1? The table", "",
             f"Seeds {args.seeds}, {'a quick schedule' if args.quick else 'the paper schedule and open arena'}, "
             f"batch runner; this invocation took {wall:.0f} s of wall time (runs already done are not rerun).", "",
             "| H1 | h normal | h defective | p normal | p defective | p vs h: Mann-Whitney p (normal, defective) |",
             "|---|---|---|---|---|---|"]
    for form, rows in results.items():
        cells = [spread(goals(rows, p, case)) for p in PARADIGMS for case in ("normal", "defect")]
        tests = [mann_whitney(rows, "p", "h", case) for case in ("normal", "defect")]
        pvals = ", ".join(t.rpartition("p = ")[2] if t else "-" for t in tests)
        lines.append(f"| {FORMS[form][0] if form in FORMS else form} | {' | '.join(cells)} | {pvals} |")
    lines += ["", "What H1 did in the normal test (means over the seeds; windows of 10 s):", "",
              "| H1 | paradigm | speed m/s | moving | reversals / min | windows rolled / oscillated / stood |"
              " turn left: left/right wheels, yaw rad/s | straight | turn right |",
              "|---|---|---|---|---|---|---|---|---|"]
    for form in results:
        for p in PARADIGMS:
            mine = [r for r in behaviours if r["form"] == form and r["paradigm"] == p]
            if not mine:
                continue
            turns = [f"{mean(mine, f'left_right_{a}')}, {mean(mine, f'yaw_{a}')} ({mean(mine, f'share_{a}')} of "
                     f"the time)" if p == "p" else "-" for a in ("left", "straight", "right")]
            lines.append(f"| {FORMS[form][1]} | {p} | {mean(mine, 'speed')} | {mean(mine, 'moving')} | "
                         f"{mean(mine, 'reversals_per_min', 1)} | {mean(mine, 'windows_rolled', 1)} / "
                         f"{mean(mine, 'windows_oscillated', 1)} / {mean(mine, 'windows_stood', 1)} | "
                         f"{' | '.join(turns)} |")
    lines += ["", "![goals](goals.png)", "", "![traces](traces.png)", ""]
    write_atomic(path, "\n".join(lines))


def main(argv=None) -> int:
    args = parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    results, behaviours, table = {}, [], []
    sweeps = {form: sweep(args, form) for form in args.forms}
    try:
        for form, runs in sweeps.items():
            print(f"{form}: {FORMS[form][0]}", flush=True)
            results[form] = run_all(runs, args.scheduler, args.jobs)
            behaviours += [behaviour(form, r, runs) for r in results[form]]
            table += [{"form": form, **r} for r in results[form]]
    except KeyboardInterrupt:
        print("interrupted: finished runs are kept; rerun the same command to resume", file=sys.stderr)
        return 130
    wall = time.perf_counter() - t0
    write_table(args.out / "results.csv", table, ("form", *TABLE))
    write_table(args.out / "behaviour.csv", behaviours, list(dict.fromkeys(k for r in behaviours for k in r)))
    plot_form_traces(args.out / "traces.png", sweeps, results)
    if HEXAPOD.exists() and not args.quick:
        results["CPG on the hexapod (docs/hexapod_results.csv)"] = hexapod_rows()
    groups = [(f"{FORMS[form][1] if form in FORMS else 'CPG'}\n{p}{mark}", goals(rows, p, case))
              for form, rows in results.items() for p, case, mark in (("h", "normal", ""), ("p", "normal", ""),
                                                                      ("p", "defect", "*"))]
    window = test_length(next(iter(sweeps.values())).config(Task((), "p", args.seeds[0])))
    body = "the Nimm4" if args.quick else "the Nimm4 (the CPG: the hexapod)"
    schedule = f"the quick schedule, tests of {window}" if args.quick else "the paper's schedule"
    plot_goals(args.out / "goals.png", groups, f"Every H1 alone (h) and in the framework with Q-learning (p), {body}, "
               f"{schedule}; * motor 1 inverted", reference=None if args.quick else {"HK\np": 27.0, "HK\nh": 2.5},
               window=window)
    if not args.quick:          # (about 40 s of runs of their own)
        plot_mechanisms(args.out / "mechanisms.png", args.out)
    report(args.out / "report.md", args, results, behaviours, wall)
    print(f"wrote {args.out}/results.csv, behaviour.csv, traces.png, goals.png, report.md"
          f"{'' if args.quick else ', mechanisms.png'} ({wall:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
