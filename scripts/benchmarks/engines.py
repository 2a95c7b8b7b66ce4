"""The MuJoCo engine beside pybullet and beside its own floor, and the graph on it beside its batch runner."""
from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

import mujoco

from .common import ROOT, bench, commands, spread, timed

CONFIGS = {"pybullet": ROOT / "config" / "paper.yaml", "mujoco": ROOT / "config" / "mujoco_engine.yaml"}
PAGE = ROOT / "docs" / "engines.md"
SPEED_START = "<!-- engines speed: scripts/bench.py --only engines --publish -->"
SPEED_END = "<!-- end of the engines speed -->"
TARGETS = {"mujoco_vs_pybullet_batch": 3.0, "mujoco_core_vs_floor": 0.8}


def _rounds(figures: dict, key: str) -> tuple[float, float]:
    """The lowest and highest round of a figure ("median [min, max]" in its _spread; the median alone if none)."""
    spread = figures.get(f"{key}_spread")
    if not spread:
        return figures[key], figures[key]
    low, high = spread.partition("[")[2].rstrip("]").split(",")
    return float(low.replace(",", "")), float(high.replace(",", ""))


def _verdict(figures: dict, key: str) -> str:
    low, high = _rounds(figures, key)
    median, target = figures[key], TARGETS[key]
    met = "met in every round" if low >= target else "met by the median, not in every round" \
        if median >= target else "not met"
    return f"{median:.2f} (rounds {low:.2f} to {high:.2f}; target {target:g}: {met})"


def speed_text(figures: dict) -> str:
    """docs/engines.md's paragraph on the engines' speed, from a kept engines.json's figures: each target judged
    from them, and what bounds the ratio to pybullet."""
    rest, floor = figures["batch_besides_the_simulator_us_per_step"], figures["mujoco_floor_us_per_step"]
    core = figures["mujoco_core_us_per_step"]
    return textwrap.fill(" ".join([
        f"The batch runner on MuJoCo makes {_verdict(figures, 'mujoco_vs_pybullet_batch')} times pybullet's control",
        f"steps a second, its simulator core {_verdict(figures, 'mujoco_core_vs_floor')} of MuJoCo alone, and a full",
        f"run of the paper's schedule takes {figures['mujoco_full_run_s']:.1f} s, so 30 of them on 2 cores "
        f"{figures['mujoco_30_runs_on_2_cores_s'] / 60:.1f} minutes (target 10).",
        f"What bounds the first ratio: of the batch runner's step on MuJoCo, {rest:.0f} us are its work besides the",
        "simulator (H1, H2, the framework, the referee, the trace row), the same on either engine, and MuJoCo alone",
        f"takes {floor:.0f} us, so a core that cost no more than MuJoCo alone would make "
        f"{figures['best_ratio_with_the_core_at_its_floor']:.2f} times pybullet's rate;",
        f"the core's own {core - floor:.0f} us a step (commands, sensors, noise, the observation) is what is left to "
        "take. The ratio varies from round to round mostly with pybullet's own speed.",
        f"The graph on MuJoCo makes {figures['mujoco_composed_vs_batch']:.2f} of its batch runner's steps composed "
        f"and {figures['mujoco_processes_vs_batch']:.2f} with one process per node:",
        "a graph step costs what it costs on pybullet, beside a faster batch runner."]), 115) + "\n"


