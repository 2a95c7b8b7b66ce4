"""Wheeled bodies (the Nimm family of LpzRobots): a capsule chassis on sphere wheels, driven by wheel motors
with contact friction as the authors' simulator has them (LpzRobots on ODE). Imports no rclpy; pybullet only when
a body is built.

ODE, as LpzRobots sets it up (docs/physics.md), gives each wheel a velocity motor: a constraint that holds the
wheel at its target rate while that takes at most 1.5 N m. Every contact has a friction coefficient
mu = roughness_1 * roughness_2 and a force-dependent slip (FDS) k = slip_1 + slip_2: the surfaces slide past each
other at v = k F, with each of the two friction components capped at mu times the normal force along friction
directions that ODE derives from the contact normal (on the ground: world x and y, a box, not a cone). ODE solves
motors and contacts in one step, so a wheel under load keeps its rate until the motor's limit.

Bullet has no force-dependent slip, and its anisotropic friction cannot make a wheel slippery sideways without
losing grip along the rolling direction, so the robot's Bullet friction is switched off and this model applies
the tangential forces (Bullet supplies the normal forces). Per wheel, motor and slip are solved together and
implicitly in the wheel's spin: with the joint rate after the step q' = q + dq, the contact point moves at
v + dq g (g = axle x lever arm), the friction is F = -(v + dq g) / k, and I dq / dt = tau + F.g. Either the
motor holds its target (dq = target - q) with |tau| <= max torque, or it is at the limit and dq follows. The
motor itself is Bullet's velocity motor with the same force limit, so the rate it holds is solved with the body.
One friction force per wheel and body it touches, as ODE's sphere-plane collision gives one point: a wheeled
body's world keeps Bullet's contact points only within 1 mm (WheeledBody), so a rolling wheel has one point, not two
or three stale ones; points that carry no load are left out, and several loaded ones are weighed into one.
(The module is about 360 lines: the friction model and the wheeled body that is its only user are kept together.)
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

from hk_common.config import param

from .. import bullet
from ..urdf import BASE, CHASSIS, capsule_inertia, inertial, joint, num, shape
from . import Part

_SQRT1_2 = math.sqrt(0.5)


@dataclass(frozen=True)
class Surface:
    """Friction coefficient and slip (m/s per N) of the contacts of one robot part."""
    mu: float
    slip: float     # > 0

    def __post_init__(self):
        if not (self.mu >= 0 and self.slip > 0):
            raise ValueError(f"a contact needs mu >= 0 and slip > 0, got {self.mu}, {self.slip}")


def friction_directions(n) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Two unit vectors spanning the plane normal to the unit vector ``n``, chosen as ODE chooses them when no
    friction direction is given: for a floor contact (n = +z) they are -y and +x, so the friction box is aligned
    with the world axes."""
    nx, ny, nz = n
    if abs(nz) > _SQRT1_2:
        s = 1.0 / math.sqrt(ny * ny + nz * nz)
        t1 = (0.0, -nz * s, ny * s)
        return t1, ((ny * ny + nz * nz) * s, -nx * t1[2], nx * t1[1])
    s = 1.0 / math.sqrt(nx * nx + ny * ny)
    t1 = (-ny * s, nx * s, 0.0)
    return t1, (-nz * t1[1], nz * t1[0], (nx * nx + ny * ny) * s)


def _merged(contacts):
    """One contact per (robot link, other body, other link) that carries a load, as (link, point, normal, normal
    force) tuples. Bullet reports old manifold points too; those that carry no load are left out."""
    single, seen = [], set()
    for cp in contacts:
        if cp[9] > 0.0:
            key = (cp[3], cp[2], cp[4])
            if key in seen:                 # several loaded points on one pair (rare): weigh them into one
                return _weighted(contacts)
            seen.add(key)
            single.append((cp[3], cp[5], cp[7], cp[9]))
    return single


def _weighted(contacts):
    """_merged's answer where a pair has several loaded points: normal forces summed, point and normal weighted
    by them."""
    groups: dict = {}
    for cp in contacts:
        if cp[9] > 0.0:
            groups.setdefault((cp[3], cp[2], cp[4]), []).append(cp)
    merged = []
    for (link, _, _), group in groups.items():
        if len(group) == 1:
            cp = group[0]
            merged.append((link, cp[5], cp[7], cp[9]))
            continue
        fn = px = py = pz = nx = ny = nz = 0.0
        for cp in group:
            f, pt, n = cp[9], cp[5], cp[7]
            fn += f
            px += f * pt[0]; py += f * pt[1]; pz += f * pt[2]                             # noqa: E702
            nx += f * n[0]; ny += f * n[1]; nz += f * n[2]                                # noqa: E702
        length = math.sqrt(nx * nx + ny * ny + nz * nz)
        merged.append((link, (px / fn, py / fn, pz / fn), (nx / length, ny / length, nz / length), fn))
    return merged


