#!/usr/bin/env python3
"""Goals reached by the shipped alternatives beside the paper's framework, a few seeds each, batch runner.

    python scripts/alternatives.py                  # seeds 1-3: p, H1 = sox, H1 = dep, H2 = steering rule (s)

Each variant is one config file of config/ (the full schedule of the paper); the table goes to stdout and to
docs/alternatives.csv. Any row can be repeated through the graph: `python scripts/run_graph.py --config
config/<variant>.yaml --seed N` gives the same numbers.
"""
from __future__ import annotations

import argparse
import csv
import multiprocessing as mp
from pathlib import Path

import numpy as np

from hk_bringup.batch import run_batch
from hk_bringup.params import load_experiment

ROOT = Path(__file__).resolve().parents[1]
VARIANTS = {"p (paper: Q-learning over b, homeokinetic H1)": "paper.yaml", "H1 = Sox": "sox.yaml",
            "H1 = DEP": "dep.yaml", "H2 = steering rule (s)": "steering.yaml"}


def run_one(job):
    name, seed = job
    summary = run_batch(load_experiment(ROOT / "config" / VARIANTS[name], seed=seed))
    return name, seed, summary["goals_normal"], summary["goals_defect"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3])
    ap.add_argument("--jobs", type=int, default=mp.cpu_count())
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "alternatives.csv")
    args = ap.parse_args(argv)
    jobs = [(name, seed) for name in VARIANTS for seed in args.seeds]
    with mp.get_context("spawn").Pool(args.jobs) as pool:
        rows = sorted(pool.map(run_one, jobs), key=lambda r: (list(VARIANTS).index(r[0]), r[1]))
    tmp = args.out.with_suffix(".tmp")
    with open(tmp, "w", newline="") as f:
        csv.writer(f).writerows([("variant", "seed", "goals_normal", "goals_defect"), *rows])
    tmp.replace(args.out)
    print("| variant | seeds | goals, normal test | goals, defective test |\n|---|---|---|---|")
    for name in VARIANTS:
        mine = [r for r in rows if r[0] == name]
        normal, defect = (np.array([r[k] for r in mine]) for k in (2, 3))
        print(f"| {name} | {', '.join(str(r[1]) for r in mine)} | {normal.mean():.1f} ({', '.join(map(str, normal))}) "
              f"| {defect.mean():.1f} ({', '.join(map(str, defect))}) |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
