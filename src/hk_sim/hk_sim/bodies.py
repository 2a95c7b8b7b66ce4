"""The simulated bodies, by the name the `robot` key gives: their motors and sensors. Imports no rclpy.

A body is made in a pybullet world from the simulator's configuration; ``actuate(commands)`` takes one command
in [-1, 1] per motor (in MOTORS order, the defect already applied) and steps the physics through one control
step; ``read()`` returns the motors' joint states (pybullet's: position, velocity, reaction, motor torque) and
``sense(states)`` one raw sensor value per motor from them (before the defect and the noise, which the simulator
adds alike for every body). ``id`` is the pybullet body, RIDE_HEIGHT its centre's height at the start, LENGTH its
length in m.
"""
from __future__ import annotations

from hk_common.config import ConfigError

from .bullet import p
from .contact import SlipContacts, Surface
from .hexapod import BODY_LENGTH as HEXAPOD_LENGTH
from .hexapod import JOINT_INDICES, JOINT_NAMES, LEGS, build_hexapod
from .hexapod import RIDE_HEIGHT as HEXAPOD_RIDE_HEIGHT
from .robot import BODY_LENGTH, BODY_RADIUS, RIDE_HEIGHT, WHEEL_NAMES, WHEEL_OFFSETS, build_robot


class Nimm4:
    """The paper's four-wheeled robot: a command times ``wheel_speed`` is the target rate of a wheel's velocity
    motor; a sensor is the wheel's rate over ``wheel_speed``. Friction as hk_sim.contact applies it."""

    MOTORS = WHEEL_NAMES
    RIDE_HEIGHT = RIDE_HEIGHT
    LENGTH = BODY_LENGTH + 2 * BODY_RADIUS
    # Bullet keeps a contact point while its bodies are within this distance (m). At its default, 0.02, a rolling
    # wheel drags two or three stale, unloaded points along with the loaded one; at 1 mm it has the one point that
    # ODE's sphere-plane collision gives, and every read of the contacts costs a third.
    CONTACT_BREAKING_THRESHOLD = 0.001

    def __init__(self, client: int, cfg):
        self.client, self.substeps, self.speed = client, cfg.substeps, cfg.wheel_speed
        self.id = build_robot(client, cfg.start_x, cfg.start_y, cfg.start_yaw)
        self.joints = list(range(len(WHEEL_NAMES)))
        self.contacts = SlipContacts(client, self.id, WHEEL_OFFSETS, wheel=Surface(
            cfg.wheel_roughness * cfg.surface_roughness, cfg.wheel_slip + cfg.surface_slip), body=Surface(
            cfg.surface_roughness ** 2, 2 * cfg.surface_slip), dt=cfg.physics_dt, max_torque=cfg.max_torque)
        self.contacts.set_targets([0.0] * len(WHEEL_NAMES))

    def actuate(self, commands: list[float]) -> None:
        """The wheel motors hold their target rates, each within its torque limit, with every contact's friction
        applied before each physics step."""
        speed = self.speed
        self.contacts.set_targets([c * speed for c in commands])
        for _ in range(self.substeps):
            self.contacts.apply()
            p.stepSimulation(physicsClientId=self.client)

    def read(self):
        return p.getJointStates(self.id, self.joints, physicsClientId=self.client)

    def sense(self, states) -> list[float]:
        speed = self.speed
        return [st[1] / speed for st in states]


class Hexapod:
    """The six-legged walker of hk_sim.hexapod: a command is a servo's target angle in units of its joint's range
    (swing_range, lift_range), held with at most ``servo_torque``; a sensor is the joint's angle in those units."""

    MOTORS = JOINT_NAMES
    RIDE_HEIGHT = HEXAPOD_RIDE_HEIGHT
    LENGTH = HEXAPOD_LENGTH
    CONTACT_BREAKING_THRESHOLD = 0.02       # Bullet's default

    def __init__(self, client: int, cfg):
        self.client, self.substeps = client, cfg.substeps
        self.id = build_hexapod(client, cfg.start_x, cfg.start_y, cfg.start_yaw)
        self.joints = list(JOINT_INDICES)
        self.ranges = [cfg.swing_range] * len(LEGS) + [cfg.lift_range] * len(LEGS)
        self.forces = [cfg.servo_torque] * len(self.joints)
        self._hold([0.0] * len(self.joints))

    def _hold(self, commands: list[float]) -> None:
        p.setJointMotorControlArray(self.id, self.joints, p.POSITION_CONTROL,
                                    targetPositions=[c * r for c, r in zip(commands, self.ranges)],
                                    forces=self.forces, physicsClientId=self.client)

    def actuate(self, commands: list[float]) -> None:
        self._hold(commands)
        for _ in range(self.substeps):
            p.stepSimulation(physicsClientId=self.client)

    def read(self):
        return p.getJointStates(self.id, self.joints, physicsClientId=self.client)

    def sense(self, states) -> list[float]:
        return [st[0] / r for st, r in zip(states, self.ranges)]


BODIES = {"nimm4": Nimm4, "hexapod": Hexapod}


def body_class(name: str):
    """The body the `robot` key names; ConfigError naming the key if there is none of that name."""
    if name not in BODIES:
        raise ConfigError(f"'robot' must be one of {', '.join(BODIES)}, got {name!r}")
    return BODIES[name]
