"""Faults the MuJoCo robot can be given, as a test rig gives them to a real robot: its parameters `defect`,
`defect_motor` (an index into its joints, front left, front right, rear left, rear right), `defect_strength` and
`defect_time` (s of its clock; negative: never). The names and strengths are those a graph's simulator uses for the
same faults (a test holds the two lists equal); here each acts in MuJoCo's terms: on a wheel's command or reading,
on its actuator's force limit, on the contacts' friction, on the chassis' mass, or on the encoders' noise.
"""
from __future__ import annotations

from dataclasses import dataclass

from .model import WHEELS

# name: its strength by default (None: it has none), and the open interval a strength must lie in
STRENGTHS = {"invert": (None, None), "invert_side": (None, None), "stuck_wheel": (None, None),
             "weak_motor": (0.5, (0.0, 1.0)), "encoder_scaled": (0.5, (0.0, 1.0)), "encoder_stuck": (None, None),
             "floor_friction": (0.5, (0.0, 1.0)), "heavy_chassis": (3.0, (1.0, 100.0)),
             "sensor_noise": (5.0, (1.0, 1000.0))}
BRAKE_GAIN = 20.0       # a seized wheel holds up to this many times its motor's force limit: it skids, not rolls


@dataclass(frozen=True)
class Gains:
    """What a fault multiplies, per wheel joint (command, reading, actuator force limit) or for the robot."""
    command: dict
    reading: dict
    force: dict
    friction: float = 1.0
    mass: float = 1.0
    noise: float = 1.0


HEALTHY = Gains({}, {}, {})


def gains(name: str, motor: int, strength: float) -> Gains:
    """The gains of fault ``name`` on wheel ``motor`` (strength 0: the fault's own); ValueError if they do not
    fit."""
    if name not in STRENGTHS:
        raise ValueError(f"defect must be one of {', '.join(STRENGTHS)}, got {name!r}")
    joints = list(WHEELS)
    if not 0 <= motor < len(joints):
        raise ValueError(f"defect_motor must be a wheel index 0..{len(joints) - 1}, got {motor}")
    default, bounds = STRENGTHS[name]
    if strength and (default is None or not bounds[0] < strength < bounds[1]):
        raise ValueError(f"defect_strength {strength:g} does not fit defect {name!r}" +
                         (" (it has none: leave it 0)" if default is None else f" ({bounds[0]:g} < s < {bounds[1]:g})"))
    s, joint = strength or default, joints[motor]
    side = "left" if "left" in joint else "right"
    if name in ("invert", "invert_side"):
        hit = [j for j in joints if side in j] if name == "invert_side" else [joint]
        return Gains({j: -1.0 for j in hit}, {j: -1.0 for j in hit}, {})
    return {"stuck_wheel": Gains({joint: 0.0}, {}, {joint: BRAKE_GAIN}),
            "weak_motor": Gains({joint: s}, {}, {joint: s}),
            "encoder_scaled": Gains({}, {joint: s}, {}),
            "encoder_stuck": Gains({}, {joint: 0.0}, {}),
            "floor_friction": Gains({}, {}, {}, friction=s),
            "heavy_chassis": Gains({}, {}, {}, mass=s),
            "sensor_noise": Gains({}, {}, {}, noise=s)}[name]
