#!/usr/bin/env python3
"""The project's benchmark: measures side by side in one run and prints a table; writes JSON too.

    .venv/bin/python scripts/bench.py [--steps N] [--repeats R] [--json FILE] [--only NAME ...] [--publish]

Each figure is the median of R repeats, every repeat measured in the same process one after another, so ratios
compare like with like on a shared, noisy machine. It is not a test: it asserts nothing and prints targets beside
the figures. Each benchmark is a module of scripts/benchmarks/; what it measured goes into --results (default
runs/bench/) as NAME.json with when, on what commit and at what load it was measured, and all of this run's
figures into --json. With --publish they go into docs/bench/, which the repository keeps, and the performance
tables of the README and of docs/performance.md are made anew from there (benchmarks/tables.py).
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

from benchmarks import BENCHES, RESULTS, engines
from benchmarks.common import ROOT
from benchmarks.contact import CONTACT_BEFORE, contact_child
from benchmarks.tables import between, tables_in

from hk_common.files import write_atomic

KEPT = ROOT / "docs" / "bench"
UNKEPT = ROOT / "runs" / "bench"


def provenance() -> dict:
    """When, where and on what the figures were measured."""
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    # (whether the code that ran differs from the commit: the pages that bench.py itself writes do not count)
    code = [".", ":!docs", ":!README.md", ":!CHANGELOG.md"]
    dirty = bool(subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no", "--", *code],
                                capture_output=True, text=True).stdout.strip())
    return {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "commit": commit + ("+changes" if dirty else ""), "python": sys.version.split()[0],
            "platform": platform.platform(), "cpus": os.cpu_count(), "load_before": os.getloadavg()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=2000, help="control steps per measurement (default 2000)")
    ap.add_argument("--repeats", type=int, default=5, help="repeats per figure, the median is kept (default 5)")
    ap.add_argument("--json", type=Path, default=Path("runs/bench.json"), help="where to write all the figures")
    ap.add_argument("--results", type=Path, help="where each benchmark's figures go as NAME.json (default "
                    "runs/bench/; with --publish docs/bench/)")
    ap.add_argument("--publish", action="store_true", help="keep the figures in the repository: into docs/bench/, "
                    "and the README's and docs/performance.md's performance tables made anew from there")
    ap.add_argument("--graph-steps", type=int, default=3000, help="control steps of the graph benchmark")
    ap.add_argument("--graph-rounds", type=int, default=3, help="rounds of the graph benchmark (default 3)")
    ap.add_argument("--before", default=CONTACT_BEFORE, help="git revision of the simulator the contact benchmark "
                    f"compares with (default {CONTACT_BEFORE}, the last before the contact model's rewrite)")
    ap.add_argument("--only", nargs="*", choices=sorted(BENCHES), help="run only these benchmarks")
    ap.add_argument("--contact-child", nargs=2, metavar=("KIND", "STEPS"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.publish and args.results is not None and args.results.resolve() != KEPT.resolve():
        ap.error("--publish keeps the figures in docs/bench/: leave --results out")
    args.results = KEPT if args.publish else args.results or UNKEPT
    if args.contact_child:
        print(json.dumps(contact_child(args.contact_child[0], int(args.contact_child[1]))))
        return 0
    results = RESULTS
    args.results.mkdir(parents=True, exist_ok=True)
    for name, fn in BENCHES.items():
        if args.only and name not in args.only:
            continue
        measured = provenance()
        results[name] = fn(args)
        measured["load_after"] = os.getloadavg()
        print(f"\n[{name}] {fn.__doc__.strip()}")
        for key, value in results[name].items():
            shown = f"{value:,.3f}" if isinstance(value, float) else str(value)
            print(f"  {key:<36} {shown}")
        write_atomic(args.results / f"{name}.json", json.dumps({"measured": measured, "options": {
            k: v for k, v in vars(args).items() if k in ("steps", "repeats", "graph_steps", "graph_rounds", "before")},
            "figures": results[name]}, indent=2))
    args.json.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(args.json, json.dumps(results, indent=2))
    ran = [name for name in BENCHES if not args.only or name in args.only]
    print(f"\nwrote {args.json} and, in {args.results}, {', '.join(f'{name}.json' for name in ran)}")
    if args.results.resolve() == KEPT.resolve():           # the repository's kept figures: its pages follow them
        for page, readme in ((ROOT / "README.md", True), (ROOT / "docs" / "performance.md", False)):
            write_atomic(page, tables_in(page.read_text(), KEPT, readme))
        print("wrote the performance tables of README.md and docs/performance.md from docs/bench/")
        if "engines" in ran:
            figures = json.loads((KEPT / "engines.json").read_text())["figures"]
            write_atomic(engines.PAGE, between(engines.PAGE.read_text(), engines.SPEED_START, engines.SPEED_END,
                                               engines.speed_text(figures).rstrip("\n").split("\n")))
            print("wrote the speed paragraph of docs/engines.md from docs/bench/engines.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
