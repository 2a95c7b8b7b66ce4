"""The four-wheeled robot in MuJoCo, as a robot's drivers see it: wheel rates commanded per joint, joint states
and the base's pose and velocity read back. Imports no rclpy."""
from __future__ import annotations

import mujoco
import numpy as np

from .model import WHEELS, ModelParams, mjcf


class MujocoRobot:
    def __init__(self, params: ModelParams = ModelParams()):
        self.model = mujoco.MjModel.from_xml_string(mjcf(params))
        self.data = mujoco.MjData(self.model)
        self.joints = tuple(WHEELS)
        self.qpos = [self.model.joint(j).qposadr[0] for j in self.joints]
        self.qvel = [self.model.joint(j).dofadr[0] for j in self.joints]
        self.actuator = {j: self.model.actuator(j.removesuffix("_joint") + "_motor").id for j in self.joints}
        self.base = self.model.body("base_link").id
        self.free = self.model.joint("base").dofadr[0]
        # The healthy values a fault scales (degrade): force limits, the wheels' and floor's friction, the mass.
        wheel_bodies = {self.model.joint(j).bodyid[0] for j in self.joints}
        self.gripping = [g for g in range(self.model.ngeom) if self.model.geom_bodyid[g] in wheel_bodies
                         or self.model.geom(g).name == "floor"]
        m = self.model
        self.healthy = (m.actuator_forcerange.copy(), m.geom_friction[self.gripping, 0].copy(),
                        float(m.body_mass[self.base]), m.body_inertia[self.base].copy())
        mujoco.mj_forward(self.model, self.data)

    def degrade(self, gains) -> None:
        """A fault's physics (hk_mujoco.faults.Gains; HEALTHY restores them): each wheel actuator's force limit,
        the wheels' and the floor's sliding friction (a contact takes the larger of its geoms', so the wheels' on
        the floor scales with them) and the chassis' mass and inertia, each its healthy value times the gain."""
        m, (forces, friction, mass, inertia) = self.model, self.healthy
        m.actuator_forcerange[:] = forces
        for joint, gain in gains.force.items():
            m.actuator_forcerange[self.actuator[joint]] = forces[self.actuator[joint]] * gain
        m.geom_friction[self.gripping, 0] = friction * gains.friction
        m.body_mass[self.base], m.body_inertia[self.base] = mass * gains.mass, inertia * gains.mass

    @property
    def time(self) -> float:
        return float(self.data.time)

    def command(self, rates: dict[str, float]) -> None:
        """Target wheel rates in rad/s by joint name (the joints not named keep theirs)."""
        for joint, rate in rates.items():
            self.data.ctrl[self.actuator[joint]] = rate

    def step(self, n: int = 1) -> None:
        mujoco.mj_step(self.model, self.data, nstep=n)

    def joint_states(self) -> tuple[list[float], list[float], list[float]]:
        """Position (rad), velocity (rad/s) and actuator torque (N m) of each wheel joint, in ``joints`` order."""
        d = self.data
        torque = [float(d.actuator_force[self.actuator[j]]) for j in self.joints]
        return [float(d.qpos[i]) for i in self.qpos], [float(d.qvel[i]) for i in self.qvel], torque

    def base_pose(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The base's position (m) and orientation (quaternion x, y, z, w) in the world, and its linear (m/s) and
        angular (rad/s) velocity in its own frame, as nav_msgs/Odometry carries them."""
        d = self.data
        w, x, y, z = d.xquat[self.base]
        rotation = d.xmat[self.base].reshape(3, 3)                # body to world
        qvel = d.qvel[self.free:self.free + 6]                     # a free joint: linear in the world, angular local
        return d.xpos[self.base].copy(), np.array([x, y, z, w]), rotation.T @ qvel[:3], qvel[3:].copy()
