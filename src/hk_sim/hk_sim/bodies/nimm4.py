"""The Nimm4, the four-wheeled robot of the authors' experiment (LpzRobots' Nimm4 at size 1): a capsule chassis
on four sphere wheels, each driven by a velocity motor (hk_sim.bodies.wheels)."""
from __future__ import annotations

from .wheels import WheeledBody


class Nimm4(WheeledBody):
    """The paper's robot. Motors front left, front right, rear left, rear right."""

    MOTORS = ("fl", "fr", "rl", "rr")
    BODY_RADIUS = 0.25        # capsule radius = size / 4
    BODY_LENGTH = 0.4         # capsule cylinder length = size / 2.5
    BODY_MASS = 8.0
    WHEEL_RADIUS = 1.0 / 6.0
    WHEEL_MASS = 1.0
    _X = BODY_LENGTH / 2                      # 0.2 m ahead of / behind the centre
    _Y = BODY_RADIUS + 1.0 / 20.0             # 0.3 m to the side: width/2 + wheel thickness
    _Z = -0.6 * 2 * BODY_RADIUS + WHEEL_RADIUS    # -0.133 m: the body rides 0.3 m above the ground
    # In MOTORS order; left wheels at +y.
    WHEEL_OFFSETS = ((_X, _Y, _Z), (_X, -_Y, _Z), (-_X, _Y, _Z), (-_X, -_Y, _Z))
    RIDE_HEIGHT = WHEEL_RADIUS - _Z


BODY = Nimm4
