"""The simulated bodies, by the name the `robot` key gives. Imports no rclpy, and no pybullet until a body is
built in a world.

A body is one module here holding one class that keeps the Body protocol: its motors, its parameters (a frozen
dataclass declared with hk_common.config.param; the simulator's section of a parameters file takes them beside
its own keys), how it is built in a pybullet world, how it moves and what it senses, and how it is drawn (``parts``)
and described to ROS (``urdf``). Adding a body is that module and one line in BODIES; body_class checks the class
against the protocol when it is first asked for.
"""
from __future__ import annotations

import dataclasses
import importlib
from dataclasses import dataclass
from typing import ClassVar, Protocol, runtime_checkable

from hk_common.config import ConfigError


@dataclass(frozen=True)
class Part:
    """A solid that draws a body in its own frame (base_link: on the ground under the body's centre, x forward,
    y left, z up), with the joints at zero: a box of ``size`` (x, y, z extents) or a cylinder of diameter
    ``size[0]`` and height ``size[2]`` whose axis runs along ``axis``; ``role`` "body" or "limb" (its colour)."""
    shape: str                          # "box" or "cylinder"
    centre: tuple[float, float, float]
    size: tuple[float, float, float]
    role: str = "body"
    axis: str = "z"                     # a cylinder's axis: "x", "y" or "z"

    def __post_init__(self):
        if self.shape not in ("box", "cylinder") or self.role not in ("body", "limb") or self.axis not in "xyz":
            raise ValueError(f"a part is a box or cylinder of role body or limb, axis x, y or z; got {self}")


@runtime_checkable
class Body(Protocol):
    """What the simulator (hk_sim.world) and the views need of a body.

    ``actuate(commands)`` takes one command in [-1, 1] per motor (in MOTORS order, the defect already applied) and
    steps the physics through one control step; ``read()`` returns the motors' joint states (pybullet's: position,
    velocity, reaction, motor torque) and ``sense(states)`` one raw sensor value per motor from them (before the
    defect and the noise, which the simulator adds alike for every body). ``degrade(fault)`` makes a defect's
    physical part (hk_sim.defects.Fault: torque, floor, mass), once, as it starts; DEGRADABLE names the parts the
    body models (a defect that needs another is refused). ``id`` is the pybullet body.
    """
    MOTORS: ClassVar[tuple[str, ...]]       # the motor names (the last letter, l or r, is the side for H2)
    Params: ClassVar[type]                  # the body's parameters: a frozen dataclass of param() fields
    RIDE_HEIGHT: ClassVar[float]            # the body's centre above the ground at the start, m
    LENGTH: ClassVar[float]                 # its length along x, m
    TOP: ClassVar[float]                    # the height of its top above the ground, m (where a viewer's arrow goes)
    CONTACT_BREAKING_THRESHOLD: ClassVar[float]     # Bullet's, for the world it is built in, m
    DEGRADABLE: ClassVar[frozenset]         # of "brake", "torque", "floor", "mass" (hk_sim.defects)
    id: int

    def __init__(self, client: int, cfg) -> None:
        """Build the body in world ``client`` from ``cfg`` (SimConfig with the body's Params)."""

    def actuate(self, commands: list[float]) -> None: ...

    def read(self) -> list: ...

    def sense(self, states) -> list[float]: ...

    def degrade(self, fault) -> None: ...

    @classmethod
    def parts(cls) -> list[Part]: ...

    @classmethod
    def urdf(cls, root, cfg) -> None:
        """Add the body's links and joints under ``root`` (hk_sim.urdf has made base_link); ``cfg`` as for
        ``__init__``."""


# name -> the module that holds it (its class is the module's BODY); imported when first asked for.
BODIES = {
    "nimm4": "hk_sim.bodies.nimm4",
    "hexapod": "hk_sim.bodies.hexapod",
    "nimm2": "hk_sim.bodies.nimm2",
}

_loaded: dict[str, type] = {}


def body_class(name: str) -> type[Body]:
    """The body the `robot` key names; ConfigError naming the key if there is none of that name, TypeError if
    its module breaks the protocol."""
    if name not in BODIES:
        raise ConfigError(f"'robot' must be one of {', '.join(BODIES)}, got {name!r}")
    if name not in _loaded:
        _loaded[name] = _checked(name, importlib.import_module(BODIES[name]).BODY)
    return _loaded[name]


def _checked(name: str, cls) -> type:
    missing = [a for a in ("MOTORS", "Params", "RIDE_HEIGHT", "LENGTH", "TOP", "CONTACT_BREAKING_THRESHOLD",
                           "DEGRADABLE", "actuate", "read", "sense", "degrade", "parts", "urdf") if not hasattr(cls, a)]
    if missing:
        raise TypeError(f"body {name!r} ({cls.__qualname__}) lacks {', '.join(missing)} of the Body protocol")
    motors = cls.MOTORS
    if not (isinstance(motors, tuple) and motors and all(isinstance(m, str) and m for m in motors)
            and len(set(motors)) == len(motors)):
        raise TypeError(f"body {name!r}: MOTORS must be a tuple of distinct names, got {motors!r}")
    if not (dataclasses.is_dataclass(cls.Params) and cls.Params.__dataclass_params__.frozen):
        raise TypeError(f"body {name!r}: Params must be a frozen dataclass")
    if not all(isinstance(part, Part) for part in cls.parts()):
        raise TypeError(f"body {name!r}: parts() must return Part instances")
    return cls
