"""A wheeled robot in MuJoCo (hk_mujoco.model), as a robot's drivers see it: wheel rates commanded per joint, joint
states and the base's pose and velocity read back, and what it touches. Imports no rclpy."""
from __future__ import annotations

import math
from typing import NamedTuple

import mujoco
import numpy as np

from .model import FOUR_WHEELER, Geometry, ModelParams, mjcf


class Healthy(NamedTuple):
    """The model's values that a fault scales, as built."""
    forces: np.ndarray              # the actuators' force ranges
    kv: np.ndarray                  # their gains and biases (a velocity actuator: kv and -kv)
    bias: np.ndarray
    friction: np.ndarray            # the wheels' and the floor's geoms' sliding friction
    pairs: np.ndarray               # the explicit pairs' (contact slip)
    mass: float                     # the chassis'
    inertia: np.ndarray


def _indices(index: list[int]):
    """A slice where the indices run on one by one (as a model's wheels do: a slice of an array is a view, an
    index list a copy, and this is read every step), else the list."""
    return slice(index[0], index[-1] + 1) if index == list(range(index[0], index[0] + len(index))) else index


class MujocoRobot:
    def __init__(self, params: ModelParams = ModelParams(), geometry: Geometry = FOUR_WHEELER):
        self.model = mujoco.MjModel.from_xml_string(mjcf(params, geometry))
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.joints = geometry.joints
        self.qpos = _indices([m.joint(j).qposadr[0] for j in self.joints])
        self.qvel = _indices([m.joint(j).dofadr[0] for j in self.joints])
        self.actuator = {j: m.actuator(j.removesuffix("_joint") + "_motor").id for j in self.joints}
        self.actuators = _indices([self.actuator[j] for j in self.joints])
        self.base = m.body("base_link").id
        self.free = m.joint("base").dofadr[0]
        self.ride_height = geometry.ride_height
        # The healthy values a fault scales (degrade): force limits, the wheels' and floor's friction (the geoms',
        # and the explicit wheel-floor pairs' of contact slip), the mass.
        wheel_bodies = {m.joint(j).bodyid[0] for j in self.joints}
        self.robot_geoms = {g for g in range(m.ngeom) if m.geom_bodyid[g] == self.base or m.geom_bodyid[g] in
                            wheel_bodies}
        self.floor = m.geom("floor").id
        self.gripping = [g for g in range(m.ngeom) if m.geom_bodyid[g] in wheel_bodies or g == self.floor]
        self.healthy = Healthy(m.actuator_forcerange.copy(), m.actuator_gainprm[:, 0].copy(),
                               m.actuator_biasprm[:, 2].copy(), m.geom_friction[self.gripping, 0].copy(),
                               m.pair_friction[:, :2].copy(), float(m.body_mass[self.base]),
                               m.body_inertia[self.base].copy())
        mujoco.mj_forward(m, self.data)

    def reset(self, x: float = 0.0, y: float = 0.0, yaw: float = 0.0) -> None:
        """At rest at (x, y) with heading ``yaw``, every wheel's command zero."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[0:7] = (x, y, self.ride_height, math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        mujoco.mj_forward(self.model, self.data)

    def degrade(self, gains) -> None:
        """A fault's physics (hk_mujoco.faults.Gains; HEALTHY restores them): each wheel actuator's force limit
        (and above 1, a brake, its gain kv too: a velocity actuator resists kv times the rate, so a brake held only
        by the limit would let a dragged wheel turn), the wheels' and the floor's sliding friction (a contact takes
        the larger of its geoms', so the wheels' on the floor scales with them; with contact slip, the wheel-floor
        pairs' friction) and the chassis' mass and inertia, each its healthy value times the gain."""
        m, (forces, kv, bias, friction, pairs, mass, inertia) = self.model, self.healthy
        m.actuator_forcerange[:], m.actuator_gainprm[:, 0], m.actuator_biasprm[:, 2] = forces, kv, bias
        for joint, gain in gains.force.items():
            a = self.actuator[joint]
            m.actuator_forcerange[a] = forces[a] * gain
            if gain > 1.0:
                m.actuator_gainprm[a, 0], m.actuator_biasprm[a, 2] = kv[a] * gain, bias[a] * gain
        m.geom_friction[self.gripping, 0] = friction * gains.friction
        m.pair_friction[:, :2] = pairs * gains.friction
        m.body_mass[self.base], m.body_inertia[self.base] = mass * gains.mass, inertia * gains.mass

    @property
    def time(self) -> float:
        return float(self.data.time)

    def command(self, rates: dict[str, float]) -> None:
        """Target wheel rates in rad/s by joint name (the joints not named keep theirs)."""
        for joint, rate in rates.items():
            self.data.ctrl[self.actuator[joint]] = rate

    def command_all(self, rates) -> None:
        """Target wheel rates in rad/s, one per joint in ``joints`` order."""
        self.data.ctrl[self.actuators] = rates

    def step(self, n: int = 1) -> None:
        mujoco.mj_step(self.model, self.data, nstep=n)

    def joint_states(self) -> tuple[list[float], list[float], list[float]]:
        """Position (rad), velocity (rad/s) and actuator torque (N m) of each wheel joint, in ``joints`` order."""
        d = self.data
        return d.qpos[self.qpos].tolist(), d.qvel[self.qvel].tolist(), d.actuator_force[self.actuators].tolist()

    def base_pose(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The base's position (m) and orientation (quaternion x, y, z, w) in the world, and its linear (m/s) and
        angular (rad/s) velocity in its own frame, as nav_msgs/Odometry carries them."""
        d = self.data
        w, x, y, z = d.xquat[self.base]
        rotation = d.xmat[self.base].reshape(3, 3)                # body to world
        qvel = d.qvel[self.free:self.free + 6]                     # a free joint: linear in the world, angular local
        return d.xpos[self.base].copy(), np.array([x, y, z, w]), rotation.T @ qvel[:3], qvel[3:].copy()

    def planar(self) -> tuple[float, float, float, float, float, float]:
        """x, y (m), yaw (rad), vx, vy (m/s) and the yaw rate (rad/s), all in the world's frame. (Each array read
        once into floats: this runs every control step, and numpy's indexing of a few numbers costs more than
        the arithmetic.)"""
        d, b = self.data, self.base
        w, qx, qy, qz = d.xquat[b].tolist()
        vx, vy, _, ax, ay, az = d.qvel[self.free:self.free + 6].tolist()      # linear in the world, angular local
        _, _, _, _, _, _, m6, m7, m8 = d.xmat[b].tolist()                       # body to world, row-major
        x, y, _ = d.xpos[b].tolist()
        yaw = math.atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        return x, y, yaw, vx, vy, m6 * ax + m7 * ay + m8 * az

    def touching(self) -> bool:
        """Whether the robot touches anything but the floor (a wall, an obstacle)."""
        d, robot, floor = self.data, self.robot_geoms, self.floor
        n = d.ncon
        return n > 0 and any((a in robot) != (b in robot) and floor != a and floor != b
                             for a, b in d.contact.geom[:n].tolist())
