#!/usr/bin/env python3
"""Goals reached by the shipped alternatives beside the paper's framework, a few seeds each, batch runner.

    .venv/bin/python scripts/alternatives.py         # seeds 1-3: p, H2 = steering rule (s), H2 = the learned
                                                     # policy (c)
    .venv/bin/python scripts/alternatives.py --variants s c --seeds 1 2 3 4 5 6 7 8 9 10

Each variant is one config file of config/ (the full schedule of the paper); the table goes to stdout and to
runs/alternatives.csv (``--publish``: docs/alternatives.csv, which docs/swapping.md cites; ``--engine mujoco``:
runs/alternatives_mujoco_CONTACT.csv, docs/engines.md). Any row can be
repeated through the graph: `.venv/bin/python scripts/run_graph.py --config config/<variant>.yaml --seed N` gives
the same numbers.
"""
from __future__ import annotations

import argparse
import csv
import multiprocessing as mp
from pathlib import Path

import numpy as np

from hk_bringup.batch import run_batch
from hk_bringup.experiments import add_engine_arguments, engine_changes
from hk_bringup.params import load_experiment
from hk_bringup.sweep import SeedsArgument

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OUT, PUBLISHED = ROOT / "runs" / "alternatives.csv", ROOT / "docs" / "alternatives.csv"
# (The other H1s, alone and in the framework over 10 seeds, are scripts/generality.py's.)
VARIANTS = {"p (paper: Q-learning over b, homeokinetic H1)": "paper.yaml", "H2 = steering rule (s)": "steering.yaml",
            "H2 = learned linear policy (c)": "learned.yaml"}


def run_one(job):
    name, seed, engine = job
    cfg = load_experiment(ROOT / "config" / VARIANTS[name], seed=seed)
    summary = run_batch(cfg.with_changes(sim=engine) if engine else cfg)
    return name, seed, summary["goals_normal"], summary["goals_defect"]


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", action=SeedsArgument, default=[1, 2, 3], help="e.g. 1-10, 1,3,5 or 1 2 3 "
                    "(default 1-3)")
    ap.add_argument("--jobs", type=int, default=mp.cpu_count())
    ap.add_argument("--variants", nargs="+", help="only these (by the letter in brackets or the config's name)")
    ap.add_argument("--out", type=Path, help=f"the table (default {DEFAULT_OUT.relative_to(ROOT)}; rows of "
                    f"variants and seeds not run now are kept)")
    ap.add_argument("--publish", action="store_true",
                    help=f"write the table the docs cite, {PUBLISHED.relative_to(ROOT)}")
    add_engine_arguments(ap)
    args = ap.parse_args(argv)
    if args.publish and args.out:
        ap.error("--publish writes the docs' table: leave --out out")
    args.engine_keys = engine_changes(args)
    if args.engine_keys and args.publish:
        ap.error("--publish writes the docs' table of pybullet's runs: give --engine mujoco its own --out")
    engine_out = ROOT / "runs" / f"alternatives_mujoco_{args.engine_keys.get('contact')}.csv"
    args.out = PUBLISHED if args.publish else args.out or (engine_out if args.engine_keys else DEFAULT_OUT)
    args.variants_named = [n for n in VARIANTS if not args.variants or any(
        n.endswith(f"({v})") or VARIANTS[n] == f"{v}.yaml" for v in args.variants)]
    if not args.variants_named:
        ap.error(f"--variants {' '.join(args.variants)} names none of {', '.join(VARIANTS.values())}")
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    names = args.variants_named
    jobs = [(name, seed, args.engine_keys) for name in names for seed in args.seeds]
    with mp.get_context("spawn").Pool(args.jobs) as pool:
        rows = pool.map(run_one, jobs)
    # The table keeps the rows of variants and seeds not run now.
    kept = []
    if args.out.exists():
        with open(args.out, newline="") as f:
            kept = [(r[0], int(r[1]), int(r[2]), int(r[3])) for r in list(csv.reader(f))[1:]
                    if r[0] in VARIANTS and (r[0], int(r[1])) not in {(n, s) for n, s, *_ in rows}]
    table = sorted(kept + rows, key=lambda r: (list(VARIANTS).index(r[0]), r[1]))
    tmp = args.out.with_suffix(".tmp")
    with open(tmp, "w", newline="") as f:
        csv.writer(f).writerows([("variant", "seed", "goals_normal", "goals_defect"), *table])
    tmp.replace(args.out)
    print("| variant | seeds | goals, normal test | goals, defective test |\n|---|---|---|---|")
    for name in names:
        mine = [r for r in rows if r[0] == name]
        normal, defect = (np.array([r[k] for r in mine]) for k in (2, 3))
        print(f"| {name} | {', '.join(str(r[1]) for r in mine)} | {normal.mean():.1f} ({', '.join(map(str, normal))}) "
              f"| {defect.mean():.1f} ({', '.join(map(str, defect))}) |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
