"""The Nimm4 four-wheeled robot of the authors' experiment, built in pybullet.

Body frame: x forward, y left, z up (ROS convention). The LpzRobots original has its front along local +z; only
the frame naming differs, the geometry is the same (docs/physics.md).
"""
from __future__ import annotations

from .bullet import p

BODY_RADIUS = 0.25        # capsule radius = size / 4
BODY_LENGTH = 0.4         # capsule cylinder length = size / 2.5
BODY_MASS = 8.0
WHEEL_RADIUS = 1.0 / 6.0
WHEEL_MASS = 1.0
WHEEL_X = BODY_LENGTH / 2                 # 0.2 m ahead of / behind the centre
WHEEL_Y = BODY_RADIUS + 1.0 / 20.0        # 0.3 m to the side: width/2 + wheel thickness
WHEEL_Z = -0.6 * 2 * BODY_RADIUS + WHEEL_RADIUS  # -0.133 m: the body rides 0.3 m above the ground
RIDE_HEIGHT = WHEEL_RADIUS - WHEEL_Z

# The robot's motors, one wheel each (front left, front right, rear left, rear right; the last letter is the
# side): every node gets these names (the motors parameter), and they size H1, b and the per-motor topics.
WHEEL_NAMES = ("fl", "fr", "rl", "rr")
# Wheel order FL, FR, RL, RR; left wheels at +y in this frame.
WHEEL_OFFSETS = ((WHEEL_X, WHEEL_Y, WHEEL_Z), (WHEEL_X, -WHEEL_Y, WHEEL_Z),
                 (-WHEEL_X, WHEEL_Y, WHEEL_Z), (-WHEEL_X, -WHEEL_Y, WHEEL_Z))


def build_robot(client: int, x: float, y: float, yaw: float) -> int:
    """Create the robot in ``client`` and return its body id; joints 0..3 are the wheels in WHEEL_NAMES order.

    Each wheel spins about the body's y axis; a positive rate rolls the robot forward. Its contact friction is
    hk_sim.contact's, not Bullet's.
    """
    # pybullet capsules lie along z: turn the collision frame so the axis runs along x.
    body_shape = p.createCollisionShape(p.GEOM_CAPSULE, radius=BODY_RADIUS, height=BODY_LENGTH,
                                        collisionFrameOrientation=p.getQuaternionFromEuler((0, 1.5707963267948966, 0)),
                                        physicsClientId=client)
    body_visual = p.createVisualShape(p.GEOM_CAPSULE, radius=BODY_RADIUS, length=BODY_LENGTH,
                                      visualFrameOrientation=p.getQuaternionFromEuler((0, 1.5707963267948966, 0)),
                                      rgbaColor=(0.9, 0.6, 0.1, 1), physicsClientId=client)
    wheel_shape = p.createCollisionShape(p.GEOM_SPHERE, radius=WHEEL_RADIUS, physicsClientId=client)
    wheel_visual = p.createVisualShape(p.GEOM_SPHERE, radius=WHEEL_RADIUS, rgbaColor=(0.2, 0.2, 0.2, 1),
                                       physicsClientId=client)
    n = len(WHEEL_OFFSETS)
    robot = p.createMultiBody(
        baseMass=BODY_MASS, baseCollisionShapeIndex=body_shape, baseVisualShapeIndex=body_visual,
        basePosition=(x, y, RIDE_HEIGHT), baseOrientation=p.getQuaternionFromEuler((0, 0, yaw)),
        linkMasses=[WHEEL_MASS] * n, linkCollisionShapeIndices=[wheel_shape] * n,
        linkVisualShapeIndices=[wheel_visual] * n, linkPositions=list(WHEEL_OFFSETS),
        linkOrientations=[(0, 0, 0, 1)] * n, linkInertialFramePositions=[(0, 0, 0)] * n,
        linkInertialFrameOrientations=[(0, 0, 0, 1)] * n, linkParentIndices=[0] * n,
        linkJointTypes=[p.JOINT_REVOLUTE] * n, linkJointAxis=[(0, 1, 0)] * n, physicsClientId=client)
    # Damping is a property of the whole body (pybullet ignores the call when it is given for a link).
    p.changeDynamics(robot, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=client)
    return robot
