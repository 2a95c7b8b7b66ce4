"""The simulator core: a robot (the Nimm4, or the body the `robot` key names: hk_sim.bodies) in the arena,
stepped by motor commands. Imports no rclpy.

``reset(seed)`` and ``step(commands)`` are the whole API; the batch runner and the ROS node both use it, so they
produce the same observations for the same seed and commands. The step is hk_sim.core's, as the MuJoCo engine's
is (hk_sim.mujoco_world): this world gives what it does in pybullet.
"""
from __future__ import annotations

import math
import os

import numpy as np

from .arena import build_arena
from .bodies import body_class
from .bullet import p
from .config import SimConfig
from .core import CommandError, Observation, SimulatorCore, check_commands  # noqa: F401  (the world's API)
from .defects import fault


class Simulator(SimulatorCore):
    """pybullet world of one robot. DIRECT (headless) by default; ``gui=True`` needs a display."""

    def __init__(self, cfg: SimConfig | None = None, goals=(), gui: bool = False):
        self.cfg = cfg or SimConfig()
        self.goals = list(goals)           # (x, y) of each goal marker (visual only)
        if gui and not os.environ.get("DISPLAY"):
            raise RuntimeError("the pybullet GUI needs a display (DISPLAY is not set); run headless instead")
        self.client = p.connect(p.GUI if gui else p.DIRECT)
        self.body_class = body_class(self.cfg.robot)
        self.motors = self.body_class.MOTORS
        self.fault = fault(self.cfg.defect, self.cfg.defect_motor, self.cfg.defect_strength, self.motors)
        self.body = None
        self.robot = self.ground = -1

    # -- episode -----------------------------------------------------------------------------------------------
    def reset(self, seed: int) -> Observation:
        """Rebuild the world from scratch (so every episode starts from the same state) and seed the noise."""
        c, cfg = self.client, self.cfg
        p.resetSimulation(physicsClientId=c)
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setPhysicsEngineParameter(fixedTimeStep=cfg.physics_dt, numSubSteps=0,
                                    contactBreakingThreshold=self.body_class.CONTACT_BREAKING_THRESHOLD,
                                    physicsClientId=c)
        self.ground = build_arena(c, cfg, self.goals)
        self.body = self.body_class(c, cfg)
        self.robot = self.body.id
        return self._started(seed)

    def close(self) -> None:
        if self.client >= 0 and p.isConnected(self.client):
            p.disconnect(self.client)
        self.client = -1

    # -- the engine's part of the step (hk_sim.core) ------------------------------------------------------------
    def _actuate(self, commands) -> None:
        self.body.actuate(commands)

    def _degrade(self, fault) -> None:
        self.body.degrade(fault)

    def _observe(self, defect: bool) -> Observation:
        c = self.client
        states = self.body.read()
        wheel = self._sensed(self.body.sense(states), defect)
        (x, y, _), orn = p.getBasePositionAndOrientation(self.robot, physicsClientId=c)
        (vx, vy, _), (_, _, wz) = p.getBaseVelocity(self.robot, physicsClientId=c)
        yaw = math.atan2(2.0 * (orn[3] * orn[2] + orn[0] * orn[1]), 1.0 - 2.0 * (orn[1] ** 2 + orn[2] ** 2))
        ground = self.ground
        contact = any(cp[2] != ground for cp in p.getContactPoints(self.robot, physicsClientId=c))
        joints = (tuple(st[0] for st in states), tuple(st[1] for st in states), tuple(st[3] for st in states))
        return Observation(self.step_count, self.time, wheel, np.array([x, y, yaw]), np.array([vx, vy, wz]),
                           contact, defect, joints)
