#!/usr/bin/env python3
"""A sweep on dask.distributed: every combination of the grid's values x paradigms x seeds, one run each.

    .venv/bin/python scripts/sweep.py config/paper.yaml --grid h1.eps=0.05,0.1,0.2 --seeds 1-10 [--paradigms p,h,m]
                            [--graph] [--scheduler tcp://HOST:8786] [--workers N] [--out DIR] [--verify N]

A grid key is ``section.name`` (sections sim, task, h1, prepost, h2, or as a parameters file names them, hk_sim,
hk_h1, hk_pre, hk_post, hk_h2) or a name that only one section has; the values are read as YAML. Without
--scheduler a LocalCluster with one worker per core runs the tasks and is stopped at the end. Each task writes
DIR/runs/<task>/ (the run directory, its summary.json the task's row); at the end DIR/results.csv (a row per task),
DIR/goals.png (goals against each swept value, per paradigm, mean and spread over the seeds) and DIR/report.md (the
best setting). Rerunning the same command skips the finished tasks; another sweep into the same DIR is refused
(DIR/sweep.json names the sweep it holds); Ctrl-C leaves every finished row whole. --verify N then checks N
finished tasks (spread over the list) as `run_graph.py --verify` does: its run directory is what its manifest says,
and its run repeated from its own config.yaml into DIR/verify/<task>/ gives the same trajectory.csv byte for byte.
Exit status: 0 every task done (and verified), 1 some failed or did not verify (listed), 2 a bad command.
"""
from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from pathlib import Path

import numpy as np

from hk_bringup.params import QUICK, load_experiment
from hk_bringup.sweep import (
    ROW,
    ParadigmsArgument,
    SeedsArgument,
    Sweep,
    Task,
    fingerprint,
    grid_key,
    parse_grid,
    run_sweep,
    tasks_of,
    verify_sample,
)
from hk_common.config import ConfigError
from hk_common.files import write_atomic

SWEEP_FILE = "sweep.json"      # which sweep an --out holds: its tasks, the fingerprint of each configuration, the mode


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("config", type=Path, help="the parameters file every task starts from")
    ap.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2,...", help="a swept key (repeatable)")
    ap.add_argument("--seeds", action=SeedsArgument, default=list(range(1, 11)),
                    help="seeds, e.g. 1-10, 1,3,5 or 1 2 3 (default 1-10)")
    ap.add_argument("--paradigms", action=ParadigmsArgument, help="p,h,m or p h m (default: the config's own)")
    ap.add_argument("--graph", action="store_true", help="every run through the ROS 2 graph")
    ap.add_argument("--quick", action="store_true", help="every task on the quick schedule (run_graph.py --quick)")
    ap.add_argument("--scheduler", help="address of a running dask scheduler (default: a LocalCluster here)")
    ap.add_argument("--workers", type=int, help="LocalCluster workers (default: one per core)")
    ap.add_argument("--out", type=Path, default=Path("runs/sweep"))
    ap.add_argument("--verify", type=int, default=0, metavar="N", help="after the sweep, verify N of its finished "
                    "tasks: manifest holds, rerun identical (default 0)")
    return ap.parse_args(argv)


def build(args) -> tuple[Sweep, list[tuple[str, list]]]:
    """The sweep the command describes; ValueError or ConfigError (naming the key) before anything runs."""
    base = load_experiment(args.config)
    grid = [parse_grid(g) for g in args.grid]
    for key, _ in grid:
        grid_key(base, key)
    tasks = tasks_of(grid, args.paradigms or [base.paradigm], args.seeds)
    return Sweep(args.out, tasks, {"*": args.config}, QUICK if args.quick else {}, graph=args.graph), grid


def claim_out(out: Path, sweep: Sweep) -> None:
    """Make ``out`` this sweep's: new, or holding this same sweep (the same tasks, each with the same
    configuration, in the same mode), which the command then resumes; ConfigError if it holds another sweep's
    results or anything else."""
    def config_of(task):
        try:
            return fingerprint(sweep.config(task))
        except ConfigError:
            return None                 # (a bad value: the task fails and is listed)
    identity = {"tasks": {t.name: config_of(t) for t in sweep.tasks}, "graph": sweep.graph}
    marker = out / SWEEP_FILE
    if marker.is_file():
        try:
            held = json.loads(marker.read_text())
        except ValueError:
            held = None
        if held != identity:
            raise ConfigError(f"--out {out} holds another sweep (its {SWEEP_FILE} differs: another configuration, "
                              f"grid, paradigms, seeds, --quick or --graph): give this one an --out of its own")
        return
    if out.exists() and any(out.iterdir()):
        raise ConfigError(f"--out {out} is not empty and holds no sweep: give an --out that is new or empty")
    out.mkdir(parents=True, exist_ok=True)
    write_atomic(marker, json.dumps(identity, indent=1))


def write_results(path: Path, sweep: Sweep, grid, rows: dict[Task, dict]) -> None:
    text = io.StringIO()
    out = csv.writer(text, lineterminator="\n")
    out.writerow([*(k for k, _ in grid), *ROW])
    out.writerows([*(v for _, v in task.values), *(rows[task][c] for c in ROW)] for task in sweep.tasks
                  if task in rows)
    write_atomic(path, text.getvalue())


