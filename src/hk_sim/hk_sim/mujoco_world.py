"""The simulator core in MuJoCo: a wheeled body (hk_sim.bodies: the Nimm4, the Nimm2) in the arena, stepped by
motor commands, with the same API and observations as the pybullet world (hk_sim.world). Imports no rclpy.

The body's model is built by hk_mujoco.model from the body's own dimensions and masses, as the MuJoCo robot's is:
one source for both. Its motors are MuJoCo velocity actuators with the body's torque limit; the contact is the
`contact` key's (hk_mujoco.model: slip or mujoco). The defects act as in the pybullet world: on commands,
readings and noise here, and their physical parts in MuJoCo's terms (hk_mujoco.robot.MujocoRobot.degrade): a
motor's torque limit (a seized wheel: a brake of 20 times it, its command held at zero), the wheels' friction on
the floor, the chassis' mass.
"""
from __future__ import annotations

import numpy as np

from hk_common.config import ConfigError
from hk_mujoco.faults import Gains
from hk_mujoco.model import Geometry, ModelParams, Wheel
from hk_mujoco.robot import MujocoRobot

from .bodies import body_class
from .bodies.wheels import WheeledBody
from .core import Observation, SimulatorCore
from .defects import HEALTHY, fault


def geometry(body: type) -> Geometry:
    """The MuJoCo model's geometry of a wheeled body of hk_sim.bodies: its joints named after its motors."""
    if not issubclass(body, WheeledBody):
        raise ConfigError(f"'engine' = 'mujoco' builds the wheeled bodies, not the {body.__name__}: run it on "
                          f"pybullet")
    return Geometry(tuple(Wheel(m, *offset) for m, offset in zip(body.MOTORS, body.WHEEL_OFFSETS)),
                    body.BODY_RADIUS, body.BODY_LENGTH, body.BODY_MASS, body.WHEEL_RADIUS, body.WHEEL_MASS,
                    body.RIDE_HEIGHT)


def model_params(cfg) -> ModelParams:
    """The MuJoCo model's parameters from a SimConfig: the arena and its boxes, the physics step, the motors, the
    contact (slip: the wheels' friction on the floor as the pybullet world's, roughness times roughness)."""
    return ModelParams(arena_size=cfg.arena_size, wall_height=cfg.wall_height, wall_thickness=cfg.wall_thickness,
                       timestep=cfg.physics_dt, max_torque=cfg.max_torque, contact=cfg.contact,
                       wheel_friction=cfg.mujoco_wheel_friction, floor_friction=cfg.mujoco_floor_friction,
                       slip_mu=cfg.wheel_roughness * cfg.surface_roughness, slip_damping=cfg.mujoco_slip_damping,
                       obstacles=tuple(cfg.boxes[4:]))


class MujocoSimulator(SimulatorCore):
    """MuJoCo world of one wheeled robot (no window: ``gui`` is refused)."""

    def __init__(self, cfg, goals=(), gui: bool = False):
        if gui:
            raise RuntimeError("the MuJoCo engine opens no window: watch a run with --foxglove or render it with "
                               "--video")
        self.cfg = cfg
        self.goals = list(goals)           # (drawn by the views; the model needs none)
        self.body_class = body_class(cfg.robot)
        self.motors = self.body_class.MOTORS
        self.robot = MujocoRobot(model_params(cfg), geometry(self.body_class))
        self.fault = fault(cfg.defect, cfg.defect_motor, cfg.defect_strength, self.motors)

    def reset(self, seed: int) -> Observation:
        """The robot at rest at the start, every fault undone, and the noise seeded."""
        cfg = self.cfg
        self.robot.reset(cfg.start_x, cfg.start_y, cfg.start_yaw)
        self._degrade(HEALTHY)
        return self._started(seed)

    def close(self) -> None:
        pass                                # (MuJoCo's model and data are freed with the object)

    # -- the engine's part of the step (hk_sim.core) ------------------------------------------------------------
    def _actuate(self, commands) -> None:
        speed = self.cfg.wheel_speed
        self.robot.command_all([c * speed for c in commands])
        self.robot.step(self.cfg.substeps)

    def _degrade(self, fault) -> None:
        self.robot.degrade(self._gains(fault))

    def _gains(self, f) -> Gains:
        """A fault's physical part (hk_sim.defects.Fault) in the MuJoCo robot's terms."""
        force = dict(zip(self.robot.joints, f.torque_gain)) if f.torque_gain else {}
        return Gains({}, {}, force, friction=f.floor_gain, mass=f.mass_gain)

    def _observe(self, defect: bool) -> Observation:
        positions, rates, torques = self.robot.joint_states()
        speed = self.cfg.wheel_speed
        wheel = self._sensed([r / speed for r in rates], defect)
        x, y, yaw, vx, vy, wz = self.robot.planar()
        return Observation(self.step_count, self.time, wheel, np.array([x, y, yaw]), np.array([vx, vy, wz]),
                           self.robot.touching(), defect, (tuple(positions), tuple(rates), tuple(torques)))
