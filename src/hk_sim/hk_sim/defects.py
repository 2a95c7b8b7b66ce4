"""The faults a robot really has, as a named family (docs/defects.md): which one the simulator's `defect` key
names, and what it does to a body with given motors from `defect_time` on. Imports no rclpy and no pybullet.

Each defect acts where it happens on a real robot: on a motor's command (its wiring or its driver), on an encoder's
reading, on the floor, on the body, or on the sensors' noise. A Fault is a defect resolved for one body: gains on
each motor's command and reading, and the physical changes the body makes once, at the defect's start
(``Body.degrade``). The simulator, the robot bridge and the MuJoCo robot read the same registry, each applying the
parts it has (the bridge: command and reading; the MuJoCo robot: the physics as well).
"""
from __future__ import annotations

from dataclasses import dataclass

from hk_common.config import ConfigError


@dataclass(frozen=True)
class Defect:
    """One kind of fault: what it does (``summary``, for the docs), where on a robot (``where``), which motors
    (``motors``: "one", the defect motor; "side", every motor on its side; "none") and its strength, if it has
    one (``strength``: the default; ``bounds``: the open interval a strength must lie in)."""
    summary: str
    where: str
    motors: str
    strength: float | None = None
    bounds: tuple[float, float] = (0.0, float("inf"))
    physical: frozenset[str] = frozenset()      # what the body must be able to change: torque, brake, floor, mass


# A seized wheel's brake, in multiples of its motor's torque limit: above what the floor's friction can put on a
# wheel (the Nimm4: mu 2.4 x about 30 N x 0.167 m = 12 N m against 1.5 N m), so the wheel skids instead of rolling.
BRAKE_GAIN = 20.0

DEFECTS = {
    "invert": Defect("the motor's command and its encoder's reading inverted, as swapped wiring would (the "
                     "paper's defect)", "motor", "one"),
    "invert_side": Defect("both motors of the defect motor's side inverted, command and reading", "motor", "side"),
    "stuck_wheel": Defect("the motor gives no drive and its wheel is braked, as a seized gearbox holds it: at rest "
                          f"whatever it is commanded, up to {BRAKE_GAIN:g} times the motor's torque limit, so that "
                          "the wheel skids on the floor rather than turns", "motor", "one",
                          physical=frozenset({"brake"})),
    "weak_motor": Defect("the motor at a fraction (strength) of its torque and of its rate", "motor", "one", 0.5,
                         (0.0, 1.0), frozenset({"torque"})),
    "encoder_scaled": Defect("the encoder reads a fraction (strength) of its wheel's rate", "encoder", "one", 0.5,
                             (0.0, 1.0)),
    "encoder_stuck": Defect("the encoder reads zero (the sensor noise still comes on top)", "encoder", "one"),
    "floor_friction": Defect("the floor's friction times the strength (wheel-floor contacts)", "floor", "none", 0.5,
                             (0.0, 1.0), frozenset({"floor"})),
    "heavy_chassis": Defect("the chassis' mass times the strength", "body", "none", 3.0, (1.0, 100.0),
                            frozenset({"mass"})),
    "sensor_noise": Defect("the sensor noise times the strength", "sensor", "none", 5.0, (1.0, 1000.0)),
}
PAPER_DEFECT = "invert"


@dataclass(frozen=True)
class Fault:
    """A defect resolved for a body with ``n`` motors: per-motor gains and the body's physical changes."""
    command_gain: tuple[float, ...]
    reading_gain: tuple[float, ...]
    noise_gain: float = 1.0
    torque_gain: tuple[float, ...] = ()         # empty: every motor keeps its torque
    floor_gain: float = 1.0
    mass_gain: float = 1.0


HEALTHY = Fault((), ())         # what Body.degrade restores: every gain 1


def fault(name: str, motor: int, strength: float, motors) -> Fault:
    """The fault that defect ``name`` (strength 0: its own) makes of a body with ``motors`` (names whose last
    letter is the side, as hk_common.topics reads them), ``motor`` the defect motor. ConfigError, naming the key,
    for a name, a motor or a strength that does not fit."""
    check(name, motor, strength, motors)
    d, n = DEFECTS[name], len(motors)
    s = strength or d.strength
    hit = affected(d, motor, motors)

    def gain(value: float) -> tuple[float, ...]:
        return tuple(value if i in hit else 1.0 for i in range(n))
    if name in ("invert", "invert_side"):
        return Fault(gain(-1.0), gain(-1.0))
    ones = (1.0,) * n
    if name == "stuck_wheel":
        return Fault(gain(0.0), ones, torque_gain=gain(BRAKE_GAIN))
    if name == "weak_motor":
        return Fault(gain(s), ones, torque_gain=gain(s))
    if name == "encoder_scaled":
        return Fault(ones, gain(s))
    if name == "encoder_stuck":
        return Fault(ones, gain(0.0))
    if name == "floor_friction":
        return Fault(ones, ones, floor_gain=s)
    if name == "heavy_chassis":
        return Fault(ones, ones, mass_gain=s)
    return Fault(ones, ones, noise_gain=s)                                              # sensor_noise


def affected(d: Defect, motor: int, motors) -> set[int]:
    if d.motors == "one":
        return {motor}
    if d.motors == "side":
        side = motors[motor][-1]
        return {i for i, m in enumerate(motors) if m[-1] == side}
    return set()


def check(name: str, motor: int, strength: float, motors) -> None:
    if name not in DEFECTS:
        raise ConfigError(f"'defect' must be one of {', '.join(DEFECTS)}, got {name!r}")
    if not 0 <= motor < len(motors):
        raise ConfigError(f"'defect_motor' = {motor} is no motor of the body (0..{len(motors) - 1})")
    d = DEFECTS[name]
    if strength and d.strength is None:
        raise ConfigError(f"'defect_strength' = {strength:g}: defect {name!r} has no strength (leave it 0)")
    lo, hi = d.bounds
    if strength and not lo < strength < hi:
        raise ConfigError(f"'defect_strength' = {strength:g} is out of range for defect {name!r} ({lo:g} < "
                          f"strength < {hi:g})")
