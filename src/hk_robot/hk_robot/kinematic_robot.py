"""A robot whose wheels follow their commands exactly, behind ROS 2's standard interfaces only: what most ROS 2
drivers' stiff velocity loops give, and ros2_control's mock hardware (mock_components/GenericSystem, which copies
each command to its state). It takes wheel rates in rad/s on a forward command controller's topic (in the
controller's joint order), reports them on /joint_states (in its own joint order) and its pose on /odom, which it
integrates as a skid-steer does (each side at the mean of its wheels' rates), and its time on /clock. It imports
nothing of the project's graph; it is the bridge's test robot beside the MuJoCo one.

The only physics is the arena's walls: the body cannot pass them, and at a wall its wheels turn as fast as the body
moves (a stiff loop's motor stalled at its torque limit), so a collision shows in the wheels as on a real robot.
Its encoders add Gaussian noise (``velocity_noise``), as a real robot's do: with exact readings a self-organizing
controller that starts at rest would have nothing to find its motion from.

    .venv/bin/python -m hk_robot.kinematic_robot --ros-args -p real_time_factor:=4.0
"""
from __future__ import annotations

import math
import time

import numpy as np
import rclpy
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=10)
JOINTS = ["front_left_wheel_joint", "front_right_wheel_joint", "rear_left_wheel_joint", "rear_right_wheel_joint"]
PARAMETERS = {                          # name: (default, description); all read-only
    "joints": (JOINTS, "the wheel joints, in the order of /joint_states"),
    "sides": (["l", "r", "l", "r"], "per joint: l or r, its side"),
    "command_joints": ([JOINTS[0], JOINTS[2], JOINTS[1], JOINTS[3]], "the command controller's joints, in the "
                       "order of its commands"),
    "command_topic": ("/wheel_velocity_controller/commands", "std_msgs/Float64MultiArray wheel rates in rad/s"),
    "wheel_radius": (1.0 / 6.0, "m"),
    "track": (0.6, "the distance between the left and right wheels in m"),
    "body_radius": (0.3, "m: how near the body's centre comes to a wall"),
    "arena_size": (32.0, "inner side of the square arena around the origin in m"),
    "real_time_factor": (1.0, "simulated seconds per wall-clock second"),
    "publish_period": (0.01, "s of simulated time between joint states, odometry and /clock"),
    "velocity_noise": (0.5, "standard deviation in rad/s of the encoders' noise on the wheel velocities"),
    "seed": (0, "seed of the encoders' noise"),
}


def stamp(t: float) -> Time:
    ns = round(t * 1e9)
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


class SkidSteer:
    """The body: a pose (x, y, yaw) moved by wheel rates as a skid-steer moves, held inside the walls."""

    def __init__(self, left, radius: float, track: float, half: float):
        self.left = np.asarray(left, dtype=bool)
        self.radius, self.track, self.half = radius, track, half
        self.x = self.y = self.yaw = 0.0
        self.v = self.lateral = self.w = 0.0    # the body's velocity in its frame (m/s) and yaw rate (rad/s)

    def step(self, rates, dt: float) -> np.ndarray:
        """Move for ``dt`` s with wheel ``rates`` (rad/s, per joint); the rates the wheels turn at."""
        rates = np.asarray(rates, dtype=float)
        left, right = rates[self.left].mean(), rates[~self.left].mean()
        v, self.w = self.radius * (left + right) / 2, self.radius * (right - left) / self.track
        self.yaw = math.remainder(self.yaw + self.w * dt, 2 * math.pi)
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        x, y = self.x + v * c * dt, self.y + v * s * dt
        held = (min(max(x, -self.half), self.half), min(max(y, -self.half), self.half))
        dx, dy = held[0] - self.x, held[1] - self.y
        self.x, self.y = held
        self.v, self.lateral = (dx * c + dy * s) / dt, (dy * c - dx * s) / dt      # in the body's frame
        if held == (x, y):
            return rates
        # At a wall the body slides along it, and its wheels turn as fast as it moves forwards.
        return np.where(self.left, self.v - self.w * self.track / 2, self.v + self.w * self.track / 2) / self.radius


