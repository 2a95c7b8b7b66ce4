"""The hexapod against the Nimm4."""
from __future__ import annotations

import statistics

import numpy as np

from hk_sim.world import Simulator

from .common import ROOT, bench, timed


@bench
def hexapod(args) -> dict:
    """The hexapod (config/hexapod.yaml: 12 servos, the CPG) against the Nimm4 (config/paper.yaml), interleaved:
    the simulator's control step alone, the batch runner's whole step (simulator, H1, pre/post, H2, referee), and
    one full run of the paper's schedule each (19600 steps)."""
    from hk_bringup.batch import Run, run_batch
    from hk_bringup.params import load_experiment
    cfgs = {"nimm4": load_experiment(ROOT / "config" / "paper.yaml"),
            "hexapod": load_experiment(ROOT / "config" / "hexapod.yaml")}
    rng = np.random.default_rng(0)
    cmds = {name: rng.uniform(-1, 1, (args.steps, len(cfg.motors))).tolist() for name, cfg in cfgs.items()}
    sims = {name: Simulator(cfg.sim) for name, cfg in cfgs.items()}

    def sim_steps(name):
        sims[name].reset(0)
        for c in cmds[name]:
            sims[name].step(c)

    def run_steps(name):
        run = Run(cfgs[name])
        for _ in range(args.steps):
            run.step()
        run.close()
    times = {(kind, name): [] for kind in ("sim", "run") for name in cfgs}
    for _ in range(args.repeats):
        for name in cfgs:
            times["sim", name].append(timed(lambda: sim_steps(name), 1))
            times["run", name].append(timed(lambda: run_steps(name), 1))
    for sim in sims.values():
        sim.close()
    us = {key: 1e6 * statistics.median(t) / args.steps for key, t in times.items()}
    full = {name: run_batch(cfg)["wall_s"] for name, cfg in cfgs.items()}
    return {"nimm4_sim_step_us": us["sim", "nimm4"], "hexapod_sim_step_us": us["sim", "hexapod"],
            "nimm4_run_step_us": us["run", "nimm4"], "hexapod_run_step_us": us["run", "hexapod"],
            "run_step_ratio": us["run", "hexapod"] / us["run", "nimm4"],
            "nimm4_full_run_s": full["nimm4"], "hexapod_full_run_s": full["hexapod"],
            "full_run_ratio": full["hexapod"] / full["nimm4"],
            "target": "a full hexapod run within 3x the Nimm4's wall time"}
