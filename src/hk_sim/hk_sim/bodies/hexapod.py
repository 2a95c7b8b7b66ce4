"""A six-legged walking robot (docs/hexapod.md): the body for the CPG of hk_h1.cpg.

Body frame as the Nimm4's: x forward, y left, z up. A flat box carries three pairs of legs (front, middle, hind).
Each leg has two revolute joints at its hip: swing (about the vertical: the foot moves forward or back) and then
lift (about the horizontal axis along the body: the foot moves up or down); the leg is a rigid strut to a round
foot, out to the side and down. Positive angles move the foot forward and up on either side. Each joint is a
servo: a position controller holding the commanded angle with at most ``servo_torque``; its sensor is the joint
angle in units of its range.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

from hk_common.config import param

from .. import bullet
from ..urdf import BASE, CHASSIS, inertial, joint, num, shape
from . import Part

BODY_SIZE = (0.9, 0.4, 0.12)         # the box, m: length x, width y, height z
BODY_MASS = 6.0
LEG_X = (0.35, 0.35, 0.0, 0.0, -0.35, -0.35)   # the hips of LEGS, m ahead of the centre ...
HIP_Y = 0.2                                    # ... and on the body's sides
LEG_REACH = 0.3                      # the foot lies this far out from the hip ...
LEG_DROP = 0.3                       # ... and this far below it, with the joints at zero
FOOT_RADIUS = 0.04
LEG_MASS = 0.3                       # strut and foot; its centre of mass halfway along the strut
HIP_MASS = 0.05                      # the small link between the swing and the lift joint
RIDE_HEIGHT = LEG_DROP + FOOT_RADIUS + 0.02   # the body's centre at the start, m (it settles onto its feet)
FOOT_FRICTION = 1.0                  # Bullet's lateral friction of a foot (x the ground's 0.5: mu = 0.5)

LEGS = ("fl", "fr", "ml", "mr", "hl", "hr")        # front/middle/hind, left/right (the last letter: the side)
# The robot's motors: the six swing joints, then the six lift joints (so motor 1, the defect's default, is the
# front right leg's swing, as it is the front right wheel of the Nimm4).
JOINT_NAMES = tuple(f"swing_{leg}" for leg in LEGS) + tuple(f"lift_{leg}" for leg in LEGS)
# Leg i's swing joint is pybullet joint 2i, its lift joint 2i + 1.
JOINT_INDICES = tuple(2 * i for i in range(len(LEGS))) + tuple(2 * i + 1 for i in range(len(LEGS)))


@dataclass(frozen=True)
class HexapodParams:
    """The hexapod's parameters (the simulator node declares them beside its own)."""
    servo_torque: float = param(20.0, "torque limit of the joints' servos in N m", lo=0.0, hi=1000.0,
                                lo_open=True)
    swing_range: float = param(0.5, "swing joint angle in rad at command 1", lo=0.0, hi=1.5, lo_open=True)
    lift_range: float = param(0.3, "lift joint angle in rad at command 1", lo=0.0, hi=1.5, lo_open=True)


