"""An outside observer: subscribes to every topic of the graph before the graph exists, with rclpy and std_msgs
only, and prints (as JSON) the steps it received on each, once the TOPICs have the last step or its time is up.
The topics after `--` (periodic ones, such as h1_state) are recorded too but not waited for.

    python observer.py NAMESPACE LAST_STEP TIMEOUT_S TOPIC ... [-- TOPIC ...]
"""
import json
import sys
import time

import rclpy
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray

QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_ALL,
                 durability=DurabilityPolicy.VOLATILE)


def main():
    namespace, last, timeout, rest = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), sys.argv[4:]
    waited = rest[:rest.index("--")] if "--" in rest else rest
    topics = [t for t in rest if t != "--"]
    rclpy.init()
    node = rclpy.create_node("outside_observer")
    steps = {t: [] for t in topics}
    for t in topics:
        node.create_subscription(Float64MultiArray, f"{namespace}/{t}",
                                 lambda msg, t=t: steps[t].append(int(msg.data[0])), QOS)
    print("subscribed", flush=True)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not all(steps[t] and steps[t][-1] >= last for t in waited):
        rclpy.spin_once(node, timeout_sec=0.1)
    print(json.dumps(steps), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