def figure(path: Path, sweep: Sweep, grid, rows: dict[Task, dict]) -> None:
    """Goals against each swept value: a series per paradigm and test, each offset a little along x so that none
    hides another; legend outside the data."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    keys = [k for k, _ in grid] or [None]
    fig, axes = plt.subplots(1, len(keys), figsize=(5 * len(keys) + 2.2, 3.8), squeeze=False)
    paradigms = sorted({t.paradigm for t in sweep.tasks})
    series = [(p, case) for p in paradigms for case in ("goals_normal", "goals_defect")]
    offsets = np.linspace(-0.25, 0.25, len(series)) if len(series) > 1 else [0.0]
    for ax, key in zip(axes[0], keys):
        values = [v for k, vs in grid for v in vs if k == key] or [None]
        for (p, case), offset in zip(series, offsets):
            goals = [[rows[t][case] for t in rows if t.paradigm == p and dict(t.values).get(key) == v]
                     for v in values]
            mean = [np.mean(g) if g else np.nan for g in goals]
            std = [np.std(g) if g else np.nan for g in goals]
            ax.errorbar(np.arange(len(values)) + offset, mean, yerr=std, marker="o" if case == "goals_normal" else "s",
                        capsize=3, ls="-" if len(values) > 1 else "",
                        label=f"{p}, {'normal' if case == 'goals_normal' else 'defective'} test")
        ax.set_xticks(range(len(values)), [str(v) for v in values] if key else ["the configuration's own"])
        ax.set_xlim(-0.6, len(values) - 0.4)
        ax.set_xlabel(key or "(no grid)")
        ax.set_ylabel("goals in the test (mean, sd over seeds)")
    axes[0][-1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    cfg = sweep.config(sweep.tasks[0])
    fig.suptitle(f"{cfg.sim.robot}, H1 {cfg.h1_controller}, H2 by paradigm; {len({t.seed for t in sweep.tasks})} "
                 f"seeds per setting", fontsize=9)
    fig.tight_layout()
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(path)


def report(path: Path, args, sweep: Sweep, grid, outcome, verified: dict | None = None) -> None:
    settings: dict[tuple, list] = {}
    for task, row in outcome.rows.items():
        settings.setdefault((task.paradigm, task.values), []).append(row["goals_normal"] + row["goals_defect"])
    ranked = sorted(settings.items(), key=lambda kv: -np.mean(kv[1]))
    compute = sum(row["wall_s"] for row in outcome.rows.values())
    lines = [f"# Sweep of {args.config}", "",
             f"{len(sweep.tasks)} tasks: {len(outcome.rows)} done, {len(outcome.failed)} failed. "
             f"{outcome.ran} run by this command in {outcome.wall_s:.0f} s, {outcome.earlier} done by earlier ones; "
             f"the done tasks took {compute:.0f} s of run time in all.", "",
             "| paradigm | setting | seeds | goals, normal + defective test (mean +- sd) |", "|---|---|---|---|"]
    for (p, values), goals in ranked:
        setting = ", ".join(f"{k} = {v}" for k, v in values) or "(the config's own)"
        lines.append(f"| {p} | {setting} | {len(goals)} | {np.mean(goals):.1f} +- {np.std(goals):.1f} |")
    if ranked:
        top = np.mean(ranked[0][1])
        best = [(p, values) for (p, values), goals in ranked if np.mean(goals) == top]
        named = [f"paradigm {p}, {', '.join(f'{k} = {v}' for k, v in values) or 'the config as it is'}"
                 for p, values in best]
        lines += ["", (f"Best: {named[0]}" if len(best) == 1 else f"A tie of {len(best)} settings: {'; '.join(named)}")
                  + f": {top:.1f} goals over both tests (mean over seeds)."]
    if outcome.failed:
        lines += ["", "Failed:", *(f"- {t.describe()}: {err}" for t, err in outcome.failed.items())]
    if verified:
        lines += ["", f"Verified {len(verified)} tasks (manifest holds, rerun identical): "
                  f"{sum(v is None for v in verified.values())} hold.",
                  *(f"- {t.describe()}: {'holds' if v is None else v}" for t, v in verified.items())]
    write_atomic(path, "\n".join(lines) + "\n")


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        if args.verify < 0:
            raise ValueError(f"--verify {args.verify}: a number of tasks, 0 or more")
        sweep, grid = build(args)
    except (ValueError, ConfigError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    try:
        claim_out(args.out, sweep)
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    try:
        outcome = run_sweep(sweep, args.scheduler, args.workers)
    except KeyboardInterrupt:
        print("interrupted: the finished tasks' rows are kept; rerun the same command to go on", file=sys.stderr)
        return 130
    done = [task for task in sweep.tasks if task in outcome.rows]
    verified = verify_sample(sweep, done, args.verify, args.out / "verify") if args.verify else {}
    for task, differs in verified.items():
        print(f"verify {task.name}: {'holds, rerun identical' if differs is None else differs}")
    write_results(args.out / "results.csv", sweep, grid, outcome.rows)
    figure(args.out / "goals.png", sweep, grid, outcome.rows)
    report(args.out / "report.md", args, sweep, grid, outcome, verified)
    print(f"results: {args.out / 'results.csv'}, {args.out / 'goals.png'}, {args.out / 'report.md'}")
    return 1 if outcome.failed or any(v is not None for v in verified.values()) else 0


if __name__ == "__main__":
    raise SystemExit(main())
