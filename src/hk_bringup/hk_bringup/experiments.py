"""What the experiment scripts share (reproduce.py, hexapod.py, defects.py, ...): their runs' options (seeds, the
quick schedule, the engine), a sweep run to its rows, the goals of a paradigm, the median run, the tables and the
Mann-Whitney lines of their reports. Imports no rclpy.

A row is a run's summary (hk_bringup.results): paradigm, seed, goals_normal, goals_defect, ...
"""
from __future__ import annotations

import argparse
import csv
import os
from pathlib import Path

import numpy as np

from hk_common.paradigms import PARADIGMS
from hk_sim.engines import CONTACTS, ENGINES

from .params import QUICK
from .sweep import SeedsArgument, Sweep, run_sweep


def test_length(cfg) -> str:
    """How long the normal test of ``cfg`` lasts, for figures: "10 min" for the paper's, "60 s" for QUICK's."""
    seconds = cfg.task.test_normal_end - cfg.task.test_normal_start
    return f"{seconds / 60:g} min" if seconds >= 120 and seconds % 60 == 0 else f"{seconds:g} s"


# The columns of an experiment's results.csv, from each run's summary.
TABLE = ("paradigm", "seed", "goals_normal", "goals_defect", "path_m_normal", "path_m_defect", "collisions_normal",
         "collisions_defect", "goals_outside_tests", "wall_s", "graph")


def add_run_arguments(ap: argparse.ArgumentParser) -> None:
    """The options of an experiment script's runs: --seeds (default 1..10, 1 2 with --quick; ``seeds_of``),
    --jobs, --scheduler, --quick, and the engine (add_engine_arguments; ``run_changes``)."""
    ap.add_argument("--seeds", action=SeedsArgument, help="seeds, e.g. 1-10, 1,3,5 or 1 2 3 (default 1-10; 1 2 "
                    "with --quick)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count(), help="dask workers (default: one per core)")
    ap.add_argument("--scheduler", help="run on this dask scheduler (tcp://HOST:8786) instead of a local cluster")
    ap.add_argument("--quick", action="store_true", help="short schedule, two seeds unless --seeds is given")
    add_engine_arguments(ap)


def add_engine_arguments(ap: argparse.ArgumentParser) -> None:
    """--engine and --contact: the physics engine every run simulates in (docs/engines.md)."""
    ap.add_argument("--engine", choices=tuple(ENGINES), default="pybullet", help="the physics engine of every run "
                    "(default pybullet, the paper's runs; mujoco: docs/engines.md)")
    ap.add_argument("--contact", choices=CONTACTS, help="with --engine mujoco: its contact setting (default slip)")


def engine_changes(args: argparse.Namespace) -> dict:
    """The simulator's keys that --engine and --contact set (none for pybullet); SystemExit for a contact given
    without the engine that has it."""
    if args.engine == "pybullet":
        if args.contact is not None:
            raise SystemExit("error: --contact is the MuJoCo engine's: add --engine mujoco, or leave it out")
        return {}
    return {"engine": args.engine, "contact": args.contact or "slip"}


def run_changes(args: argparse.Namespace) -> dict:
    """The sections' changes of every run of an experiment script: the quick schedule (--quick) and the engine."""
    changes = {"task": QUICK["task"], "sim": dict(QUICK["sim"])} if args.quick else {}
    engine = engine_changes(args)
    if engine:
        changes["sim"] = {**changes.get("sim", {}), **engine}
    return changes


def seeds_of(args: argparse.Namespace) -> list[int]:
    return args.seeds or ([1, 2] if args.quick else list(range(1, 11)))


def run_all(runs: Sweep, scheduler: str | None, jobs: int | None) -> list[dict]:
    """Every run of the sweep done (or read back when an earlier call finished it), in paradigm and seed order;
    RuntimeError naming each run that failed."""
    outcome = run_sweep(runs, scheduler, jobs, progress=lambda line: print(line, flush=True))
    if outcome.failed:
        raise RuntimeError("; ".join(f"{t.describe()}: {err}" for t, err in outcome.failed.items()))
    order = ["h", "p", "m", *(p for p in PARADIGMS if p not in "hpm")]       # the paper's order first
    return sorted(outcome.rows.values(), key=lambda s: (order.index(s["paradigm"]), s["seed"]))


def write_table(path: Path, rows: list[dict], columns) -> None:
    """The rows as CSV with these columns (others left out), written whole or not at all."""
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, columns, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    tmp.replace(path)


def goals(rows: list[dict], paradigm: str, case: str) -> np.ndarray:
    """Goals per run of a paradigm in one test (``case``: normal or defect), in row order."""
    return np.array([r[f"goals_{case}"] for r in rows if r["paradigm"] == paradigm], dtype=float)


def median_run(rows: list[dict], paradigm: str, case: str) -> dict:
    """The paradigm's median run by goals in ``case`` (the lower of the two middle ones; ties by seed): a typical
    run, not the best, for the traces a report shows."""
    ranked = sorted((r for r in rows if r["paradigm"] == paradigm), key=lambda r: (r[f"goals_{case}"], r["seed"]))
    return ranked[(len(ranked) - 1) // 2]


def mean_sd(values: np.ndarray, digits: int = 1) -> str:
    """'mean +- sd' (the sample standard deviation; 0 for one value)."""
    return f"{values.mean():.{digits}f} +- {values.std(ddof=1) if len(values) > 1 else 0:.{digits}f}"


def spread(values: np.ndarray) -> str:
    """A table cell: 'mean +- sd [min, max]' of goals."""
    return f"{mean_sd(values)} [{values.min():.0f}, {values.max():.0f}]"


def mann_whitney(rows: list[dict], a: str, b: str, case: str) -> str | None:
    """A line on the two-sided Mann-Whitney U test of paradigm a's goals against b's in ``case`` (None if there
    are too few runs, or every run reached as many goals)."""
    from scipy.stats import mannwhitneyu
    x, y = goals(rows, a, case), goals(rows, b, case)
    if len(x) < 2 or len(y) < 2 or np.ptp(np.concatenate([x, y])) == 0:
        return None
    u, pval = mannwhitneyu(x, y, alternative="two-sided")
    return f"- {case}: {a} vs {b}: U = {u:.1f}, p = {pval:.3g}"
