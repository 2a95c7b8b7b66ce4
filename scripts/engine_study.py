#!/usr/bin/env python3
"""The paper's experiment on each engine side by side: goals per paradigm and test, and how p steers (how often
each of H2's actions is in force in the normal test and the yaw it gives), for the Nimm4 on pybullet and on MuJoCo
with each contact setting (scripts/reproduce.py --engine mujoco --contact CONTACT --publish), beside the MuJoCo
robot through the robot bridge (scripts/robots.py, docs/robots.md).

    .venv/bin/python scripts/engine_study.py              # the table, printed; behaviour into runs/engine_study/
    .venv/bin/python scripts/engine_study.py --publish    # ... and docs/engines_behaviour.csv, docs/engines.md

It reads the kept results (docs/results*.csv, docs/robots_*.csv, docs/generality_behaviour.csv for the Nimm4 on
pybullet) and measures the MuJoCo runs' behaviour from their trajectories under --runs (default
runs/reproduce_mujoco_CONTACT, where reproduce.py leaves them).
"""
from __future__ import annotations

import argparse
import csv
import io
import sys
from pathlib import Path

import numpy as np

from hk_bringup.behaviour import ACTIONS, action_effects
from hk_bringup.experiments import mean_sd
from hk_bringup.graph import load_run_config
from hk_bringup.results import read_trace
from hk_common.files import write_atomic
from hk_common.schedule import Schedule

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
CONTACTS = ("slip", "mujoco")
# setting -> (its goals, its behaviour rows: file and the rows of p that are its own)
SETTINGS = {"pybullet (hk_sim)": ("results.csv", ("generality_behaviour.csv",
                                                 {"form": "homeokinetic", "paradigm": "p"})),
            "MuJoCo, contact slip": ("results_mujoco_slip.csv", ("engines_behaviour.csv", {"setting": "slip"})),
            "MuJoCo, contact mujoco": ("results_mujoco_mujoco.csv", ("engines_behaviour.csv", {"setting": "mujoco"})),
            "the MuJoCo robot through the bridge": ("robots_results.csv", ("robots_behaviour.csv", {}))}
BEHAVIOUR = ("setting", "seed", *(f"{k}_{a}" for a in ACTIONS for k in ("share", "command_ratio", "left_right",
                                                                         "yaw")))
TABLE_START = "<!-- engines table: scripts/engine_study.py --publish -->"
TABLE_END = "<!-- end of the engines table -->"


def behaviour(runs: Path, contact: str) -> list[dict]:
    """What p's actions did in each of the reproduction's p runs, in their normal test."""
    rows = []
    for run in sorted(runs.glob("p_s*"), key=lambda p: int(p.name[3:])):
        cfg = load_run_config(run / "config.yaml")
        a, b = Schedule(cfg.task, cfg.sim.control_dt).windows["normal"]
        rows.append({"setting": contact, "seed": int(run.name[3:]),
                     **action_effects(read_trace(run / "trajectory.csv")[a:b], cfg)})
    return rows


def as_csv(rows: list[dict]) -> str:
    out = io.StringIO()
    writer = csv.DictWriter(out, BEHAVIOUR, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return out.getvalue()


def read(path: Path, where: dict | None = None) -> list[dict]:
    with open(path) as f:
        return [r for r in csv.DictReader(f) if all(r.get(k) == v for k, v in (where or {}).items())]


def column(rows: list[dict], key: str, paradigm: str | None = None) -> np.ndarray:
    return np.array([float(r[key]) for r in rows if paradigm is None or r["paradigm"] == paradigm
                     if r[key] not in ("", "nan")], dtype=float)


def table(docs: Path, measured: Path | None = None) -> list[str]:
    """A row per setting: goals of h, p and m in each test (mean +- sd), p's share of going straight and its
    turning actions' yaw (means over the seeds that took them); the MuJoCo runs' behaviour from ``measured``'s
    engines_behaviour.csv (default docs')."""
    lines = ["| setting | h: normal / defective | p: normal / defective | m: normal / defective | p goes straight "
             "| p's yaw turning left / right, rad/s |", "|---|---|---|---|---|---|"]
    for name, (results, (behaviour_file, where)) in SETTINGS.items():
        goals = read(docs / results)
        moves = read((measured or docs) / behaviour_file if behaviour_file == "engines_behaviour.csv" else
                     docs / behaviour_file, where)
        cells = [" / ".join(mean_sd(column(goals, f"goals_{case}", p)) for case in ("normal", "defect"))
                 for p in ("h", "p", "m")]
        straight = column(moves, "share_straight").mean()
        yaws = " / ".join(f"{column(moves, f'yaw_{a}').mean():.2f}" for a in ("left", "right"))
        lines.append(f"| {name} | {' | '.join(cells)} | {straight:.0%} | {yaws} |")
    return lines


def main(argv=None, docs: Path = DOCS) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=Path, default=ROOT / "runs", help="where reproduce_mujoco_CONTACT/ lie")
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "engine_study")
    ap.add_argument("--publish", action="store_true", help="also docs/engines_behaviour.csv and the table of "
                    "docs/engines.md")
    args = ap.parse_args(argv)
    missing = [c for c in CONTACTS if not (args.runs / f"reproduce_mujoco_{c}" / "runs").is_dir()]
    if missing:
        ap.error(f"no runs of contact {', '.join(missing)} under {args.runs}: run scripts/reproduce.py --engine "
                 f"mujoco --contact CONTACT first")
    text = as_csv([row for c in CONTACTS for row in behaviour(args.runs / f"reproduce_mujoco_{c}" / "runs", c)])
    write_atomic(args.out / "engines_behaviour.csv", text)
    if args.publish:
        write_atomic(docs / "engines_behaviour.csv", text)
        page = docs / "engines.md"
        head, _, rest = page.read_text().partition(TABLE_START)
        write_atomic(page, "\n".join([head + TABLE_START, *table(docs), TABLE_END]) + rest.partition(TABLE_END)[2])
        print(f"wrote {docs / 'engines_behaviour.csv'} and the table in {page}")
    print("\n".join(table(docs, args.out)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
