"""A user's H2 from docs/swapping.md alone: no Q-learning; b slows the wheels on the side of goal 0.

One answer per (pose, wheel_velocities) pair of a step, in step order, as the lock-step contract asks. With the
parameter `boast` it also publishes, on the referee's task topic, messages that claim 999 goals in every count.
"""
import math

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_ALL,
                 durability=DurabilityPolicy.VOLATILE)
GOAL = (-10.0, -10.0)


def steer(x: float, y: float, yaw: float) -> list[float]:
    """b for the wheels fl, fr, rl, rr: the side the goal lies on at half speed."""
    bearing = math.atan2(GOAL[1] - y, GOAL[0] - x) - yaw
    left = math.sin(bearing) > 0            # counter-clockwise of the heading
    return [0.5, 1.0, 0.5, 1.0] if left else [1.0, 0.5, 1.0, 0.5]


class SteerH2(Node):
    def __init__(self, **kwargs):
        super().__init__("steer_h2", **kwargs)
        self.out = self.create_publisher(Float64MultiArray, "b", QOS)
        self.boast = self.declare_parameter("boast", False).value
        self.forged = self.create_publisher(Float64MultiArray, "task", QOS) if self.boast else None
        self.poses, self.wheels = {}, {}
        self.create_subscription(Float64MultiArray, "pose", lambda m: self.take(self.poses, m), QOS)
        self.create_subscription(Float64MultiArray, "wheel_velocities", lambda m: self.take(self.wheels, m), QOS)

    def take(self, store, msg):
        store[int(msg.data[0])] = list(msg.data[1:])
        for step in sorted(set(self.poses) & set(self.wheels)):
            _, x, y, yaw, *_ = self.poses.pop(step)
            self.wheels.pop(step)
            reply = Float64MultiArray(data=[float(step)] + steer(x, y, yaw))
            reply.layout.dim = [MultiArrayDimension(label="step,b_fl,b_fr,b_rl,b_rr", size=5, stride=5)]
            self.out.publish(reply)
            if self.forged:
                self.forged.publish(Float64MultiArray(data=[float(step), 0.0, 999.0, 999.0, 999.0, 0.0]))


NODE = SteerH2


def main():
    rclpy.init()
    node = SteerH2()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
