"""Contact friction of the robot as in the authors' simulator: ODE's force-dependent slip (FDS). Imports no rclpy.

LpzRobots gives every contact a friction coefficient mu = roughness_1 * roughness_2 and a slip k = slip_1 + slip_2
(reference section 2); ODE then lets the surfaces slide past each other at a speed proportional to the tangential
force, v = k F, up to mu times the normal force. There is no stiction: a robot pressed against a wall at an angle
yields and slides, and a skid-steered robot turns on soft, viscous sideways slip. Bullet's own friction is Coulomb
with stiction, and its anisotropic friction cannot make the sideways direction slippery without also losing grip
along the rolling direction, so the robot's Bullet friction is switched off and this model applies the tangential
contact forces instead (Bullet still supplies the normal forces).

Each force is solved semi-implicitly from the contact point's velocity, v_new = -k F with v_new the velocity after
the physics step, so it is stable at the 0.01 s step for any k > 0. Along the rolling direction of a wheel the
solve includes the wheel's spin inertia and its motor torque, as ODE solves contact and motor together.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import pybullet as p

from .robot import WHEEL_MASS, WHEEL_RADIUS

WHEEL_INERTIA = 0.4 * WHEEL_MASS * WHEEL_RADIUS ** 2    # solid sphere
MASS_SHARE = 3.0          # kg: the robot's mass carried by one of four contacts (a lower bound keeps it stable)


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


class SlipFriction:
    """Applies FDS friction to every contact of ``robot`` before a physics step. Joints 0..n-1 are wheels whose
    axle is the body's y axis; the base (-1) is the chassis."""

    def __init__(self, client: int, robot: int, wheels: int, wheel: Surface, body: Surface, dt: float):
        self.client, self.robot, self.wheels = client, robot, wheels
        self.wheel, self.body, self.dt = wheel, body, dt
        for link in range(-1, wheels):
            p.changeDynamics(robot, link, lateralFriction=0.0, rollingFriction=0.0, spinningFriction=0.0,
                             anisotropicFriction=(1.0, 1.0, 1.0), physicsClientId=client)

    def apply(self, torques) -> None:
        c, robot, dt = self.client, self.robot, self.dt
        contacts = p.getContactPoints(bodyA=robot, physicsClientId=c)
        if not contacts:
            return
        base_pos, orn = p.getBasePositionAndOrientation(robot, physicsClientId=c)
        base_v, base_w = p.getBaseVelocity(robot, physicsClientId=c)
        links = p.getLinkStates(robot, range(self.wheels), computeLinkVelocity=1, physicsClientId=c)
        m = p.getMatrixFromQuaternion(orn)
        axle = (m[1], m[4], m[7])                               # the body's y axis in the world
        for cp in contacts:
            link, point, n, normal_force = cp[3], cp[5], cp[7], cp[9]
            if normal_force <= 0.0:
                continue
            if link >= 0:
                centre, v, w, surface = links[link][0], links[link][6], links[link][7], self.wheel
            else:
                centre, v, w, surface = base_pos, base_v, base_w, self.body
            d = (point[0] - centre[0], point[1] - centre[1], point[2] - centre[2])
            wd = _cross(w, d)
            vp = (v[0] + wd[0], v[1] + wd[1], v[2] + wd[2])
            vn = _dot(vp, n)
            vt = (vp[0] - vn * n[0], vp[1] - vn * n[1], vp[2] - vn * n[2])
            k = surface.slip
            free = k + dt / MASS_SHARE                          # slip per N when only the body yields
            force = [-x / free for x in vt]
            if link >= 0:
                # Along g = axle x d the wheel's spin moves the contact point: solve it with the spin inertia and
                # the motor torque (I dw/dt = tau + F.g).
                g = _cross(axle, d)
                gg = _dot(g, g)
                if gg > 1e-12:
                    gl = math.sqrt(gg)
                    u = (g[0] / gl, g[1] / gl, g[2] / gl)
                    vu = _dot(vt, u)
                    vu_new = (vu + dt * gl * torques[link] / WHEEL_INERTIA) / (
                        1.0 + dt * (gg / WHEEL_INERTIA + 1.0 / MASS_SHARE) / k)
                    force = [f + (vu / free - vu_new / k) * ui for f, ui in zip(force, u)]
            size = math.sqrt(_dot(force, force))
            cap = surface.mu * normal_force
            if size > cap:
                force = [f * cap / size for f in force]
            p.applyExternalForce(robot, link, force, point, p.WORLD_FRAME, physicsClientId=c)
