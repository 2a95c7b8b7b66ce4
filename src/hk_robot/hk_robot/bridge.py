"""What the robot bridge computes, without ROS: a robot's joint states and pose turned into the graph's x^R and
pose, the graph's motor commands into wheel rates for the robot's command interface, and the limits a real robot
needs on them. Imports no rclpy.

Units: a motor command y^R in [-1, 1] and a wheel reading x^R are wheel rates divided by ``max_wheel_rate``
(rad/s), with each joint's sign applied, as the simulated bodies sense and drive their wheels. The defect, from its
time on, scales or inverts the chosen motors' commands and readings, where swapped wiring or a faulty encoder would
(hk_sim.defects; the defects of the robot's physics are the robot's own).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hk_common.config import ConfigError
from hk_sim.defects import DEFECTS, Fault, fault


class BadInput(ValueError):
    """A message from the robot that cannot be used (a NaN, a wrong length, an unknown or missing joint, a pose in
    another frame); the message says which."""


class Wheels:
    """The wheel joints of the robot with their signs, the motor that drives each (a motor may drive several: a
    skid-steer's side), and the rate a command of 1 means."""

    def __init__(self, joints, signs, max_rate: float, ignored=(), motor_of=None):
        self.joints = tuple(joints)
        self.signs = np.asarray(signs if len(signs) else [1.0] * len(self.joints), dtype=float)
        self.max_rate = float(max_rate)
        self.motor_of = np.arange(len(self.joints)) if motor_of is None else np.asarray(motor_of, dtype=int)
        self.per_motor = np.bincount(self.motor_of)           # joints per motor
        self.known = set(self.joints) | set(ignored)

    @classmethod
    def of(cls, p) -> "Wheels":
        """The wheels that BridgeParams ``p`` describe."""
        motor_of = [p.motors.index(m) for m in p.joint_motors] if p.joint_motors else None
        return cls(p.joints, p.signs, p.max_wheel_rate, p.ignored_joints, motor_of)

    def reading(self, names, velocities) -> np.ndarray:
        """x^R per motor from a JointState's names and velocities (any order, other joints ignored if declared):
        the mean of its joints' rates."""
        if len(names) != len(velocities):
            raise BadInput(f"{len(names)} joint names but {len(velocities)} velocities")
        unknown = sorted(set(names) - self.known)
        if unknown:
            raise BadInput(f"unknown joint(s) {unknown} (wheel joints: {list(self.joints)}; others go in "
                           f"ignored_joints)")
        rate = dict(zip(names, velocities))
        missing = [j for j in self.joints if j not in rate]
        if missing:
            raise BadInput(f"no velocity of joint(s) {missing}")
        out = np.array([rate[j] for j in self.joints], dtype=float)
        if not np.all(np.isfinite(out)):
            raise BadInput(f"a velocity that is not a number: {dict(zip(self.joints, out.tolist()))}")
        return np.bincount(self.motor_of, self.signs * out) / self.per_motor / self.max_rate

    def rates(self, command) -> np.ndarray:
        """The wheel rates in rad/s, per joint in ``joints``' order, that motor commands ``command`` ask for."""
        return self.signs * np.asarray(command, dtype=float)[self.motor_of] * self.max_rate


def bridge_fault(cfg) -> Fault:
    """The defect of ``cfg`` (a SimConfig) as the bridge makes it: on what it forwards, each motor's command and
    reading times a gain. A defect with more to it (a brake, a torque, the floor, the body, the noise) belongs to the
    robot itself (hk_mujoco has them all): ConfigError naming it."""
    forwarded = [n for n, d in DEFECTS.items() if not d.physical and d.where in ("motor", "encoder")]
    if cfg.defect not in forwarded:
        raise ConfigError(f"'defect' = {cfg.defect!r} is not in what the bridge forwards: it can give "
                          f"{', '.join(forwarded)}; give this one to the robot (hk_mujoco's 'defect' parameter)")
    return fault(cfg.defect, cfg.defect_motor, cfg.defect_strength, cfg.motors)


def with_gains(values, gains, on: bool) -> np.ndarray:
    """``values`` times ``gains`` (a motor each) while the defect is ``on``."""
    out = np.array(values, dtype=float)
    return out * np.asarray(gains) if on else out


class Limiter:
    """Wheel rates held within +-max_rate and changed by at most max_accel rad/s per s from the last ones sent."""

    def __init__(self, n: int, max_rate: float, max_accel: float):
        self.max_rate, self.max_accel = max_rate, max_accel
        self.last = np.zeros(n)

    def __call__(self, rates, dt: float) -> np.ndarray:
        target = np.clip(np.asarray(rates, dtype=float), -self.max_rate, self.max_rate)
        step = self.max_accel * max(dt, 0.0)
        self.last = self.last + np.clip(target - self.last, -step, step)
        return self.last.copy()

    def stop(self) -> np.ndarray:
        """Zero, at once: stopping is not limited."""
        self.last = np.zeros_like(self.last)
        return self.last.copy()


def forward_values(rates, joints, order) -> list[float]:
    """A forward_command_controller's data: the rates of ``joints`` in the controller's ``order``."""
    by_joint = dict(zip(joints, rates))
    return [float(by_joint[j]) for j in order]


def twist(rates, motors, radius: float, separation: float) -> tuple[float, float]:
    """(linear x in m/s, angular z in rad/s) of a differential drive whose wheels turn at ``rates`` (rad/s), each
    driven by the motor of ``motors`` (names ending in l or r: the side): each side at the mean of its wheels."""
    left = np.mean([r for r, m in zip(rates, motors) if m.endswith("l")])
    right = np.mean([r for r, m in zip(rates, motors) if m.endswith("r")])
    return float(radius * (left + right) / 2), float(radius * (right - left) / separation)


def yaw_of(qx: float, qy: float, qz: float, qw: float) -> float:
    return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


@dataclass
class Pose:
    """The robot's pose in the arena's frame: x, y in m, yaw in rad, and its velocity there (vx, vy in m/s, yaw
    rate in rad/s), as the graph's pose topic carries them."""
    x: float
    y: float
    yaw: float
    vx: float
    vy: float
    yaw_rate: float

    def values(self) -> list[float]:
        return [self.x, self.y, self.yaw, self.vx, self.vy, self.yaw_rate]


def check_finite(where: str, values) -> None:
    if not all(math.isfinite(v) for v in values):
        raise BadInput(f"{where}: a value that is not a number: {list(values)}")


def pose_from_odometry(position, orientation, linear, angular) -> Pose:
    """A Pose from an Odometry's pose (position x, y; orientation quaternion x, y, z, w) and its twist, which
    nav_msgs gives in the child frame (the robot's): turned into the arena's frame."""
    check_finite("odometry", [*position, *orientation, *linear, *angular])
    yaw = yaw_of(*orientation)
    c, s = math.cos(yaw), math.sin(yaw)
    vx, vy = linear[0], linear[1]
    return Pose(position[0], position[1], yaw, c * vx - s * vy, s * vx + c * vy, angular[2])


class PoseDifferencer:
    """Velocities for a pose source that has none (motion capture): from successive poses and their times."""

    def __init__(self):
        self.last = None

    def __call__(self, t: float, position, orientation) -> Pose:
        check_finite("pose", [t, *position, *orientation])
        yaw = yaw_of(*orientation)
        vx = vy = rate = 0.0
        if self.last is not None and t > self.last[0]:
            t0, x0, y0, yaw0 = self.last
            dt = t - t0
            vx, vy = (position[0] - x0) / dt, (position[1] - y0) / dt
            rate = math.remainder(yaw - yaw0, 2 * math.pi) / dt
        self.last = (t, position[0], position[1], yaw)
        return Pose(position[0], position[1], yaw, vx, vy, rate)
