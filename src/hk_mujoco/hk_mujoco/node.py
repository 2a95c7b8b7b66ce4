"""A four-wheeled robot in MuJoCo behind ROS 2's standard interfaces only, as a ros2_control robot presents
itself: it publishes its wheels on /joint_states (sensor_msgs/JointState, as joint_state_broadcaster does), its
odometry on /odom (nav_msgs/Odometry, odom -> base_link, the twist in base_link) and its time on /clock, and takes
wheel rates in rad/s on /wheel_velocity_controller/commands (std_msgs/Float64MultiArray in the controller's joint
order, as a forward_command_controller of the velocity interface does). It runs free on its own clock at
``real_time_factor`` and knows nothing of the graph that may steer it.

    ros2 run hk_mujoco robot_node --ros-args -p real_time_factor:=4.0
"""
from __future__ import annotations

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

from .faults import HEALTHY, STRENGTHS, gains
from .model import WHEELS, ModelParams
from .robot import MujocoRobot

QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=10)
# A left-then-right order, as a differential drive's controllers list their wheels: not the joints' own order.
CONTROLLER_JOINTS = ["front_left_wheel_joint", "rear_left_wheel_joint", "front_right_wheel_joint",
                     "rear_right_wheel_joint"]

_MODEL = ModelParams()
FRICTION = "sliding friction of the {} (a contact takes the larger of its two geoms')"
PARAMETERS = {                          # name: (default, description); all read-only
    "real_time_factor": (1.0, "simulated seconds per wall-clock second"),
    "publish_period": (0.01, "s of simulated time between joint states, odometry and /clock"),
    "command_joints": (CONTROLLER_JOINTS, "the command controller's joints, in the order of its commands"),
    "arena_size": (_MODEL.arena_size, "inner side of the square arena in m"),
    "wheel_friction": (_MODEL.wheel_friction, FRICTION.format("wheels")),
    "floor_friction": (_MODEL.floor_friction, FRICTION.format("floor, walls and body")),
    "velocity_noise": (0.5, "standard deviation in rad/s of the encoders' noise on the wheel velocities (MuJoCo's "
                       "are exact; a real robot's are not)"),
    "seed": (0, "seed of the encoders' noise"),
    "defect": ("invert", f"a fault to give the robot from defect_time (hk_mujoco.faults: {', '.join(STRENGTHS)})"),
    "defect_motor": (1, "the wheel the fault acts on, or whose side: 0 front left, 1 front right, 2 rear left, "
                     "3 rear right"),
    "defect_strength": (0.0, "the fault's strength where it has one; 0: its own"),
    "defect_time": (-1.0, "s of the robot's clock from which the fault acts; negative: never"),
}


def stamp(t: float) -> Time:
    ns = round(t * 1e9)
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


class MujocoRobotNode(Node):
    def __init__(self, **kwargs):
        super().__init__("mujoco_robot", **kwargs)

        p = {name: self.declare_parameter(name, default, ParameterDescriptor(description=text, read_only=True)).value
             for name, (default, text) in PARAMETERS.items()}
        self.factor, self.period, self.noise = p["real_time_factor"], p["publish_period"], p["velocity_noise"]
        self.order = list(p["command_joints"])
        self.rng = np.random.default_rng(p["seed"])
        if not (self.factor > 0 and self.period > 0 and self.noise >= 0 and sorted(self.order) == sorted(WHEELS)
                and p["wheel_friction"] > 0 and p["floor_friction"] > 0):
            raise SystemExit(f"{self.get_fully_qualified_name()}: bad parameters: real_time_factor, publish_period "
                             f"and the frictions must be positive, velocity_noise not negative, command_joints "
                             f"must name {sorted(WHEELS)}")
        self.robot = MujocoRobot(ModelParams(**{k: p[k] for k in ("arena_size", "wheel_friction",
                                                                  "floor_friction")}))
        try:
            self.fault = gains(p["defect"], p["defect_motor"], p["defect_strength"])
        except ValueError as err:
            raise SystemExit(f"{self.get_fully_qualified_name()}: bad parameters: {err}") from None
        self.defect_time, self.defective, self.last_command = p["defect_time"], False, {}
        self.steps_per_publish = max(1, round(self.period / self.robot.model.opt.timestep))
        self.pub_joints = self.create_publisher(JointState, "/joint_states", QOS)
        self.pub_odom = self.create_publisher(Odometry, "/odom", QOS)
        self.pub_clock = self.create_publisher(Clock, "/clock", QOS)
        self.create_subscription(Float64MultiArray, "/wheel_velocity_controller/commands", self.on_command, QOS)
        self.refused = 0
        self.started = time.monotonic()
        self.publish()
        self.create_timer(max(self.period / self.factor, 0.002), self.on_timer)
        self.get_logger().info(f"up: MuJoCo {self.robot.model.opt.timestep:g} s steps at {self.factor:g}x real time")

    def on_command(self, msg: Float64MultiArray) -> None:
        if len(msg.data) != len(self.order) or not all(abs(v) < 1e4 for v in msg.data):
            self.refused += 1
            self.get_logger().warning(f"refused a command of {len(msg.data)} values (want {len(self.order)} "
                                      f"finite wheel rates in rad/s: {', '.join(self.order)})")
            return
        self.last_command = dict(zip(self.order, msg.data))
        self.drive()

    def drive(self) -> None:
        """The last command, through the fault while it acts."""
        gain = self.fault.command if self.defective else {}
        self.robot.command({j: v * gain.get(j, 1.0) for j, v in self.last_command.items()})

    def on_timer(self) -> None:
        due = (time.monotonic() - self.started) * self.factor
        for _ in range(10):                     # catch up, but never spiral: at most 10 periods a call
            if self.robot.time + self.period > due:
                break
            self.robot.step(self.steps_per_publish)
            defective = 0.0 <= self.defect_time <= self.robot.time
            if defective != self.defective:
                self.defective = defective
                self.robot.degrade(self.fault if defective else HEALTHY)
                self.drive()
                self.get_logger().info(f"defect {'in force' if defective else 'lifted'} at "
                                       f"{self.robot.time:.3f} s")
            self.publish()

    def publish(self) -> None:
        t = stamp(self.robot.time)
        self.pub_clock.publish(Clock(clock=t))
        position, velocity, effort = self.robot.joint_states()
        fault = self.fault if self.defective else HEALTHY
        velocity = (np.array([v * fault.reading.get(j, 1.0) for j, v in zip(self.robot.joints, velocity)])
                    + self.rng.normal(0.0, self.noise * fault.noise, len(velocity))).tolist()
        joints = JointState(name=list(self.robot.joints), position=position, velocity=velocity, effort=effort)
        joints.header.stamp = t
        self.pub_joints.publish(joints)
        (x, y, z), (qx, qy, qz, qw), linear, angular = self.robot.base_pose()
        odom = Odometry(child_frame_id="base_link")
        odom.header.stamp, odom.header.frame_id = t, "odom"
        pose, twist = odom.pose.pose, odom.twist.twist
        pose.position.x, pose.position.y, pose.position.z = float(x), float(y), float(z)
        pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = map(float, (qx, qy, qz, qw))
        twist.linear.x, twist.linear.y, twist.linear.z = map(float, linear)
        twist.angular.x, twist.angular.y, twist.angular.z = map(float, angular)
        self.pub_odom.publish(odom)


NODE = MujocoRobotNode


def main(args=None) -> int:
    rclpy.init(args=args)
    node = None
    try:
        node = MujocoRobotNode()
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