class KinematicRobotNode(Node):
    def __init__(self, **kwargs):
        super().__init__("kinematic_robot", **kwargs)
        p = {name: self.declare_parameter(name, default, ParameterDescriptor(description=text, read_only=True)).value
             for name, (default, text) in PARAMETERS.items()}
        self.joints, self.order = list(p["joints"]), list(p["command_joints"])
        self.factor, self.period, self.noise = p["real_time_factor"], p["publish_period"], p["velocity_noise"]
        self.rng = np.random.default_rng(p["seed"])
        sides = list(p["sides"])
        if not (len(sides) == len(self.joints) and set(sides) == {"l", "r"} and sorted(self.order) ==
                sorted(self.joints) and self.factor > 0 and self.period > 0 and p["wheel_radius"] > 0
                and p["track"] > 0 and p["arena_size"] > 2 * p["body_radius"] and self.noise >= 0):
            raise SystemExit(f"{self.get_fully_qualified_name()}: bad parameters: sides must give l or r per joint "
                             f"(both sides), command_joints the joints {self.joints} in any order, and the "
                             f"factor, period, radius and track must be positive, the arena wider than the body, "
                             f"velocity_noise not negative")
        self.body = SkidSteer([s == "l" for s in sides], p["wheel_radius"], p["track"],
                              p["arena_size"] / 2 - p["body_radius"])
        self.command = np.zeros(len(self.joints))
        self.turning = np.zeros(len(self.joints))     # what the wheels turn at
        self.position = np.zeros(len(self.joints))
        self.time = 0.0
        self.pub_joints = self.create_publisher(JointState, "/joint_states", QOS)
        self.pub_odom = self.create_publisher(Odometry, "/odom", QOS)
        self.pub_clock = self.create_publisher(Clock, "/clock", QOS)
        self.create_subscription(Float64MultiArray, p["command_topic"], self.on_command, QOS)
        self.started = time.monotonic()
        self.publish()
        self.create_timer(max(self.period / self.factor, 0.002), self.on_timer)
        self.get_logger().info(f"up: wheels {self.joints} following their commands exactly, at {self.factor:g}x "
                               f"real time")

    def on_command(self, msg: Float64MultiArray) -> None:
        if len(msg.data) != len(self.order) or not all(abs(v) < 1e4 for v in msg.data):
            self.get_logger().warning(f"refused a command of {len(msg.data)} values (want {len(self.order)} "
                                      f"finite wheel rates in rad/s: {', '.join(self.order)})")
            return
        by_joint = dict(zip(self.order, msg.data))
        self.command = np.array([by_joint[j] for j in self.joints])

    def on_timer(self) -> None:
        due = (time.monotonic() - self.started) * self.factor
        for _ in range(10):                     # catch up, but never spiral: at most 10 periods a call
            if self.time + self.period > due:
                break
            self.turning = self.body.step(self.command, self.period)
            self.position += self.turning * self.period
            self.time += self.period
            self.publish()

    def publish(self) -> None:
        t = stamp(self.time)
        self.pub_clock.publish(Clock(clock=t))
        sensed = self.turning + self.rng.normal(0.0, self.noise, len(self.turning))
        joints = JointState(name=self.joints, position=self.position.tolist(), velocity=sensed.tolist())
        joints.header.stamp = t
        self.pub_joints.publish(joints)
        b = self.body
        odom = Odometry(child_frame_id="base_link")
        odom.header.stamp, odom.header.frame_id = t, "odom"
        odom.pose.pose.position.x, odom.pose.pose.position.y = b.x, b.y
        odom.pose.pose.orientation.z, odom.pose.pose.orientation.w = math.sin(b.yaw / 2), math.cos(b.yaw / 2)
        odom.twist.twist.linear.x, odom.twist.twist.linear.y, odom.twist.twist.angular.z = b.v, b.lateral, b.w
        self.pub_odom.publish(odom)


NODE = KinematicRobotNode


def main(args=None) -> int:
    rclpy.init(args=args)
    node = None
    try:
        node = KinematicRobotNode()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
