"""A broken H1: it answers every step under the next step's number, which hk_post must refuse."""
import math

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_ALL,
                 durability=DurabilityPolicy.VOLATILE)


class WrongStepH1(Node):
    """y^C = tanh(0.8 x^C) under the wrong step."""

    def __init__(self, **kwargs):
        super().__init__("wrong_step_h1", **kwargs)
        self.out = self.create_publisher(Float64MultiArray, "motors_c", QOS)
        self.create_subscription(Float64MultiArray, "sensors_c", self.on_sensors, QOS)

    def on_sensors(self, msg):
        step, *x = msg.data
        reply = Float64MultiArray(data=[step + 1.0] + [math.tanh(0.8 * v) for v in x])
        reply.layout.dim = [MultiArrayDimension(label="step,fl,fr,rl,rr", size=5, stride=5)]
        self.out.publish(reply)


NODE = WrongStepH1


def main():
    rclpy.init()
    node = WrongStepH1()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
