"""The robot's wheel command, sent as its command interface takes it (a forward_command_controller's
Float64MultiArray, a diff_drive_controller's TwistStamped, or JointState velocities). The bridge sends one each
control step; the supervisor of a run on a robot holds one too, to command zero on the robot's own topic when the
bridge itself dies (a SIGKILL, a crash), since a forward_command_controller has no timeout of its own."""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import TwistStamped
from rclpy.duration import Duration
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from .bridge import Wheels, forward_values, twist

RELIABLE = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=10)
MESSAGES = {"forward": Float64MultiArray, "cmd_vel": TwistStamped, "joint_state": JointState}


class CommandSender:
    """Wheel rates (rad/s, per joint in the order of BridgeParams ``p``'s joints) to the robot's command topic."""

    def __init__(self, node, p):
        self.node, self.p = node, p
        self.order = p.command_joints or p.joints
        self.sides = [p.motors[i] for i in Wheels.of(p).motor_of]       # each joint's motor: its side for cmd_vel
        self.pub = node.create_publisher(MESSAGES[p.command_interface], p.command_topic, RELIABLE)

    def send(self, rates) -> None:
        p = self.p
        if p.command_interface == "forward":
            self.pub.publish(Float64MultiArray(data=forward_values(rates, p.joints, self.order)))
            return
        stamp = self.node.get_clock().now().to_msg()
        if p.command_interface == "joint_state":
            msg = JointState(name=list(self.order), velocity=forward_values(rates, p.joints, self.order))
        else:
            msg = TwistStamped()
            msg.twist.linear.x, msg.twist.angular.z = twist(rates, self.sides, p.wheel_radius, p.wheel_separation)
        msg.header.stamp = stamp
        self.pub.publish(msg)

    def zero(self) -> None:
        self.send(np.zeros(len(self.p.joints)))

    def wait_acked(self, seconds: float) -> bool:
        """Wait up to ``seconds`` for every subscriber (the robot) to have what was sent."""
        return self.pub.wait_for_all_acked(Duration(seconds=seconds))
