#!/usr/bin/env python3
"""Reproduce the paper's results: paradigms h, p, m with 10 seeds each, every run the full schedule (learning,
normal test, defect, defective test); then figure 3 (goals per paradigm and case), figure 2 (traces of one run per
paradigm), a results table and a Markdown report beside the paper's figures.

    .venv/bin/python scripts/reproduce.py                     # 30 runs, batch runner, one dask worker per core
    .venv/bin/python scripts/reproduce.py --quick             # a short schedule, one seed: the smoke variant
    .venv/bin/python scripts/reproduce.py --graph --jobs 1    # every run through the real ROS 2 graph
    .venv/bin/python scripts/reproduce.py --scheduler tcp://HOST:8786   # on a dask cluster of your own
    .venv/bin/python scripts/reproduce.py --engine mujoco --contact slip --publish   # on MuJoCo, into docs/ too

It is the sweep of the paper's three paradigms (hk_bringup.sweep, as scripts/sweep.py), on dask.distributed.
Resumable: a finished run (its summary.json says complete, for the same configuration) is kept and skipped on a
rerun; an interrupted run leaves no half-written result. Every run directory holds its complete config.yaml, so
any single run can be repeated on its own: `.venv/bin/python scripts/run_graph.py --config <run>/config.yaml`.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import time
from pathlib import Path

from hk_bringup.experiments import (
    TABLE,
    add_engine_arguments,
    engine_changes,
    goals,
    mann_whitney,
    median_run,
    run_all,
    spread,
    test_length,
    write_table,
)
from hk_bringup.params import QUICK, ExperimentConfig
from hk_bringup.results import columns, read_trace
from hk_bringup.sweep import ParadigmsArgument, SeedsArgument, Sweep, Task, tasks_of
from hk_common.files import write_atomic

ROOT = Path(__file__).resolve().parents[1]
PAPER = {"h": 2.5, "p": 27.0, "m": 34.0}
ARENA = {False: "open arena (as in the paper)", True: "with the obstacle boxes of the authors' code"}
ARENA_SHORT = {False: "the open arena", True: "with the boxes"}
WHAT_RAN = ("Nimm4; h: homeokinetic H1 alone, p: H1 + framework + Q-learning H2, m: the manual motor primitives, "
            "no H1")


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, help="output directory (default runs/reproduce, or "
                    "runs/reproduce_obstacles with --obstacles)")
    ap.add_argument("--config-dir", type=Path, default=ROOT / "config",
                    help="where paper.yaml, paper_h.yaml and paper_m.yaml are")
    ap.add_argument("--paradigms", action=ParadigmsArgument, among=("h", "p", "m"), default=["h", "p", "m"],
                    help="h p m or h,p,m (default all three)")
    ap.add_argument("--seeds", action=SeedsArgument, help="seeds, e.g. 1-10, 1,3,5 or 1 2 3 (default 1..--runs)")
    ap.add_argument("--runs", type=int, default=10, help="runs per paradigm when --seeds is not given")
    ap.add_argument("--jobs", type=int, default=os.cpu_count(), help="dask workers of the local cluster (default: "
                    "one per core)")
    ap.add_argument("--scheduler", help="run on this dask scheduler (tcp://HOST:8786) instead of a local cluster")
    ap.add_argument("--quick", action="store_true", help="short schedule, one seed unless --seeds is given")
    ap.add_argument("--graph", action="store_true", help="run every run through the ROS 2 graph")
    ap.add_argument("--obstacles", action="store_true", help="the variant with the four obstacle boxes of the "
                    "authors' archived code (the paper's arena, the default, is open)")
    add_engine_arguments(ap)
    ap.add_argument("--publish", action="store_true", help="with --engine mujoco: also its report, results and "
                    "figures into docs/ (reproduction_mujoco_CONTACT.md, results_mujoco_CONTACT.csv, "
                    "figure3_mujoco_CONTACT.png, figure2_mujoco_CONTACT.png)")
    args = ap.parse_args(argv)
    args.engine_keys = engine_changes(args)
    if args.publish and not args.engine_keys:
        ap.error("--publish goes with --engine mujoco (the pybullet reproduction's pages are docs/reproduction.md "
                 "and docs/reproduction_obstacles.md)")
    args.contact = args.engine_keys.get("contact")
    args.label = "" if args.engine == "pybullet" else f"mujoco_{args.contact}"
    if args.out is None:
        args.out = ROOT / "runs" / "_".join(filter(None, ["reproduce", args.label,
                                                           "obstacles" if args.obstacles else ""]))
    if args.seeds is None:
        args.seeds = [1] if args.quick else list(range(1, args.runs + 1))
    return args


def sweep(args) -> Sweep:
    """The reproduction as a sweep: the paper's paradigms x seeds, each paradigm's own parameters file."""
    changes = {"sim": {"obstacles_on": True}} if args.obstacles else {}
    if args.engine_keys:
        changes = {"sim": {**changes.get("sim", {}), **args.engine_keys}}
    if args.quick:
        changes = {"task": QUICK["task"], "sim": {**changes.get("sim", {}), **QUICK["sim"]}}
    files = {p: args.config_dir / ("paper.yaml" if p == "p" else f"paper_{p}.yaml") for p in args.paradigms}
    return Sweep(args.out, tasks_of([], args.paradigms, args.seeds), files, changes, graph=args.graph)


def experiment(args, paradigm: str, seed: int) -> ExperimentConfig:
    return sweep(args).config(Task((), paradigm, seed))


def figure3(path: Path, args, results: list[dict]) -> None:
    """The paper's figure 3 from the runs; on the quick schedule without the paper's figures, which count goals in
    10 minutes."""
    from hk_sim.trace import plot_goals
    groups = [(p + mark, goals(results, p, case))
              for case, mark in (("normal", ""), ("defect", "*")) for p in args.paradigms]
    window = test_length(experiment(args, args.paradigms[0], args.seeds[0]))
    schedule = f"the quick schedule (tests of {window})" if args.quick else "the paper's schedule"
    plot_goals(path, groups, f"Figure 3: {ARENA_SHORT[args.obstacles]}, {schedule}; {WHAT_RAN}; * motor 1 (front "
               f"right) inverted", None if args.quick else PAPER, "paper (normal case)", window=window)


def figure2(path: Path, args, results: list[dict]) -> None:
    from hk_common.schedule import Schedule
    from hk_sim.trace import plot_traces
    panels, cfg = [], None
    for p in args.paradigms:
        seed = median_run(results, p, "normal")["seed"]    # typical, not the best
        cfg = experiment(args, p, seed)
        trace = read_trace(args.out / "runs" / f"{p}_s{seed}" / "trajectory.csv")
        a, b = Schedule(cfg.task, cfg.sim.control_dt).windows["normal"]
        n = next(r for r in results if r["paradigm"] == p and r["seed"] == seed)["goals_normal"]
        panels.append((f"{p}: seed {seed} (median run), normal test, {n} goals", columns(trace[a:b], "x", "y")))
    plot_traces(path, cfg.sim, panels, cfg.task, f"Figure 2: traces in the normal test; {WHAT_RAN}")


def targets(results: list[dict], paradigms, obstacles: bool) -> list[tuple[str, str, bool]]:
    """(target, measured figure, met) for each target whose paradigm was run. In the paper's open arena: the
    paper's figures. With the boxes (a variant the paper did not run): p against the authors' body in ODE (24.5
    goals there, docs/physics.md), and no target for m, which reaches no goal there even in ODE."""
    out = []
    mean = {p: (goals(results, p, "normal").mean(), goals(results, p, "defect").mean()) for p in paradigms}
    normal = [("p", "p at least 22", lambda n: n >= 22)] if obstacles else [
        ("h", "h about 2.5", lambda n: 2.5 / 1.5 <= n <= 2.5 * 1.5), ("p", "p at least 27", lambda n: n >= 27),
        ("m", "m about 34", lambda n: 34 / 1.5 <= n <= 51)]
    defect = [("p", "p* at least 80 % of p", lambda r: r >= 0.8)]
    if not obstacles:
        defect.insert(0, ("m", "m* at most a third of m", lambda r: r <= 1 / 3))
    for p, text, test in normal:
        if p in mean:
            out.append((f"normal test: {text}", f"{mean[p][0]:.1f}", test(mean[p][0])))
    for p, text, test in defect:
        if p in mean:
            n, d = mean[p]
            out.append((f"defective test: {text}", f"{d:.1f} / {n:.1f}", n > 0 and test(d / n)))
    return out


def engine_words(args) -> str:
    return "pybullet" if args.engine == "pybullet" else f"MuJoCo, contact {args.contact} (docs/engines.md)"


def report(path: Path, args, results: list[dict], wall: float) -> None:
    lines = ["# Reproduction of figure 3" + ("" if args.engine == "pybullet" else f" on {engine_words(args)}"), "",
             f"{len(results)} runs ({', '.join(args.paradigms)} x seeds {args.seeds}), "
             f"{'quick schedule' if args.quick else 'the full schedule of the paper'}, "
             f"{ARENA[args.obstacles]}, the Nimm4 simulated in {engine_words(args)}, "
             f"{'through the ROS 2 graph' if args.graph else 'batch runner'}; "
             f"this invocation took {wall:.0f} s of wall time (runs already done are not rerun); the runs "
             f"took {sum(r['wall_s'] for r in results):.0f} s between them.", "",
             "| paradigm | paper (normal) | normal: mean +- sd [min, max] | defective: mean +- sd [min, max] | "
             "defective / normal |", "|---|---|---|---|---|"]
    for p in args.paradigms:
        n, d = goals(results, p, "normal"), goals(results, p, "defect")
        ratio = d.mean() / n.mean() if n.mean() > 0 else float("nan")
        lines.append(f"| {p} | {'-' if args.quick else f'{PAPER[p]:g}'} | {spread(n)} | {spread(d)} | {ratio:.2f} |")
    lines += ["", "Two-sided Mann-Whitney U tests on goals per run:", ""]
    pairs = [(a, b) for i, a in enumerate(args.paradigms) for b in args.paradigms[i + 1:]]
    lines += [line for case in ("normal", "defect") for a, b in pairs if (line := mann_whitney(results, a, b, case))]
    if args.quick:
        lines += ["", f"Not scored against the paper's targets: they count goals in tests of 10 minutes, the quick "
                  f"schedule's last {test_length(experiment(args, args.paradigms[0], args.seeds[0]))}."]
    else:
        lines += ["", "Targets of the reproduction (\"about\": within a factor of 1.5 of the paper's mean):", "",
                  "| target | measured | met |", "|---|---|---|"]
        met = targets(results, args.paradigms, args.obstacles)
        lines += [f"| {name} | {value} | {'yes' if ok else 'no'} |" for name, value, ok in met]
    lines += ["", "![figure 3](figure3.png)", "", "![figure 2](figure2.png)", ""]
    write_atomic(path, "\n".join(lines))


def main(argv=None) -> int:
    args = parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    try:
        results = run_all(sweep(args), args.scheduler, args.jobs)
    except KeyboardInterrupt:
        print("interrupted: finished runs are kept; rerun the same command to resume", file=sys.stderr)
        return 130
    wall = time.perf_counter() - t0
    write_atomic(args.out / "reproduction.json", json.dumps(
        {"paradigms": args.paradigms, "seeds": args.seeds, "quick": args.quick, "graph": args.graph,
         "obstacles": args.obstacles, "engine": args.engine, "contact": args.contact if args.label else None,
         "configs": {p: str(args.config_dir / ("paper.yaml" if p == "p" else f"paper_{p}.yaml"))
                     for p in args.paradigms}, "wall_s": wall}, indent=2))
    write_table(args.out / "results.csv", results, TABLE)
    figure3(args.out / "figure3.png", args, results)
    figure2(args.out / "figure2.png", args, results)
    report(args.out / "report.md", args, results, wall)
    print(f"wrote {args.out}/results.csv, figure3.png, figure2.png, report.md ({wall:.0f} s)")
    if args.publish:
        publish(args, ROOT / "docs")
    return 0


def publish(args, docs: Path) -> None:
    """The report, its results and figures into ``docs``, named after the engine and contact."""
    label = args.label
    text = (args.out / "report.md").read_text()
    for figure in ("figure3", "figure2"):
        shutil.copyfile(args.out / f"{figure}.png", docs / f"{figure}_{label}.png")
        text = text.replace(f"]({figure}.png)", f"]({figure}_{label}.png)")
    write_atomic(docs / f"reproduction_{label}.md", text)
    write_atomic(docs / f"results_{label}.csv", (args.out / "results.csv").read_text())
    print(f"wrote docs/reproduction_{label}.md, results_{label}.csv, figure3_{label}.png, figure2_{label}.png")


if __name__ == "__main__":
    sys.exit(main())
