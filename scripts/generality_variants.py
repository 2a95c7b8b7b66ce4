#!/usr/bin/env python3
"""What docs/generality.md measures beyond its table: the variants that each value of config/sox.yaml and
config/dep.yaml is chosen against, and the measurements behind its account of why the published forms are not
steered.

    .venv/bin/python scripts/generality_variants.py              # every variant in p, seeds 1-4; resumable
    .venv/bin/python scripts/generality_variants.py --publish    # ... and the results into docs/

The variants (VARIANTS) run as sweeps on dask.distributed (hk_bringup.sweep), one per parameters file, each task
a variant's keys (a learning hold, another time distance, Sox coupled, another learning rate, ...); OUT gets
variants.csv (a row per run) and variants.md (the table of goals). The mechanisms (mechanisms(), about a minute
of runs of their own) go into OUT/mechanisms.json: how far the wheels follow a change of b in one and in two
steps, Sox's and DEP's couplings alone, in the framework and with b held at one action, DEP's flip at an odd time
distance and its speed at even ones. --publish copies both files into docs/ as generality_variants.csv and
generality_mechanisms.json and puts the table into docs/generality.md between its markers.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from hk_bringup.batch import Run
from hk_bringup.experiments import TABLE, add_run_arguments, run_changes, write_table
from hk_bringup.params import load_experiment
from hk_bringup.results import columns, motor_columns
from hk_bringup.sweep import Sweep, Task, run_sweep
from hk_common.files import write_atomic
from hk_common.topics import sides
from hk_h2.goal_controller import action_b

ROOT = Path(__file__).resolve().parents[1]
PAPER, SOX, DEP = (ROOT / "config" / f"{name}.yaml" for name in ("paper", "sox", "dep"))
SEEDS = [1, 2, 3, 4]                    # the seeds the steerable forms' values were chosen on
HOLD = "prepost.learning_hold"
# row of the table -> (its parameters file, the keys every variant of the row changes, the columns: label -> keys)
VARIANTS = {
    "Sox, one per wheel": (SOX, (), {f"hold {n}" if n else "no hold": ((HOLD, n),) for n in (0, 2, 3, 5)}),
    "Sox, fully coupled": (SOX, (("h1.coupled", True),), {f"hold {n}" if n else "no hold": ((HOLD, n),)
                                                          for n in (0, 3, 8)}),
    "DEP, theta = 2": (DEP, (), {f"hold {n}" if n else "no hold": ((HOLD, n),) for n in (0, 3, 4, 6)}),
    "DEP, theta = 1": (DEP, (("h1.time_dist", 1),), {f"hold {n}" if n else "no hold": ((HOLD, n),)
                                                     for n in (0, 4)}),
    "the paper's homeokinetic H1": (PAPER, (), {"no hold": ((HOLD, 0),), "hold 3": ((HOLD, 3),)}),
    "Sox, one per wheel, no hold": (SOX, ((HOLD, 0),), {
        "eps_c, eps_a 0.05": (("h1.eps_c", 0.05), ("h1.eps_a", 0.05)), "eps_c 0.3": (("h1.eps_c", 0.3),),
        "eps_a 0.3": (("h1.eps_a", 0.3),), "sense 0.5": (("h1.sense", 0.5),), "sense 2": (("h1.sense", 2.0),)}),
    "DEP, theta = 2, hold 3": (DEP, ((HOLD, 3),), {"kappa 1.2 (dep.yaml)": (), "kappa 1.5": (("h1.kappa", 1.5),)}),
}
TABLE_START = "<!-- variants table: scripts/generality_variants.py --publish -->"
TABLE_END = "<!-- end of the variants table -->"


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "generality_variants")
    ap.add_argument("--publish", action="store_true", help="also write the results into docs/")
    add_run_arguments(ap)
    args = ap.parse_args(argv)
    args.seeds = args.seeds or SEEDS
    return args


def variant_tasks(config: Path, seeds) -> list[tuple[str, str, Task]]:
    """(row, column, task) of every variant run on ``config``'s parameters file."""
    return [(row, column, Task(tuple(base) + tuple(keys), "p", seed))
            for row, (file, base, cells) in VARIANTS.items() if file == config
            for column, keys in cells.items() for seed in seeds]


def run_variants(args) -> list[dict]:
    """A row per run: the variant's row and column of the table, its parameters file, its summary; RuntimeError
    naming each run that failed."""
    rows, changes = [], run_changes(args)
    for config in dict.fromkeys(file for file, _, _ in VARIANTS.values()):
        placed = variant_tasks(config, args.seeds)
        runs = Sweep(args.out / config.stem, list(dict.fromkeys(t for _, _, t in placed)), {"*": config}, changes)
        outcome = run_sweep(runs, args.scheduler, args.jobs, progress=lambda line: print(line, flush=True))
        if outcome.failed:
            raise RuntimeError("; ".join(f"{t.describe()}: {err}" for t, err in outcome.failed.items()))
        rows += [{"row": row, "column": column, "config": config.name, **outcome.rows[task]}
                 for row, column, task in placed]
    return rows


def table(rows: list[dict]) -> list[str]:
    """Goals normal / defective, means over the seeds: a line per row of VARIANTS, its own columns."""
    lines = []
    for row, (_, _, cells) in VARIANTS.items():
        out = []
        for column in cells:
            mine = [r for r in rows if r["row"] == row and r["column"] == column]
            normal, defect = (np.mean([r[f"goals_{case}"] for r in mine]) for case in ("normal", "defect"))
            out.append(f"{column}: {normal:.1f} / {defect:.1f}")
        lines.append(f"| {row} | {' | '.join(out)} |")
    widest = max(len(cells) for _, _, cells in VARIANTS.values())
    seeds = ", ".join(map(str, sorted({r["seed"] for r in rows})))
    return [f"| form | variants: goals normal / defective, mean of seeds {seeds} |" + " |" * (widest - 1),
            "|---" * (widest + 1) + "|", *lines]