@bench
def engines(args) -> dict:
    """Control steps per second, in rounds, each measuring everything once in turn (ratios within a round): the
    batch runner on pybullet and on MuJoCo (contact slip); the MuJoCo simulator core (its own step: commands,
    defect, sensors, noise, the observation) beside its floor, MuJoCo stepping the same model with no project code
    (the same commands set as rates, ``substeps`` mj_steps a control step), and the batch runner's work besides
    the simulator, with the ratio to pybullet it leaves at best (a core that cost no more than its floor); the
    graph on MuJoCo, composed and one process per node, beside the batch runner on MuJoCo; and a full run of the
    paper's schedule on MuJoCo."""
    from hk_bringup.batch import Run
    from hk_bringup.params import load_experiment
    cfgs = {name: load_experiment(path) for name, path in CONFIGS.items()}
    steps, cmds = args.graph_steps, commands(args.graph_steps)
    rounds: dict[str, list[float]] = {}

    def note(key: str, value: float) -> None:
        rounds.setdefault(key, []).append(value)

    def batch(cfg):
        def run():
            r = Run(cfg)
            for _ in range(steps):
                r.step()
            r.close()
        return run
    sim_cfg = cfgs["mujoco"].sim
    from hk_sim.engines import simulator
    sim = simulator(sim_cfg)
    model, data, substeps, speed = sim.robot.model, sim.robot.data, sim_cfg.substeps, sim_cfg.wheel_speed

    def core():
        sim.reset(0)
        for c in cmds:
            sim.step(c)

    def floor():
        mujoco.mj_resetData(model, data)
        for c in cmds:
            data.ctrl[:] = [v * speed for v in c]
            mujoco.mj_step(model, data, nstep=substeps)
    for _ in range(args.graph_rounds):
        rates = {name: steps / timed(batch(cfg), 1) for name, cfg in cfgs.items()}
        note("pybullet_batch_steps_per_s", rates["pybullet"])
        note("mujoco_batch_steps_per_s", rates["mujoco"])
        note("mujoco_vs_pybullet_batch", rates["mujoco"] / rates["pybullet"])
        core_rate, floor_rate = steps / timed(core, 1), steps / timed(floor, 1)
        note("mujoco_core_steps_per_s", core_rate)
        note("mujoco_floor_steps_per_s", floor_rate)
        note("mujoco_core_vs_floor", core_rate / floor_rate)
        # What bounds the ratio to pybullet: the batch runner's work besides the simulator (H1, H2, the framework,
        # the referee, the trace row), which is the same on both engines, beside MuJoCo alone.
        rest_us = 1e6 / rates["mujoco"] - 1e6 / core_rate
        note("mujoco_core_us_per_step", 1e6 / core_rate)
        note("mujoco_floor_us_per_step", 1e6 / floor_rate)
        note("batch_besides_the_simulator_us_per_step", rest_us)
        note("best_ratio_with_the_core_at_its_floor", (1e6 / rates["pybullet"]) / (1e6 / floor_rate + rest_us))
        for mode, extra in (("composed", ["--composed"]), ("processes", [])):
            with tempfile.TemporaryDirectory() as tmp:
                subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--config",
                                str(CONFIGS["mujoco"]), "--quiet", "--no-figure", "--steps", str(steps), "--run-dir",
                                tmp, *extra], check=True, capture_output=True)
                summary = json.loads((Path(tmp) / "summary.json").read_text())
            note(f"mujoco_{mode}_steps_per_s", summary["steps_per_s"])
            note(f"mujoco_{mode}_vs_batch", summary["steps_per_s"] / rates["mujoco"])
    full = cfgs["mujoco"]
    full_s = timed(lambda: _full_run(Run, full), 1)
    out = {key: float(sorted(values)[len(values) // 2]) for key, values in rounds.items()}
    out.update({f"{key}_spread": spread(values) for key, values in rounds.items() if len(values) > 1})
    out["mujoco_full_run_s"] = full_s
    out["mujoco_30_runs_on_2_cores_s"] = 15 * full_s        # two runs at a time: each core one run after another
    out["target"] = ("MuJoCo's batch runner >= 3x pybullet's (contact slip); its core >= 0.8 of MuJoCo alone; "
                     "a 30-run study within 10 minutes on 2 cores")
    return out


def _full_run(run_class, cfg) -> None:
    run = run_class(cfg)
    for _ in range(cfg.steps):
        run.step()
    run.close()
