"""The simulator core: a robot (the Nimm4, or the body the `robot` key names: hk_sim.bodies) in the arena,
stepped by motor commands. Imports no rclpy.

``reset(seed)`` and ``step(commands)`` are the whole API; the batch runner and the ROS node both use it, so they
produce the same observations for the same seed and commands.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from .arena import build_arena
from .bodies import body_class
from .bullet import p
from .config import SimConfig
from .defects import HEALTHY, fault
from .noise import ColouredNoise


class CommandError(ValueError):
    """A motor command vector has the wrong length or non-finite entries."""


@dataclass(frozen=True)
class Observation:
    """What the robot senses after a control step (``step`` counts control steps since reset)."""
    step: int
    time: float              # simulated time in s
    wheel: np.ndarray        # x^R: one sensor per motor (Nimm4: wheel rate / wheel_speed; hexapod: joint angle /
                             # its range), with noise and the defect applied
    pose: np.ndarray         # x, y in m, yaw in rad (world frame, exact)
    velocity: np.ndarray     # vx, vy in m/s (world frame), yaw rate in rad/s (exact)
    contact: bool            # the robot touches a wall or an obstacle
    defect: bool             # the defect is in force
    joints: tuple = ((), (), ())    # each motor's joint position (rad), velocity (rad/s) and motor torque (N m):
                                    # the truth, before the defect and the noise

    def pose_values(self) -> list[float]:
        """The entries of the pose topic after its step: time, x, y, yaw, vx, vy, yaw rate, contact, defect."""
        return [self.time, *self.pose, *self.velocity, float(self.contact), float(self.defect)]


def check_commands(commands, motors) -> list[float]:
    """The commands, one per motor (named ``motors``), as floats clipped to [-1, 1]; CommandError if malformed.
    (Plain floats: this runs at every control step and numpy costs more than it saves on a few numbers.)"""
    n = len(motors)
    try:
        values = [float(v) for v in commands]
    except (TypeError, ValueError):
        raise CommandError(f"expected {n} numeric motor commands, got {commands!r}") from None
    if len(values) != n:
        raise CommandError(f"expected {n} motor commands ({', '.join(motors)}), got {len(values)}")
    if not all(map(math.isfinite, values)):
        raise CommandError(f"motor commands must be finite, got {values}")
    return [min(1.0, max(-1.0, v)) for v in values]


class Simulator:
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
        self._degraded = False
        self.body = None
        self.robot = self.ground = -1
        self.step_count = 0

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
        self.noise = ColouredNoise(len(self.motors), cfg.noise_strength, cfg.noise_tau, np.random.default_rng(seed))
        self.step_count = 0
        self._degraded = False
        return self._observe(self._defect_active())

    def step(self, commands) -> Observation:
        """Apply motor commands in [-1, 1] (clipped; in the body's motor order, Nimm4: FL, FR, RL, RR) for one
        control step. From defect_time the defect acts (hk_sim.defects): on the commands, the readings, the
        noise, and once, as it starts, on the body."""
        if self.body is None:
            raise RuntimeError("Simulator.step: reset(seed) it first")
        cmd = check_commands(commands, self.motors)
        defect = self._defect_active()
        if defect != self._degraded:            # the body as the defect leaves it, or (defect_time moved) back
            self.body.degrade(self.fault if defect else HEALTHY)
            self._degraded = defect
        self.body.actuate([c * g for c, g in zip(cmd, self.fault.command_gain)] if defect else cmd)
        self.step_count += 1
        return self._observe(defect)

    @property
    def time(self) -> float:
        return self.step_count * self.cfg.control_dt

    def close(self) -> None:
        if self.client >= 0 and p.isConnected(self.client):
            p.disconnect(self.client)
        self.client = -1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- internals ---------------------------------------------------------------------------------------------
    def _defect_active(self) -> bool:
        return 0.0 <= self.cfg.defect_time <= self.time + 1e-9

    def _observe(self, defect: bool) -> Observation:
        c = self.client
        states = self.body.read()
        sensed = self.body.sense(states)
        wheel = np.array([v * g for v, g in zip(sensed, self.fault.reading_gain)] if defect else sensed)
        wheel += self.noise.sample() * self.fault.noise_gain if defect else self.noise.sample()
        (x, y, _), orn = p.getBasePositionAndOrientation(self.robot, physicsClientId=c)
        (vx, vy, _), (_, _, wz) = p.getBaseVelocity(self.robot, physicsClientId=c)
        yaw = math.atan2(2.0 * (orn[3] * orn[2] + orn[0] * orn[1]), 1.0 - 2.0 * (orn[1] ** 2 + orn[2] ** 2))
        ground = self.ground
        contact = any(cp[2] != ground for cp in p.getContactPoints(self.robot, physicsClientId=c))
        joints = (tuple(st[0] for st in states), tuple(st[1] for st in states), tuple(st[3] for st in states))
        return Observation(self.step_count, self.time, wheel, np.array([x, y, yaw]), np.array([vx, vy, wz]),
                           contact, defect, joints)