def couplings(cfg, seconds: tuple[float, float], b_held=None) -> dict:
    """Means of H1's C over a window of a run: its diagonal, between wheels of one side and between the sides; the
    robot's speed and yaw rate (positive: to the left of the motion). ``b_held``: b from the end of the H1-only
    minute on, in place of H2's."""
    left, right = sides(cfg.motors)
    same = [(i, j) for group in (left, right) for i in group for j in group if i != j]
    cross = [(i, j) for i in left for j in right] + [(j, i) for i in left for j in right]
    start, end = (round(s / cfg.sim.control_dt) for s in seconds)
    h1_only = round(cfg.task.h1_only_end / cfg.sim.control_dt)
    run, cs, trace = Run(cfg), [], []
    for k in range(end):
        trace.append(run.step(None if b_held is None or k < h1_only else b_held))
        if k >= start:
            cs.append(run.framework.controller.C.copy())
    run.close()
    c, part = np.mean(cs, axis=0), np.array(trace[start:])
    direction = np.where(motor_columns(part, "wheel").mean(axis=1) >= 0, 1.0, -1.0)
    return {"diagonal": float(np.mean(np.diag(c))), "same_side": float(np.mean([c[i, j] for i, j in same])),
            "between_sides": float(np.mean([c[i, j] for i, j in cross])),
            "speed": float(np.hypot(*columns(part, "vx", "vy").T).mean()),
            "moving": float((np.hypot(*columns(part, "vx", "vy").T) > 0.2).mean()),
            "yaw_rate": float((columns(part, "yaw_rate")[:, 0] * direction).mean())}


def wheel_response(cfg, seconds: tuple[float, float]) -> dict:
    """How far the wheels follow a change of b: at each change of a motor's b at step k, the share of the way from
    the wheel's rate x^R_k to the command in force that the wheel has covered one step later (toward y^R_k) and
    two steps later (toward y^R_{k+1}); quartiles over every change whose way is more than 0.1 in the window."""
    start, end = (round(s / cfg.sim.control_dt) for s in seconds)
    run = Run(cfg)
    trace = np.array([run.step() for _ in range(end + 2)])
    run.close()
    b, x, y = (motor_columns(trace, name) for name in ("b", "wheel", "cmd"))
    shares = {1: [], 2: []}
    for k, i in zip(*np.nonzero(b[start:end] != b[start - 1:end - 1])):
        k += start
        if all(abs(y[k + j - 1, i] - x[k, i]) > 0.1 for j in shares):
            for j in shares:
                shares[j].append((x[k + j, i] - x[k, i]) / (y[k + j - 1, i] - x[k, i]))
    return {f"after_{j}": [float(q) for q in np.quantile(v, [0.25, 0.5, 0.75])] for j, v in shares.items()} | {
        "changes": len(shares[1])}


def mechanisms() -> dict:
    """The measurements of docs/generality.md's account, each on a run of its own (batch runner)."""
    sox = load_experiment(SOX).with_changes(h1={"coupled": True}, prepost={"learning_hold": 0})
    dep = load_experiment(DEP).with_changes(prepost={"learning_hold": 0})
    turn_left = action_b(load_experiment(PAPER).h2.b_actions, sox.motors)[0]
    window = (120.0, 300.0)
    out = {"window_s": list(window), "response": {
        seed: wheel_response(load_experiment(PAPER, seed=seed), (60.0, 360.0)) for seed in (1, 2)}}
    for name, cfg in (("sox_coupled", sox), ("dep_theta2", dep)):
        out[name] = {f"{how}_seed{seed}": couplings(cfg.with_changes(seed=seed, **mode), window, held)
                     for seed in (1, 2, 3)
                     for how, mode, held in (("alone", {"h2": {"paradigm": "h"}}, None), ("framework", {}, None),
                                             ("turn_left_held", {}, turn_left))}
    out["dep_alone_seed2"] = {f"time_dist{n}": couplings(dep.with_changes(seed=2, h2={"paradigm": "h"},
                                                                          h1={"time_dist": n}), (60.0, 300.0))
                              for n in (1, 2, 3, 4, 8)}
    return out


def publish(out: Path, rows: list[dict], docs_dir: Path = ROOT / "docs") -> None:
    import shutil
    shutil.copyfile(out / "variants.csv", docs_dir / "generality_variants.csv")
    shutil.copyfile(out / "mechanisms.json", docs_dir / "generality_mechanisms.json")
    page = docs_dir / "generality.md"
    head, _, rest = page.read_text().partition(TABLE_START)
    _, _, tail = rest.partition(TABLE_END)
    write_atomic(page, "\n".join([head + TABLE_START, *table(rows), TABLE_END]) + tail)
    print("published: docs/generality_variants.csv, docs/generality_mechanisms.json and the table of "
          "docs/generality.md")


def main(argv=None) -> int:
    args = parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    try:
        rows = run_variants(args)
    except KeyboardInterrupt:
        print("interrupted: finished runs are kept; rerun the same command to resume", file=sys.stderr)
        return 130
    write_table(args.out / "variants.csv", rows, ("row", "column", "config", *TABLE))
    write_atomic(args.out / "variants.md", "\n".join(table(rows)) + "\n")
    if not args.quick:
        write_atomic(args.out / "mechanisms.json", json.dumps(mechanisms(), indent=1) + "\n")
    if args.publish:
        publish(args.out, rows)
    print(f"wrote {args.out}/variants.csv, variants.md{'' if args.quick else ', mechanisms.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