_UP = (0.0, 0.0, 1.0)       # the floor's normal


def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def solve_wheel(v1: float, v2: float, g1: float, g2: float, rate_change: float, k: float, cap: float,
                max_torque: float, dt: float, inertia: float) -> tuple[float, float, float]:
    """Friction (F1, F2) and motor torque of one wheel contact for one physics step.

    v1, v2: the contact point's velocity along the two friction directions before the step; g1, g2: how fast it
    moves along them per rad/s of wheel spin; rate_change: target rate - rate. Both friction components are capped
    at ``cap`` (mu N) and the torque at ``max_torque``; ``inertia`` is the wheel's about its axle. The solve is
    exact for this piecewise-linear problem.
    """
    # (The clip to +-cap is written out: this runs for every wheel at every physics step.)
    f1 = -(v1 + rate_change * g1) / k
    f1 = cap if f1 > cap else -cap if f1 < -cap else f1
    f2 = -(v2 + rate_change * g2) / k
    f2 = cap if f2 > cap else -cap if f2 < -cap else f2
    torque = inertia * rate_change / dt - (f1 * g1 + f2 * g2)
    if abs(torque) <= max_torque:
        return f1, f2, torque
    torque = math.copysign(max_torque, torque)
    # The motor gives at most its limit: find the spin change dq with I dq / dt = torque + F.g, where each friction
    # component is -(v + dq g) / k unless it sits at its cap. Which caps hold settles in at most three passes.
    free1 = free2 = True
    for _ in range(3):
        a = inertia / dt + ((g1 * g1) if free1 else 0.0) / k + ((g2 * g2) if free2 else 0.0) / k
        b = torque - (v1 * g1 / k if free1 else -f1 * g1) - (v2 * g2 / k if free2 else -f2 * g2)
        dq = b / a
        n1, n2 = -(v1 + dq * g1) / k, -(v2 + dq * g2) / k
        over1, over2 = free1 and abs(n1) > cap, free2 and abs(n2) > cap
        if free1:
            f1 = cap if n1 > cap else -cap if n1 < -cap else n1
        if free2:
            f2 = cap if n2 > cap else -cap if n2 < -cap else n2
        if not (over1 or over2):
            break
        free1, free2 = free1 and not over1, free2 and not over2
    return f1, f2, torque


