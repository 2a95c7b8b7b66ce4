"""A six-legged walking robot, built in pybullet (docs/hexapod.md): the body for the CPG of hk_h1.cpg.

Body frame as the Nimm4's: x forward, y left, z up. A flat box carries three pairs of legs (front, middle, hind).
Each leg has two revolute joints at its hip: swing (about the vertical: the foot moves forward or back) and then
lift (about the horizontal axis along the body: the foot moves up or down); the leg is a rigid strut to a round
foot, out to the side and down. Positive angles move the foot forward and up on either side. Each joint is a
servo: a position controller holding the commanded angle with at most ``servo_torque``; its sensor is the joint
angle (hk_sim.bodies).
"""
from __future__ import annotations

import math

from .bullet import p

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
BODY_LENGTH = BODY_SIZE[0]


def build_hexapod(client: int, x: float, y: float, yaw: float) -> int:
    """Create the hexapod in ``client`` and return its body id."""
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
