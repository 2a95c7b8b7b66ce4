#!/usr/bin/env python3
"""The Nimm4's contact on each engine against the ODE reference: four manoeuvres held open loop from rest, for
pybullet (ODE's contacts modelled in Python), MuJoCo with ODE's force-dependent slip (contact slip) and MuJoCo's
own friction (contact mujoco) at the project's physics step, and the MuJoCo robot's (its own 0.005 s step).

    .venv/bin/python scripts/contact_table.py              # into runs/contact_table/
    .venv/bin/python scripts/contact_table.py --publish    # ... and docs/engines_contact.csv, docs/engines.md

The manoeuvres: straight at command 1 (speed and wheel rates after 3 s); the steady turn at (0.3, 0.6, 0.3, 0.6)
(the reference's: wheel rates, yaw rate and radius over 15-30 s); a left turn at H1's amplitude (0.30, 0.41);
and a wall hit at 40 degrees (from 2 m before the wall at command 0.6: the heading and speed 4 s after the first
touch, when a body that slides along the wall has turned towards it).
"""
from __future__ import annotations

import argparse
import csv
import io
import math
import sys
import time
from pathlib import Path

import numpy as np

from hk_common.config import build
from hk_common.files import write_atomic
from hk_sim.config import SimConfig
from hk_sim.engines import simulator

ROOT = Path(__file__).resolve().parents[1]
SETTINGS = {"pybullet": {"engine": "pybullet"},
            "mujoco slip": {"engine": "mujoco", "contact": "slip"},
            "mujoco own friction": {"engine": "mujoco", "contact": "mujoco"},
            "mujoco own friction, 0.005 s (the MuJoCo robot's)": {"engine": "mujoco", "contact": "mujoco",
                                                                   "physics_dt": 0.005, "substeps": 20}}
# The authors' body in ODE (LpzRobots' settings), the steady turn: the reference's figures (docs/physics.md).
ODE = {"setting": "ODE (the authors' simulator)", "turn_slow": 0.300, "turn_fast": 0.533, "turn_yaw": 0.674,
       "turn_radius": 1.55}
COLUMNS = ("setting", "straight_speed", "straight_wheels", "turn_slow", "turn_fast", "turn_yaw", "turn_radius",
           "h1_yaw", "h1_radius", "wall_heading_deg", "wall_speed", "seconds")
TABLE_START = "<!-- contact table: scripts/contact_table.py --publish -->"
TABLE_END = "<!-- end of the contact table -->"


def held(values: dict, command, steps: int, **start) -> list:
    """The observations of ``steps`` control steps at ``command`` from rest."""
    with simulator(build(SimConfig, {**values, "noise_strength": 0.0, **start})) as sim:
        sim.reset(0)
        return [sim.step(command) for _ in range(steps)]


def turn(values: dict, slow: float, fast: float) -> tuple[float, float, float, float]:
    """(slow wheels, fast wheels, yaw rate, radius) of a left turn held for 30 s, over its last 15 s."""
    late = held(values, [slow, fast, slow, fast], 300)[150:]
    w = np.mean([o.wheel for o in late], axis=0)
    yaw = float(np.mean([o.velocity[2] for o in late]))
    speed = float(np.mean([math.hypot(*o.velocity[:2]) for o in late]))
    return float((w[0] + w[2]) / 2), float((w[1] + w[3]) / 2), yaw, speed / abs(yaw)


def wall_hit(values: dict) -> tuple[float, float]:
    """Heading (deg, 0 along the wall) and speed 4 s after the first touch of the wall at x = 16, approached at 40
    degrees from 2 m before it."""
    obs = held(values, [0.6] * 4, 200, start_x=14.0 - 0.5, start_yaw=math.radians(40))
    first = next(i for i, o in enumerate(obs) if o.contact)
    o = obs[min(first + 40, len(obs) - 1)]
    return math.degrees(math.remainder(o.pose[2] - math.pi / 2, 2 * math.pi)), float(math.hypot(*o.velocity[:2]))


def measure(name: str, values: dict) -> dict:
    t0 = time.perf_counter()
    straight = held(values, [1.0] * 4, 30)[-1]
    slow, fast, yaw, radius = turn(values, 0.3, 0.6)
    _, _, h1_yaw, h1_radius = turn(values, 0.30, 0.41)
    heading, speed = wall_hit(values)
    return {"setting": name, "straight_speed": math.hypot(*straight.velocity[:2]),
            "straight_wheels": float(np.mean(straight.wheel)), "turn_slow": slow, "turn_fast": fast, "turn_yaw": yaw,
            "turn_radius": radius, "h1_yaw": h1_yaw, "h1_radius": h1_radius, "wall_heading_deg": heading,
            "wall_speed": speed, "seconds": time.perf_counter() - t0}


def as_csv(rows: list[dict]) -> str:
    out = io.StringIO()
    writer = csv.DictWriter(out, COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: (f"{v:.3f}" if isinstance(v, float) else v) for k, v in row.items()})
    return out.getvalue()


def table(rows: list[dict]) -> list[str]:
    """The docs' table of the CSV's rows (its own figures, rounded as the CSV has them)."""
    def cell(row, key, fmt="{}"):
        return fmt.format(row[key]) if row.get(key, "") != "" else "-"
    lines = ["| setting | straight at 1: speed m/s (wheels) | steady turn (0.3, 0.6): wheels slow / fast | yaw rad/s "
             "| radius m | at H1's amplitude (0.30, 0.41): yaw rad/s (radius m) | 4 s after a wall hit at 40 deg: "
             "heading deg, speed m/s |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['setting']} | {cell(r, 'straight_speed')} ({cell(r, 'straight_wheels')}) | "
                     f"{cell(r, 'turn_slow')} / {cell(r, 'turn_fast')} | {cell(r, 'turn_yaw')} | "
                     f"{cell(r, 'turn_radius')} | {cell(r, 'h1_yaw')} ({cell(r, 'h1_radius')}) | "
                     f"{cell(r, 'wall_heading_deg')}, {cell(r, 'wall_speed')} |")
    return lines


def read_rows(path: Path) -> list[dict]:
    with open(path) as f:
        return list(csv.DictReader(f))


def main(argv=None, docs: Path = ROOT / "docs") -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "contact_table", help="where contact.csv goes")
    ap.add_argument("--publish", action="store_true", help="also docs/engines_contact.csv and docs/engines.md's "
                    "table")
    args = ap.parse_args(argv)
    rows = [measure(name, values) for name, values in SETTINGS.items()]
    text = as_csv([*rows, ODE])
    args.out.mkdir(parents=True, exist_ok=True)
    write_atomic(args.out / "contact.csv", text)
    print("\n".join(table(read_rows(args.out / "contact.csv"))))
    print(f"wrote {args.out / 'contact.csv'}")
    if args.publish:
        write_atomic(docs / "engines_contact.csv", text)
        page = docs / "engines.md"
        head, _, rest = page.read_text().partition(TABLE_START)
        _, _, tail = rest.partition(TABLE_END)
        write_atomic(page, "\n".join([head + TABLE_START, *table(read_rows(docs / "engines_contact.csv")),
                                      TABLE_END]) + tail)
        print(f"wrote {docs / 'engines_contact.csv'} and the table in {page}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