class SlipContacts:
    """Applies the friction of every contact of ``robot`` before a physics step. Joints 0..n-1 are wheels whose
    axle is the body's y axis, at ``offsets`` (m, body frame) from the base, driven by velocity motors limited to
    ``max_torque``, each of moment of inertia ``inertia`` about its axle; the base (-1) is the chassis."""

    def __init__(self, client: int, robot: int, offsets, wheel: Surface, body: Surface, dt: float,
                 max_torque: float, inertia: float):
        self.client, self.robot, self.offsets = client, robot, tuple(tuple(map(float, o)) for o in offsets)
        self.wheels = len(self.offsets)
        self.wheel, self.body, self.dt, self.inertia = wheel, body, dt, inertia
        self.max_torques = [max_torque] * self.wheels       # each wheel's (a defect may weaken one)
        self.floor_mu = wheel.mu                            # the wheels' on the floor (a defect may lower it)
        self._joints = list(range(self.wheels))
        p = bullet.p
        for link in range(-1, self.wheels):
            p.changeDynamics(robot, link, lateralFriction=0.0, rollingFriction=0.0, spinningFriction=0.0,
                             anisotropicFriction=(1.0, 1.0, 1.0), physicsClientId=client)

    def set_targets(self, rates) -> None:
        """Wheel target rates in rad/s for the velocity motors (they hold until the next call)."""
        self.targets = list(rates)
        p = bullet.p
        p.setJointMotorControlArray(self.robot, self._joints, p.VELOCITY_CONTROL, targetVelocities=self.targets,
                                    forces=self.max_torques, physicsClientId=self.client)

    def apply(self) -> None:
        """Apply the tangential contact forces for the next physics step."""
        p, c, robot = bullet.p, self.client, self.robot
        contacts = p.getContactPoints(bodyA=robot, physicsClientId=c)
        if not contacts:
            return
        (bx, by, bz), orn = p.getBasePositionAndOrientation(robot, physicsClientId=c)
        (vx, vy, vz), (wx, wy, wz) = p.getBaseVelocity(robot, physicsClientId=c)
        rates = p.getJointStates(robot, self._joints, physicsClientId=c)
        m0, m1, m2, m3, m4, m5, m6, m7, m8 = p.getMatrixFromQuaternion(orn)     # the base's rotation, row-major
        ax, ay, az = m1, m4, m7                                 # the axle: the body's y axis in the world
        wheel, targets, offsets, max_torques, dt, inertia = (self.wheel, self.targets, self.offsets,
                                                             self.max_torques, self.dt, self.inertia)
        floor_mu = self.floor_mu
        # What the model needs of a wheel follows from the base's state and the joint rate: its centre is at R o
        # from the base (o its offset), it spins at q about the axle on top of the base's rotation. (This equals
        # Bullet's forward kinematics to 1e-14 and saves reading it.) With r the contact point from the base and
        # d = r - R o from the wheel's centre, the point moves at u = v + w x r + q g, g = axle x d
        # = axle x r - R (y x o), y x o = (oz, 0, -ox). The algebra is written out in scalars: this is the innermost
        # loop of every run.
        for link, point, n, normal_force in _merged(contacts):
            rx, ry, rz = point[0] - bx, point[1] - by, point[2] - bz
            if link < 0:
                self._apply_chassis(point, n, normal_force, (vx + (wy * rz - wz * ry), vy + (wz * rx - wx * rz),
                                                             vz + (wx * ry - wy * rx)))
                continue
            ox, _, oz = offsets[link]
            gx = ay * rz - az * ry - (m0 * oz - m2 * ox)
            gy = az * rx - ax * rz - (m3 * oz - m5 * ox)
            q = rates[link][1]
            ux = vx + (wy * rz - wz * ry) + q * gx
            uy = vy + (wz * rx - wx * rz) + q * gy
            if n == _UP:        # on the floor the friction directions are -y and +x (friction_directions)
                f1, f2, _ = solve_wheel(-uy, ux, -gy, gx, targets[link] - q, wheel.slip, floor_mu * normal_force,
                                        max_torques[link], dt, inertia)
                p.applyExternalForce(robot, link, (f2, -f1, 0.0), point, p.WORLD_FRAME, physicsClientId=c)
                continue
            gz = ax * ry - ay * rx - (m6 * oz - m8 * ox)
            u, g = (ux, uy, vz + (wx * ry - wy * rx) + q * gz), (gx, gy, gz)
            t1, t2 = friction_directions(n)
            f1, f2, _ = solve_wheel(_dot(u, t1), _dot(u, t2), _dot(g, t1), _dot(g, t2), targets[link] - q,
                                    wheel.slip, wheel.mu * normal_force, max_torques[link], dt, inertia)
            self._push(link, point, f1, f2, t1, t2)

    def _apply_chassis(self, point, n, normal_force, u) -> None:
        """The friction of a contact of the chassis, moving at ``u`` there: no motor, F = -u / k within the box."""
        t1, t2 = friction_directions(n)
        k, cap = self.body.slip, self.body.mu * normal_force
        f1, f2 = -_dot(u, t1) / k, -_dot(u, t2) / k
        self._push(-1, point, cap if f1 > cap else -cap if f1 < -cap else f1,
                   cap if f2 > cap else -cap if f2 < -cap else f2, t1, t2)

    def _push(self, link, point, f1, f2, t1, t2) -> None:
        p = bullet.p
        p.applyExternalForce(self.robot, link, (f1 * t1[0] + f2 * t2[0], f1 * t1[1] + f2 * t2[1],
                                                f1 * t1[2] + f2 * t2[2]), point, p.WORLD_FRAME,
                             physicsClientId=self.client)


@dataclass(frozen=True)
class WheelParams:
    """A wheeled body's parameters (the simulator node declares them beside its own)."""
    wheel_speed: float = param(15.0, "wheel rate in rad/s per unit command", lo=0.0, hi=1000.0, lo_open=True)
    max_torque: float = param(1.5, "torque limit of the wheels' velocity motors in N m", lo=0.0, hi=1000.0,
                              lo_open=True)
    # Contact friction as LpzRobots sets it (docs/physics.md): mu = roughness_1 * roughness_2 and
    # slip = slip_1 + slip_2 for each pair, with the ground's surface_roughness and surface_slip (SimConfig).
    wheel_roughness: float = param(3.0, "roughness of the wheels (LpzRobots rubber: 3)", lo=0.0, hi=100.0)
    wheel_slip: float = param(0.0, "force-dependent slip of the wheels in m/s per N (rubber: 0)", lo=0.0, hi=10.0)


