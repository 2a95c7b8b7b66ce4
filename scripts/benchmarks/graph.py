"""The batch runner, the composed graph and the multi-process graph, each beside its floor."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from .common import ROOT, bench, spread, timed


@bench
def graph(args) -> dict:
    """Control steps per second of the batch runner, the composed graph and the multi-process graph (lock-step,
    recording every topic), each beside its floor (the same message pattern with trivial nodes around the batch
    runner's work: floor_graph.py; composed, the floor hands messages over in-process as the container does), the
    composed floor without its recorder, the batch runner's work of a step inside the composed floor, and the
    memory of the whole graph. ``--graph-rounds`` rounds, each measuring everything once in turn; ratios are taken
    within a round; median [min, max] over the rounds."""
    import tempfile

    from hk_bringup.batch import Run
    from hk_bringup.params import load_experiment
    cfg = load_experiment(ROOT / "config" / "paper.yaml")
    steps = args.graph_steps
    rounds: dict[str, list[float]] = {}

    def note(key: str, value: float) -> None:
        rounds.setdefault(key, []).append(value)

    def batch():
        run = Run(cfg)
        for _ in range(steps):
            run.step()
        run.close()

    def floor(*extra: str) -> dict:
        return json.loads(subprocess.run([sys.executable, str(ROOT / "scripts" / "floor_graph.py"), "--steps",
                                          str(steps), *extra], check=True, capture_output=True, text=True).stdout)
    for _ in range(args.graph_rounds):
        batch_rate = steps / timed(batch, 1)
        note("batch_steps_per_s", batch_rate)
        note("batch_us_per_step", 1e6 / batch_rate)
        for name, extra in (("composed", ["--composed"]), ("processes", [])):
            with tempfile.TemporaryDirectory() as tmp:
                subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--quiet", "--steps",
                                str(steps), "--run-dir", tmp, *extra], check=True)
                summary = json.loads((Path(tmp) / "summary.json").read_text())
            base = floor(*extra)
            note(f"{name}_steps_per_s", summary["steps_per_s"])
            note(f"{name}_vs_batch", summary["steps_per_s"] / batch_rate)
            note(f"{name}_floor_steps_per_s", base["steps_per_s"])
            note(f"{name}_floor_vs_batch", base["steps_per_s"] / batch_rate)
            note(f"{name}_vs_floor", summary["steps_per_s"] / base["steps_per_s"])
            note(f"{name}_rss_mb_nodes", summary["rss_mb"].get("nodes", 0.0))
            note(f"{name}_rss_mb_supervisor", summary["rss_mb"].get("supervisor", 0.0))
            if name == "composed":
                # What the composed floor's gap to the batch runner is made of: the recorder, and the batch
                # runner's own work running slower between the messages than in a process of its own.
                bare = floor("--composed", "--no-recorder")
                note("composed_floor_no_recorder_vs_batch", bare["steps_per_s"] / batch_rate)
                note("composed_floor_work_us_per_step", base["work_us_per_step"])
    out = {"steps": steps, "rounds": args.graph_rounds}
    out.update({key: spread(values) for key, values in rounds.items()})
    out["target"] = "composed >= 0.80 of batch; processes >= 0.95 of the floor"
    return out
