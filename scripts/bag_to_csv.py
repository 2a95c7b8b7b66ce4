#!/usr/bin/env python3
"""Export a run's bag (rosbag2 directory with MCAP storage) to CSV: one file per Float64MultiArray topic, one row
per message, the columns named by the message layout's label (step first).

    python scripts/bag_to_csv.py RUN_DIR/bag [--out DIR]      (default DIR: RUN_DIR/bag_csv)
"""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

from hk_common.cdr import CdrError, decode
from hk_common.ros import TOPICS
from hk_h2.bag import BagError, read_bag


def export(bag_dir: Path, out: Path) -> dict[str, int]:
    """Write the CSV files; return the number of rows per topic. Messages that do not fit their topic's layout
    (foreign or malformed) are counted under 'malformed' and left out."""
    out.mkdir(parents=True, exist_ok=True)
    files, writers, counts = {}, {}, {"malformed": 0}
    try:
        for topic, log_ns, raw in read_bag(bag_dir):
            name = topic.rsplit("/", 1)[-1]
            if name not in TOPICS:
                continue                    # /clock and anything foreign
            try:
                data = decode(raw)
            except CdrError:
                counts["malformed"] += 1
                continue
            if len(data) != len(TOPICS[name]):
                counts["malformed"] += 1
                continue
            if name not in writers:
                files[name] = open(out / f"{name}.csv", "w", newline="")
                writers[name] = csv.writer(files[name])
                writers[name].writerow(["log_time_ns", *TOPICS[name]])
                counts[name] = 0
            writers[name].writerow([log_ns, *(repr(v) for v in data)])
            counts[name] += 1
    finally:
        for f in files.values():
            f.close()
    return counts


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bag", type=Path, help="the bag directory (RUN_DIR/bag)")
    ap.add_argument("--out", type=Path, help="output directory (default: next to the bag, bag_csv/)")
    args = ap.parse_args(argv)
    out = args.out or args.bag.parent / "bag_csv"
    try:
        counts = export(args.bag, out)
    except BagError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    for name, n in counts.items():
        print(f"{name}: {n}")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