class WheeledBody:
    """A capsule chassis along x on sphere wheels, each a velocity motor about the body's y axis: a command times
    ``wheel_speed`` is the target rate of its wheel; a sensor is the wheel's rate over ``wheel_speed``. A subclass
    gives the geometry; friction as SlipContacts applies it.

    Body frame: x forward, y left, z up (ROS convention). The LpzRobots originals have their front along local +z;
    only the frame naming differs, the geometry is the same (docs/physics.md)."""

    Params = WheelParams
    MOTORS: tuple[str, ...]                 # one wheel each, in WHEEL_OFFSETS order
    BODY_RADIUS: float                      # the capsule's radius and cylinder length, m
    BODY_LENGTH: float
    BODY_MASS: float                        # kg
    WHEEL_RADIUS: float
    WHEEL_MASS: float
    WHEEL_OFFSETS: tuple                    # each wheel's centre from the chassis' centre, m (body frame)
    RIDE_HEIGHT: float                      # the chassis' centre above the ground, m
    # Bullet keeps a contact point while its bodies are within this distance (m). At its default, 0.02, a rolling
    # wheel drags two or three stale, unloaded points along with the loaded one; at 1 mm it has the one point that
    # ODE's sphere-plane collision gives, and every read of the contacts costs a third.
    CONTACT_BREAKING_THRESHOLD = 0.001
    DEGRADABLE = frozenset({"brake", "torque", "floor", "mass"})     # the defects' physical parts it models

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        cls.LENGTH = cls.BODY_LENGTH + 2 * cls.BODY_RADIUS
        cls.TOP = cls.RIDE_HEIGHT + cls.BODY_RADIUS
        cls.WHEEL_INERTIA = 0.4 * cls.WHEEL_MASS * cls.WHEEL_RADIUS ** 2   # a solid sphere, as Bullet has it

    def __init__(self, client: int, cfg):
        self.client, self.substeps, self.speed = client, cfg.substeps, cfg.wheel_speed
        self.max_torque, self.mass_gain = cfg.max_torque, 1.0
        self.id = self._build(client, cfg.start_x, cfg.start_y, cfg.start_yaw)
        self.joints = list(range(len(self.MOTORS)))
        self.contacts = SlipContacts(client, self.id, self.WHEEL_OFFSETS, wheel=Surface(
            cfg.wheel_roughness * cfg.surface_roughness, cfg.wheel_slip + cfg.surface_slip), body=Surface(
            cfg.surface_roughness ** 2, 2 * cfg.surface_slip), dt=cfg.physics_dt, max_torque=cfg.max_torque,
            inertia=self.WHEEL_INERTIA)
        self.contacts.set_targets([0.0] * len(self.MOTORS))

    def _build(self, client: int, x: float, y: float, yaw: float) -> int:
        """Create the body in ``client`` and return its id; joints 0..n-1 are the wheels in MOTORS order. A
        positive rate rolls the robot forward. Its contact friction is SlipContacts', not Bullet's."""
        p = bullet.p
        # pybullet capsules lie along z: turn the collision frame so the axis runs along x.
        body_shape = p.createCollisionShape(p.GEOM_CAPSULE, radius=self.BODY_RADIUS, height=self.BODY_LENGTH,
                                            collisionFrameOrientation=p.getQuaternionFromEuler(
                                                (0, 1.5707963267948966, 0)), physicsClientId=client)
        body_visual = p.createVisualShape(p.GEOM_CAPSULE, radius=self.BODY_RADIUS, length=self.BODY_LENGTH,
                                          visualFrameOrientation=p.getQuaternionFromEuler((0, 1.5707963267948966, 0)),
                                          rgbaColor=(0.9, 0.6, 0.1, 1), physicsClientId=client)
        wheel_shape = p.createCollisionShape(p.GEOM_SPHERE, radius=self.WHEEL_RADIUS, physicsClientId=client)
        wheel_visual = p.createVisualShape(p.GEOM_SPHERE, radius=self.WHEEL_RADIUS, rgbaColor=(0.2, 0.2, 0.2, 1),
                                           physicsClientId=client)
        n = len(self.WHEEL_OFFSETS)
        robot = p.createMultiBody(
            baseMass=self.BODY_MASS, baseCollisionShapeIndex=body_shape, baseVisualShapeIndex=body_visual,
            basePosition=(x, y, self.RIDE_HEIGHT), baseOrientation=p.getQuaternionFromEuler((0, 0, yaw)),
            linkMasses=[self.WHEEL_MASS] * n, linkCollisionShapeIndices=[wheel_shape] * n,
            linkVisualShapeIndices=[wheel_visual] * n, linkPositions=list(self.WHEEL_OFFSETS),
            linkOrientations=[(0, 0, 0, 1)] * n, linkInertialFramePositions=[(0, 0, 0)] * n,
            linkInertialFrameOrientations=[(0, 0, 0, 1)] * n, linkParentIndices=[0] * n,
            linkJointTypes=[p.JOINT_REVOLUTE] * n, linkJointAxis=[(0, 1, 0)] * n, physicsClientId=client)
        # Damping is a property of the whole body (pybullet ignores the call when it is given for a link).
        p.changeDynamics(robot, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=client)
        return robot

    def degrade(self, fault) -> None:
        """A defect's physical part (hk_sim.defects.Fault; HEALTHY restores the body): the motors' torque limits,
        the floor's friction and the chassis' mass, each its healthy value times the fault's gain. (A stuck wheel is
        its command held at 0: the motor brakes it.)"""
        contacts, n = self.contacts, len(self.MOTORS)
        contacts.max_torques = [self.max_torque * g for g in fault.torque_gain or (1.0,) * n]
        contacts.floor_mu = contacts.wheel.mu * fault.floor_gain
        if fault.mass_gain != self.mass_gain:
            self.mass_gain = fault.mass_gain
            bullet.p.changeDynamics(self.id, -1, mass=self.BODY_MASS * fault.mass_gain, physicsClientId=self.client)

    def actuate(self, commands: list[float]) -> None:
        """The wheel motors hold their target rates, each within its torque limit, with every contact's friction
        applied before each physics step."""
        p, speed = bullet.p, self.speed
        self.contacts.set_targets([c * speed for c in commands])
        for _ in range(self.substeps):
            self.contacts.apply()
            p.stepSimulation(physicsClientId=self.client)

    def read(self):
        return bullet.p.getJointStates(self.id, self.joints, physicsClientId=self.client)

    def sense(self, states) -> list[float]:
        speed = self.speed
        return [st[1] / speed for st in states]

    @classmethod
    def parts(cls) -> list[Part]:
        diameter, z = 2 * cls.WHEEL_RADIUS, cls.RIDE_HEIGHT
        return [Part("box", (0.0, 0.0, z), (cls.LENGTH, 2 * cls.BODY_RADIUS, 2 * cls.BODY_RADIUS)),
                *(Part("cylinder", (wx, wy, z + wz), (diameter, diameter, 0.1), "limb", "y")
                  for wx, wy, wz in cls.WHEEL_OFFSETS)]

    @classmethod
    def urdf(cls, root, cfg) -> None:
        chassis = ET.SubElement(root, "link", name=CHASSIS)
        along_x = (0.0, math.pi / 2, 0.0)
        half = cls.BODY_LENGTH / 2
        for tag in ("visual", "collision"):             # the capsule: a cylinder and its two end spheres
            shape(chassis, tag, "cylinder", {"radius": cls.BODY_RADIUS, "length": cls.BODY_LENGTH}, rpy=along_x)
            for end in (half, -half):
                shape(chassis, tag, "sphere", {"radius": cls.BODY_RADIUS}, xyz=(end, 0.0, 0.0))
        inertial(chassis, cls.BODY_MASS, capsule_inertia(cls.BODY_MASS, cls.BODY_RADIUS, cls.BODY_LENGTH))
        joint(root, "chassis_mount", "fixed", BASE, CHASSIS, (0.0, 0.0, cls.RIDE_HEIGHT))
        for motor, offset in zip(cls.MOTORS, cls.WHEEL_OFFSETS):
            link = ET.SubElement(root, "link", name=f"wheel_{motor}")
            for tag in ("visual", "collision"):
                shape(link, tag, "sphere", {"radius": cls.WHEEL_RADIUS})
            inertial(link, cls.WHEEL_MASS, (cls.WHEEL_INERTIA,) * 3)
            wheel = joint(root, motor, "continuous", CHASSIS, link.get("name"), offset, axis=(0.0, 1.0, 0.0))
            ET.SubElement(wheel, "limit", effort=num(cfg.max_torque), velocity=num(cfg.wheel_speed))
