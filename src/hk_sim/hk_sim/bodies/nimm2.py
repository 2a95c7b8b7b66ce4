"""The Nimm2: two wheels of LpzRobots' Nimm family, one each side of a capsule chassis (docs/nimm2.md).

The wheels are the Nimm4's (radius 1/6 m, 1 kg, the same motors and friction), on one axle through the chassis'
centre; the chassis is thinner than the wheels (radius 0.125 m), so it rides clear of the ground when level and,
balanced on the axle, tips onto an end of its capsule (at 12 degrees) when the motors' reaction turns it. The
dimensions are chosen here, in the family's proportions: they are not those of LpzRobots' Nimm2.
"""
from __future__ import annotations

from .wheels import WheeledBody


class Nimm2(WheeledBody):
    """Motors: the left wheel, the right wheel."""

    MOTORS = ("l", "r")
    BODY_RADIUS = 0.125
    BODY_LENGTH = 0.4
    BODY_MASS = 4.0
    WHEEL_RADIUS = 1.0 / 6.0
    WHEEL_MASS = 1.0
    WHEEL_OFFSETS = ((0.0, 0.3, 0.0), (0.0, -0.3, 0.0))
    RIDE_HEIGHT = WHEEL_RADIUS


BODY = Nimm2
