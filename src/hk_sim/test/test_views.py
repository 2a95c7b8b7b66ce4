"""The standard views' bytes written in place (hk_sim.views.Patched) are what serializing the message gives."""
import numpy as np
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from visualization_msgs.msg import MarkerArray

from hk_common.task import TaskConfig
from hk_sim.config import SimConfig
from hk_sim.views import Patched, marker_list, stamp_of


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


def test_every_marker_is_stamped_and_odometry_decodes_to_its_values():
    markers = Patched(MarkerArray(markers=marker_list(SimConfig(obstacles_on=True), TaskConfig(), 2)))
    decoded = deserialize_message(markers.write(*stamp_of(12.3)), MarkerArray)
    assert len(markers.stamps) == len(decoded.markers) == 4 + 4 + 2 * 4     # walls, boxes, circles and labels
    assert {(m.header.stamp.sec, m.header.stamp.nanosec) for m in decoded.markers} == {(12, 300_000_000)}

    def fill(s):
        od.pose.pose.position.x, od.twist.twist.angular.z = next(s), next(s)
    od = Odometry(child_frame_id="base_link")
    odom = deserialize_message(Patched(od, fill, 2).write(1, 2, (4.5, -0.25)), Odometry)
    assert (odom.pose.pose.position.x, odom.twist.twist.angular.z, odom.child_frame_id) == (4.5, -0.25, "base_link")
