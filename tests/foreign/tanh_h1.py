"""A user's H1, exactly as docs/swapping.md gives it (a test checks that the two stay the same)."""
import math

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_ALL,
                 durability=DurabilityPolicy.VOLATILE)


class TanhH1(Node):
    """y^C = tanh(0.8 x^C), channel by channel, one answer per input."""

    def __init__(self, **kwargs):
        super().__init__("tanh_h1", **kwargs)
        self.out = self.create_publisher(Float64MultiArray, "motors_c", QOS)
        self.create_subscription(Float64MultiArray, "sensors_c", self.on_sensors, QOS)

    def on_sensors(self, msg):
        step, *x = msg.data
        reply = Float64MultiArray(data=[step] + [math.tanh(0.8 * v) for v in x])
        reply.layout.dim = [MultiArrayDimension(label="step,fl,fr,rl,rr", size=5, stride=5)]
        self.out.publish(reply)


NODE = TanhH1


def main():
    rclpy.init()
    node = TanhH1()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