def build_hexapod(client: int, x: float, y: float, yaw: float) -> int:
    """Create the hexapod in ``client`` and return its body id."""
    p = bullet.p
    half = [s / 2 for s in BODY_SIZE]
    body_shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client)
    body_visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=(0.9, 0.6, 0.1, 1),
                                      physicsClientId=client)
    strut = math.hypot(LEG_REACH, LEG_DROP)
    foot_at = (0.0, LEG_REACH, -LEG_DROP)           # in the leg's frame, whose +y points outward along the leg
    middle = tuple(v / 2 for v in foot_at)
    links = dict(linkMasses=[], linkCollisionShapeIndices=[], linkVisualShapeIndices=[], linkPositions=[],
                 linkOrientations=[], linkInertialFramePositions=[], linkParentIndices=[], linkJointAxis=[])

    def link(mass, shape, visual, position, orientation, inertial, parent, axis):
        for key, value in zip(links, (mass, shape, visual, position, orientation, inertial, parent, axis)):
            links[key].append(value)

    for leg, hip_x in zip(LEGS, LEG_X):
        side = 1.0 if leg.endswith("l") else -1.0
        foot = p.createCollisionShape(p.GEOM_SPHERE, radius=FOOT_RADIUS, collisionFramePosition=foot_at,
                                      physicsClientId=client)
        # A capsule lies along z: tilted by 45 degrees about x it runs along the strut, hip to foot.
        visual = p.createVisualShape(p.GEOM_CAPSULE, radius=0.025, length=strut, visualFramePosition=middle,
                                     visualFrameOrientation=p.getQuaternionFromEuler((math.pi / 4, 0, 0)),
                                     rgbaColor=(0.2, 0.2, 0.2, 1), physicsClientId=client)
        hip = len(links["linkMasses"]) + 1                 # the link index of the hip (0 is the body)
        # The hip's frame is turned so that its +y points outward along the leg (on the right: by 180 degrees).
        # Swing about -z on the left, +z on the right, then lift about the hip's x: positive angles move either
        # foot forward and up.
        link(HIP_MASS, -1, -1, (hip_x, side * HIP_Y, 0.0), p.getQuaternionFromEuler((0, 0, (side - 1) * math.pi / 2)),
             (0.0, 0.0, 0.0), 0, (0.0, 0.0, -side))
        link(LEG_MASS, foot, visual, (0.0, 0.0, 0.0), (0, 0, 0, 1), middle, hip, (1.0, 0.0, 0.0))
    n = len(links["linkMasses"])
    robot = p.createMultiBody(
        baseMass=BODY_MASS, baseCollisionShapeIndex=body_shape, baseVisualShapeIndex=body_visual,
        basePosition=(x, y, RIDE_HEIGHT), baseOrientation=p.getQuaternionFromEuler((0, 0, yaw)),
        linkInertialFrameOrientations=[(0, 0, 0, 1)] * n,
        linkJointTypes=[p.JOINT_REVOLUTE] * n, physicsClientId=client, **links)
    for j in range(1, n, 2):
        p.changeDynamics(robot, j, lateralFriction=FOOT_FRICTION, physicsClientId=client)
    return robot


