"""The physics engines a run can simulate its body in, by the name the `engine` key gives. Imports no rclpy, and
neither engine until a simulator is made.

- pybullet (the default, the paper's runs): Bullet's rigid bodies with ODE's contacts as LpzRobots sets them,
  modelled in Python (hk_sim.bodies.wheels); every body.
- mujoco: the wheeled bodies in MuJoCo, their model from hk_mujoco.model (the MuJoCo robot's own source), with
  ODE's force-dependent slip made with MuJoCo's means or MuJoCo's own friction (the `contact` key).

Both give the simulator's API (reset(seed), step(commands) -> hk_sim.world.Observation) and are deterministic: the
same seed and commands give the same observations, bit for bit, in the batch runner and the graph's node.
"""
from __future__ import annotations

import importlib

from hk_common.config import ConfigError
from hk_mujoco.model import CONTACTS  # noqa: F401  (the MuJoCo engine's contact settings, for the config's key)

ENGINES = {"pybullet": "hk_sim.world:Simulator", "mujoco": "hk_sim.mujoco_world:MujocoSimulator"}
# The simulator's keys that not every engine reads: key -> the (engine, MuJoCo contact) that read it (pybullet has
# one contact model: None). Every other key is read by both.
_SLIP, _OWN, _BULLET = ("mujoco", "slip"), ("mujoco", "mujoco"), ("pybullet", None)
READ_BY = {"contact": {_SLIP, _OWN}, "mujoco_slip_damping": {_SLIP}, "mujoco_wheel_friction": {_OWN},
           "mujoco_floor_friction": {_SLIP, _OWN}, "surface_slip": {_BULLET}, "wheel_slip": {_BULLET},
           "surface_roughness": {_BULLET, _SLIP}, "wheel_roughness": {_BULLET, _SLIP}}


def _setting(cfg) -> tuple[str, str | None]:
    return cfg.engine, cfg.contact if cfg.engine == "mujoco" else None


def reads(key: str, cfg) -> bool:
    """Whether the engine (and contact) of ``cfg`` reads simulator key ``key``."""
    return key not in READ_BY or _setting(cfg) in READ_BY[key]


def check_keys(given, cfg) -> None:
    """ConfigError naming the first of the ``given`` keys that the engine of ``cfg`` (a SimConfig) does not read."""
    for key in sorted(k for k in given if not reads(k, cfg)):
        users = " and ".join(f"engine {e}" + (f" with contact {c}" if c else "") for e, c in sorted(
            READ_BY[key], key=str))
        engine, contact = _setting(cfg)
        raise ConfigError(f"'{key}' is read by {users} only, and this run's engine is {engine}"
                          + (f" with contact {contact}" if contact else "") + ": leave it out (docs/engines.md)")


def simulator(cfg, goals=(), gui: bool = False):
    """A simulator of ``cfg`` (SimConfig) in the engine it names, with goal markers at ``goals``."""
    module, _, name = ENGINES[cfg.engine].partition(":")
    return getattr(importlib.import_module(module), name)(cfg, goals, gui=gui)


def engine_version(engine: str) -> str:
    """The engine's package and version, as a run's manifest names it."""
    if engine == "mujoco":
        import mujoco
        return f"mujoco {mujoco.__version__}"
    from importlib.metadata import version
    return f"pybullet {version('pybullet')}"
