"""The standard views' bytes written in place (hk_sim.views.Patched) are what serializing the message gives; what
the views send when."""
from types import SimpleNamespace

import numpy as np
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from rclpy.qos import DurabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

from hk_common.task import TaskConfig
from hk_common.topics import JOINT_STATES, MARKERS, ODOM
from hk_sim.config import SimConfig
from hk_sim.views import Patched, StandardViews, stamp_of


def test_patched_bytes_equal_the_serialized_message():
    rng = np.random.default_rng(3)
    names = ["fl", "fr", "rl", "rr"]

    def fill(s):
        js.position, js.velocity, js.effort = ([next(s) for _ in names] for _ in range(3))
    js = JointState(name=names)
    template = Patched(js, fill, 3 * len(names))
    for _ in range(20):
        values = rng.normal(size=3 * len(names)).tolist()
        sec, nanosec = int(rng.integers(0, 2000)), int(rng.integers(0, 10 ** 9))
        want = JointState(name=names, position=values[:4], velocity=values[4:8], effort=values[8:])
        want.header.stamp = Time(sec=sec, nanosec=nanosec)
        assert template.write(sec, nanosec, values) == serialize_message(want)


def test_odometry_decodes_to_its_values():
    def fill(s):
        od.pose.pose.position.x, od.twist.twist.angular.z = next(s), next(s)
    od = Odometry(child_frame_id="base_link")
    odom = deserialize_message(Patched(od, fill, 2).write(1, 2, (4.5, -0.25)), Odometry)
    assert (odom.pose.pose.position.x, odom.twist.twist.angular.z, odom.child_frame_id) == (4.5, -0.25, "base_link")


class Node:
    """What StandardViews needs of a node: publishers, whose messages it keeps by topic."""

    def __init__(self):
        self.sent = {}

    def create_publisher(self, _kind, topic, qos):
        return SimpleNamespace(publish=lambda m: self.sent.setdefault(topic, []).append((m, qos)))


def test_the_markers_go_out_when_they_change_stamped_and_latched_the_rest_every_step():
    node = Node()
    views = StandardViews(node, SimConfig(obstacles_on=True), TaskConfig())
    obs = [SimpleNamespace(time=0.1 * k, joints=(np.zeros(4), np.ones(4), np.zeros(4)), pose=np.array([0.0, 1, 2]),
                           velocity=np.zeros(3)) for k in range(6)]
    for k, active in enumerate([0, 0, 1, 1, 1, 1]):
        if k == 4:
            views.configure(TaskConfig(reach_radius=0.5))       # a changed task: drawn again
        views.publish(obs[k], active)
    assert len(node.sent[JOINT_STATES]) == len(node.sent[ODOM]) == 6
    sent = node.sent[MARKERS]
    assert [round(m.markers[0].header.stamp.nanosec / 1e8) for m, _ in sent] == [0, 2, 4]
    assert {qos.durability for _, qos in sent} == {DurabilityPolicy.TRANSIENT_LOCAL}
    for (markers, _), k in zip(sent, (0, 2, 4)):
        assert len(markers.markers) == 4 + 4 + 2 * 4                   # walls, boxes, circles and labels
        assert {(m.header.stamp.sec, m.header.stamp.nanosec) for m in markers.markers} == {stamp_of(0.1 * k)}
    assert [m.text for m in sent[1][0].markers if m.ns == "goal_labels"][1].endswith("(active)")
