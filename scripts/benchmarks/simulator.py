"""The simulator core against its floors, and one H1 step with its pre-/post-processing beside it."""
from __future__ import annotations

import statistics
import sys

import numpy as np

from hk_common.config import build
from hk_h1.homeokinetic import Homeokinetic, HomeokineticConfig
from hk_prepost.framework import Framework, PrePost
from hk_sim.bullet import p
from hk_sim.config import SimConfig
from hk_sim.world import Simulator

from .common import RESULTS, bench, commands, timed


class _BulletLog:
    """pybullet as the simulator's modules see it, logging every call made through it (constants pass through)."""

    def __init__(self):
        self.calls: list = []

    def __getattr__(self, name):
        attr = getattr(p, name)
        if not callable(attr):
            return attr

        def logged(*args, **kwargs):
            self.calls.append((attr, args, kwargs))
            return attr(*args, **kwargs)
        return logged


SIM_MODULES = ("hk_sim.world", "hk_sim.bullet")      # the bodies call bullet.p


def bullet_calls(sim: Simulator, cmds) -> list:
    """The pybullet calls, in order, that ``sim`` makes to step ``cmds`` from a reset (reset and arena excluded)."""
    log = _BulletLog()
    sim.reset(0)
    modules = [sys.modules[name] for name in SIM_MODULES]
    for module in modules:
        module.p = log
    try:
        for c in cmds:
            sim.step(c)
    finally:
        for module in modules:
            module.p = p
    return log.calls


@bench
def simulator(args) -> dict:
    """Control steps per second of the simulator core, beside its floors in the same world: the core's own
    sequence of pybullet calls replayed with no arithmetic between them (what the model cannot do without), the
    same replay with only the physics steps and the forces (Bullet stepping the world the model drives), and
    Bullet alone (the same world stepped with no contact model: the robot's wheels spin in place)."""
    cfg = SimConfig()
    cmds = commands(args.steps)
    sim = Simulator(cfg)
    calls = bullet_calls(sim, cmds)
    driving = [call for call in calls if call[0] in (p.stepSimulation, p.applyExternalForce,
                                                     p.setJointMotorControlArray)]

    def core():
        sim.reset(0)
        for c in cmds:
            sim.step(c)

    def replay(log):
        def run():
            sim.reset(0)
            for fn, a, kw in log:
                fn(*a, **kw)
        return run

    def bullet():
        sim.reset(0)
        for c in cmds:
            sim.body.contacts.set_targets([v * cfg.wheel_speed for v in c])
            for _ in range(cfg.substeps):
                p.stepSimulation(physicsClientId=sim.client)

    core()
    end_of_core = p.getBasePositionAndOrientation(sim.robot, physicsClientId=sim.client)
    replay(calls)()
    faithful = p.getBasePositionAndOrientation(sim.robot, physicsClientId=sim.client) == end_of_core
    variants = {"core": core, "floor": replay(calls), "driven": replay(driving), "bullet": bullet}
    times = {name: [] for name in variants}
    for _ in range(args.repeats):       # interleaved, so drifts of the machine hit all alike
        for name, fn in variants.items():
            times[name].append(timed(fn, 1))
    sim.close()
    rate = {name: args.steps / statistics.median(t) for name, t in times.items()}
    per_step = len(calls) / args.steps
    return {"core_steps_per_s": rate["core"], "floor_steps_per_s": rate["floor"],
            "driven_stepping_steps_per_s": rate["driven"], "bullet_alone_steps_per_s": rate["bullet"],
            "core_vs_floor": rate["core"] / rate["floor"], "core_vs_bullet_alone": rate["core"] / rate["bullet"],
            "floor_vs_bullet_alone": rate["floor"] / rate["bullet"],
            "driven_vs_bullet_alone": rate["driven"] / rate["bullet"],
            "bullet_calls_per_step": per_step, "replay_bit_identical": faithful,
            "control_step_us": 1e6 / rate["core"],
            "target": "core >= 0.9 of its floor and >= 0.6 of Bullet alone"}


@bench
def controller(args) -> dict:
    """One H1 step plus pre/post-processing, beside the simulator's control step."""
    rng = np.random.default_rng(0)
    xs = rng.uniform(-1, 1, (args.steps, 4))
    out = {}
    for name, changes in [("h1_exact", {}), ("h1_finite_difference", {"gradient": "finite_difference"})]:
        fw = Framework(Homeokinetic(4, 4, np.random.default_rng(0), build(HomeokineticConfig, {"buffersize": 1,
                                                                                               **changes})),
                       PrePost(4))

        def loop():
            for x in xs:
                fw.prepost.request((1.0, 0.5, 1.0, 0.5))
                fw.step(x)
        out[f"{name}_step_us"] = 1e6 * timed(loop, args.repeats) / args.steps
    sim_us = 1e6 / simulator(args)["core_steps_per_s"] if "simulator" not in RESULTS else \
        RESULTS["simulator"]["control_step_us"]
    out["sim_control_step_us"] = sim_us
    out["h1_share_of_control_step"] = out["h1_exact_step_us"] / sim_us
    out["target"] = "H1 + pre/post under 10 % of the control step"
    return out
