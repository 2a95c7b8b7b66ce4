"""The contact model against its sources before the rewrite (--before), each measurement in a process of
its own."""
from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from hk_sim.world import Simulator

from .common import ROOT, bench, commands, sources_at

CONTACT_BEFORE = "bed6752"      # the simulator before the contact model was rewritten (bench.py --before)


def contact_child(kind: str, steps: int) -> dict:
    """One measurement of the contact benchmark, in a process of its own (the packages its PYTHONPATH gives)."""
    import hashlib

    from hk_bringup.batch import Run, run_batch
    from hk_bringup.params import load_experiment
    cfg = load_experiment(ROOT / "config" / "paper.yaml")
    if kind == "core":
        sim = Simulator(cfg.sim)
        sim.reset(0)
        t0 = time.perf_counter()
        for c in commands(steps):
            sim.step(c)
        return {"s": time.perf_counter() - t0}
    if kind == "batch":
        run = Run(cfg)
        t0 = time.perf_counter()
        rows = [run.step() for _ in range(steps)]
        elapsed = time.perf_counter() - t0
        return {"s": elapsed, "sha256": hashlib.sha256(np.array(rows).tobytes()).hexdigest()}
    return {"s": run_batch(cfg)["wall_s"]}


@bench
def contact(args) -> dict:
    """The simulator as it is against the simulator at ``--before`` (unpacked from git), interleaved, each
    measurement in a fresh process: the simulator core, the batch runner's whole step (config/paper.yaml, from its
    start), and one full run of the paper's schedule (19600 steps); and whether the two give the same trajectory."""
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        before = sources_at(args.before, Path(tmp))
        if not before:
            return {"skipped": f"git cannot give the sources at {args.before}"}
        trees = {"before": {**os.environ, "PYTHONPATH": before}, "now": dict(os.environ)}

        def measure(tree: str, kind: str) -> dict:
            out = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench.py"), "--contact-child", kind,
                                  str(args.steps)], env=trees[tree], capture_output=True, text=True, check=True).stdout
            return json.loads(out.splitlines()[-1])
        times = {(kind, tree): [] for kind in ("core", "batch", "full") for tree in trees}
        sha = {}
        for r in range(args.repeats):
            for kind in ("core", "batch") + (("full",) if r < max(1, args.repeats // 2) else ()):
                for tree in trees:
                    got = measure(tree, kind)
                    times[kind, tree].append(got["s"])
                    sha[tree] = got.get("sha256", sha.get(tree))
    med = {key: statistics.median(t) for key, t in times.items()}
    us = {key: 1e6 * med[key] / args.steps for key in med if key[0] != "full"}
    return {"before": args.before, "core_step_us_before": us["core", "before"], "core_step_us_now": us["core", "now"],
            "core_speedup": med["core", "before"] / med["core", "now"],
            "batch_step_us_before": us["batch", "before"], "batch_step_us_now": us["batch", "now"],
            "batch_speedup": med["batch", "before"] / med["batch", "now"],
            "full_run_s_before": med["full", "before"], "full_run_s_now": med["full", "now"],
            "full_run_speedup": med["full", "before"] / med["full", "now"],
            "same_trajectory": sha["before"] == sha["now"],
            "target": "batch runner >= 1.8x its speed before the change"}
