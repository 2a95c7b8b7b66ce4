"""Wheel motors and contact friction as the authors' simulator has them (LpzRobots on ODE). Imports no rclpy.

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
A wheel's several contact points against one body (Bullet may report more than one) make one contact, as in ODE's
sphere-plane collision: one friction force per wheel, not one per point.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .bullet import p
from .robot import WHEEL_MASS, WHEEL_RADIUS

WHEEL_INERTIA = 0.4 * WHEEL_MASS * WHEEL_RADIUS ** 2    # solid sphere, as Bullet computes it for the wheel links
_SQRT1_2 = math.sqrt(0.5)


@dataclass(frozen=True)
class Surface:
    """Friction coefficient and slip (m/s per N) of the contacts of one robot part."""
    mu: float
    slip: float     # > 0

    def __post_init__(self):
        if not (self.mu >= 0 and self.slip > 0):
            raise ValueError(f"a contact needs mu >= 0 and slip > 0, got {self.mu}, {self.slip}")


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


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
    """One contact per (robot link, other body, other link): normal forces summed, point and normal weighted by
    them. Returns (link, point, normal, normal force) tuples."""
    groups: dict = {}
    for cp in contacts:
        fn = cp[9]
        if fn <= 0.0:
            continue
        key = (cp[3], cp[2], cp[4])
        g = groups.get(key)
        pt, n = cp[5], cp[7]
        if g is None:
            groups[key] = [fn, fn * pt[0], fn * pt[1], fn * pt[2], fn * n[0], fn * n[1], fn * n[2]]
        else:
            g[0] += fn
            g[1] += fn * pt[0]; g[2] += fn * pt[1]; g[3] += fn * pt[2]                     # noqa: E702
            g[4] += fn * n[0]; g[5] += fn * n[1]; g[6] += fn * n[2]                        # noqa: E702
    merged = []
    for (link, _, _), (fn, px, py, pz, nx, ny, nz) in groups.items():
        length = math.sqrt(nx * nx + ny * ny + nz * nz)
        merged.append((link, (px / fn, py / fn, pz / fn), (nx / length, ny / length, nz / length), fn))
    return merged


def _clip(value: float, cap: float) -> float:
    return cap if value > cap else -cap if value < -cap else value


def solve_wheel(v1: float, v2: float, g1: float, g2: float, rate_change: float, k: float, cap: float,
                max_torque: float, dt: float, inertia: float = WHEEL_INERTIA) -> tuple[float, float, float]:
    """Friction (F1, F2) and motor torque of one wheel contact for one physics step.

    v1, v2: the contact point's velocity along the two friction directions before the step; g1, g2: how fast it
    moves along them per rad/s of wheel spin; rate_change: target rate - rate. Both friction components are capped
    at ``cap`` (mu N) and the torque at ``max_torque``; the solve is exact for this piecewise-linear problem.
    """
    f1 = _clip(-(v1 + rate_change * g1) / k, cap)
    f2 = _clip(-(v2 + rate_change * g2) / k, cap)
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
            f1 = _clip(n1, cap)
        if free2:
            f2 = _clip(n2, cap)
        if not (over1 or over2):
            break
        free1, free2 = free1 and not over1, free2 and not over2
    return f1, f2, torque


class SlipContacts:
    """Applies the friction of every contact of ``robot`` before a physics step. Joints 0..n-1 are wheels whose
    axle is the body's y axis, driven by velocity motors limited to ``max_torque``; the base (-1) is the chassis."""

    def __init__(self, client: int, robot: int, wheels: int, wheel: Surface, body: Surface, dt: float,
                 max_torque: float):
        self.client, self.robot, self.wheels = client, robot, wheels
        self.wheel, self.body, self.dt, self.max_torque = wheel, body, dt, max_torque
        self._joints = list(range(wheels))
        for link in range(-1, wheels):
            p.changeDynamics(robot, link, lateralFriction=0.0, rollingFriction=0.0, spinningFriction=0.0,
                             anisotropicFriction=(1.0, 1.0, 1.0), physicsClientId=client)

    def set_targets(self, rates) -> None:
        """Wheel target rates in rad/s for the velocity motors (they hold until the next call)."""
        self.targets = list(rates)
        p.setJointMotorControlArray(self.robot, self._joints, p.VELOCITY_CONTROL, targetVelocities=self.targets,
                                    forces=[self.max_torque] * self.wheels, physicsClientId=self.client)

    def apply(self) -> None:
        """Apply the tangential contact forces for the next physics step."""
        c, robot, dt = self.client, self.robot, self.dt
        contacts = p.getContactPoints(bodyA=robot, physicsClientId=c)
        if not contacts:
            return
        base_pos, orn = p.getBasePositionAndOrientation(robot, physicsClientId=c)
        base_v, base_w = p.getBaseVelocity(robot, physicsClientId=c)
        links = p.getLinkStates(robot, self._joints, computeLinkVelocity=1, computeForwardKinematics=1,
                                 physicsClientId=c)        # without forward kinematics the velocities are stale
        rates = p.getJointStates(robot, self._joints, physicsClientId=c)
        m = p.getMatrixFromQuaternion(orn)
        axle = (m[1], m[4], m[7])                               # the body's y axis in the world
        for link, point, n, normal_force in _merged(contacts):
            if link >= 0:
                centre, v, w, surface = links[link][0], links[link][6], links[link][7], self.wheel
            else:
                centre, v, w, surface = base_pos, base_v, base_w, self.body
            d = (point[0] - centre[0], point[1] - centre[1], point[2] - centre[2])
            wd = _cross(w, d)
            vp = (v[0] + wd[0], v[1] + wd[1], v[2] + wd[2])
            t1, t2 = friction_directions(n)
            v1, v2 = _dot(vp, t1), _dot(vp, t2)
            k, cap = surface.slip, surface.mu * normal_force
            if link >= 0:
                g = _cross(axle, d)                             # contact point velocity per rad/s of spin
                f1, f2, _ = solve_wheel(v1, v2, _dot(g, t1), _dot(g, t2), self.targets[link] - rates[link][1],
                                        k, cap, self.max_torque, dt)
            else:
                f1, f2 = _clip(-v1 / k, cap), _clip(-v2 / k, cap)
            force = (f1 * t1[0] + f2 * t2[0], f1 * t1[1] + f2 * t2[1], f1 * t1[2] + f2 * t2[2])
            p.applyExternalForce(robot, link, force, point, p.WORLD_FRAME, physicsClientId=c)