class Hexapod:
    """A command is a servo's target angle in units of its joint's range (swing_range, lift_range), held with at
    most ``servo_torque``; a sensor is the joint's angle in those units."""

    MOTORS = JOINT_NAMES
    Params = HexapodParams
    RIDE_HEIGHT = RIDE_HEIGHT
    LENGTH = BODY_SIZE[0]
    TOP = RIDE_HEIGHT + BODY_SIZE[2] / 2
    CONTACT_BREAKING_THRESHOLD = 0.02       # Bullet's default
    DEGRADABLE = frozenset({"torque", "mass"})      # the defects' physical parts it models

    def __init__(self, client: int, cfg):
        self.client, self.substeps = client, cfg.substeps
        self.id = build_hexapod(client, cfg.start_x, cfg.start_y, cfg.start_yaw)
        self.joints = list(JOINT_INDICES)
        self.ranges = [cfg.swing_range] * len(LEGS) + [cfg.lift_range] * len(LEGS)
        self.servo_torque, self.mass_gain = cfg.servo_torque, 1.0
        self.forces = [cfg.servo_torque] * len(self.joints)
        self._hold([0.0] * len(self.joints))

    def _hold(self, commands: list[float]) -> None:
        p = bullet.p
        p.setJointMotorControlArray(self.id, self.joints, p.POSITION_CONTROL,
                                    targetPositions=[c * r for c, r in zip(commands, self.ranges)],
                                    forces=self.forces, physicsClientId=self.client)

    def degrade(self, fault) -> None:
        """A defect's physical part (hk_sim.defects.Fault; HEALTHY restores the body): the servos' torque and the
        body's mass, each its healthy value times the fault's gain."""
        self.forces = [self.servo_torque * g for g in fault.torque_gain or (1.0,) * len(self.joints)]
        if fault.mass_gain != self.mass_gain:
            self.mass_gain = fault.mass_gain
            bullet.p.changeDynamics(self.id, -1, mass=BODY_MASS * fault.mass_gain, physicsClientId=self.client)

    def actuate(self, commands: list[float]) -> None:
        self._hold(commands)
        p = bullet.p
        for _ in range(self.substeps):
            p.stepSimulation(physicsClientId=self.client)

    def read(self):
        return bullet.p.getJointStates(self.id, self.joints, physicsClientId=self.client)

    def sense(self, states) -> list[float]:
        return [st[0] / r for st, r in zip(states, self.ranges)]

    @classmethod
    def parts(cls) -> list[Part]:
        sx, sy, sz = BODY_SIZE
        legs = [Part("box", (x, side * (HIP_Y + LEG_REACH / 2), RIDE_HEIGHT - LEG_DROP / 2),
                     (0.05, LEG_REACH, LEG_DROP), "limb") for x, side in zip(LEG_X, (1.0, -1.0) * 3)]
        return [Part("box", (0.0, 0.0, RIDE_HEIGHT), (sx, sy, sz)), *legs]

    @classmethod
    def urdf(cls, root, cfg) -> None:
        chassis = ET.SubElement(root, "link", name=CHASSIS)
        for tag in ("visual", "collision"):
            shape(chassis, tag, "box", {"size": " ".join(map(num, BODY_SIZE))})
        sx, sy, sz = BODY_SIZE
        inertial(chassis, BODY_MASS, (BODY_MASS / 12 * (sy ** 2 + sz ** 2), BODY_MASS / 12 * (sx ** 2 + sz ** 2),
                                      BODY_MASS / 12 * (sx ** 2 + sy ** 2)))
        joint(root, "chassis_mount", "fixed", BASE, CHASSIS, (0.0, 0.0, RIDE_HEIGHT))
        foot = (0.0, LEG_REACH, -LEG_DROP)                 # in the hip's frame, +y outward along the leg
        middle = tuple(v / 2 for v in foot)
        strut = math.hypot(LEG_REACH, LEG_DROP)
        for leg, hip_x in zip(LEGS, LEG_X):
            side = 1.0 if leg.endswith("l") else -1.0
            hip = ET.SubElement(root, "link", name=f"hip_{leg}")
            inertial(hip, HIP_MASS, (1e-6,) * 3)          # a point mass (Bullet gives a shapeless link a tiny one)
            swing = joint(root, f"swing_{leg}", "revolute", CHASSIS, hip.get("name"), (hip_x, side * HIP_Y, 0.0),
                          rpy=(0.0, 0.0, (side - 1) * math.pi / 2), axis=(0.0, 0.0, -side))
            ET.SubElement(swing, "limit", lower=num(-cfg.swing_range), upper=num(cfg.swing_range),
                          effort=num(cfg.servo_torque), velocity="10")
            link = ET.SubElement(root, "link", name=f"leg_{leg}")
            shape(link, "visual", "cylinder", {"radius": 0.025, "length": strut}, xyz=middle,
                  rpy=(math.pi / 4, 0, 0))
            shape(link, "collision", "sphere", {"radius": FOOT_RADIUS}, xyz=foot)
            inertial(link, LEG_MASS, (LEG_MASS * strut ** 2 / 12,) * 3, xyz=middle)
            lift = joint(root, f"lift_{leg}", "revolute", hip.get("name"), link.get("name"), (0.0, 0.0, 0.0),
                         axis=(1.0, 0.0, 0.0))
            ET.SubElement(lift, "limit", lower=num(-cfg.lift_range), upper=num(cfg.lift_range),
                          effort=num(cfg.servo_torque), velocity="10")


BODY = Hexapod
