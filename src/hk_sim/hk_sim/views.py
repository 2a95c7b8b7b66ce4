"""The simulation in ROS's standard message types, beside the topic contract: what RViz, Foxglove's stock panels
and robot_state_publisher read. The simulator node publishes them (hk_common.topics.STANDARD_TOPICS):

- ``joint_states`` (sensor_msgs/JointState), every step: each motor's joint (named as the motor and as the URDF
  names it) with its true position (rad), velocity (rad/s) and motor torque (N m), before the defect and the noise.
- ``odom`` (nav_msgs/Odometry), every step: the robot's exact pose and velocity, frame ``odom`` (the arena: its
  centre, x and y as the world's) to ``base_link`` (on the ground under the robot's centre, heading as the body),
  in the plane: z 0, a yaw-only orientation; the twist in ``base_link``. Covariances 0: the pose is exact.
- ``markers`` (visualization_msgs/MarkerArray), every step: the walls and boxes (namespace ``arena``), the goals'
  reach circles (``goals``, the active one green) and labels (``goal_labels``), in frame ``odom``.
- ``robot_description`` (std_msgs/String), once, transient local: the URDF of the body (hk_sim.urdf).

Each per-step message is stamped with the step's simulated time and sent reliable, keep-last (VIEW_QOS): a slow
or absent reader loses old messages and never holds a lock-step run. The markers change only with the active goal
or the task: their message is serialized then, and at each step only its stamps are written into the bytes.
"""
from __future__ import annotations

import math
import struct

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Quaternion, Vector3
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA, String
from visualization_msgs.msg import Marker, MarkerArray

from hk_common import intra
from hk_common.node import DESCRIPTION_QOS, VIEW_QOS
from hk_common.topics import JOINT_STATES, MARKERS, ODOM, ROBOT_DESCRIPTION

from .urdf import BASE, robot_urdf

ODOM_FRAME = "odom"
WALL = ColorRGBA(r=0.55, g=0.55, b=0.6, a=1.0)
GOAL = ColorRGBA(r=0.45, g=0.45, b=0.45, a=0.35)
ACTIVE_GOAL = ColorRGBA(r=0.1, g=0.75, b=0.25, a=0.55)
TEXT = ColorRGBA(r=0.0, g=0.0, b=0.0, a=1.0)
_SENTINEL = struct.pack("<iI", 0x5EC0DE01, 0x0DE0DE02)     # a stamp no marker has: where the stamps lie


def stamp_of(seconds: float) -> tuple[int, int]:
    """(sec, nanosec) of a simulated time, in whole nanoseconds as /clock has it (hk_common.cdr.encode_clock)."""
    ns = round(seconds * 1e9)
    return ns // 1_000_000_000, ns % 1_000_000_000


class StandardViews:
    """The four standard topics of one simulator node. ``publish(obs, active_goal)`` sends a step's messages."""

    def __init__(self, node, sim_cfg, task):
        self.motors = list(sim_cfg.motors)
        self.sim_cfg = sim_cfg
        self._joint_states = intra.raw_publish(node.create_publisher(JointState, JOINT_STATES, VIEW_QOS))
        self._odom = intra.raw_publish(node.create_publisher(Odometry, ODOM, VIEW_QOS))
        self._markers = intra.raw_publish(node.create_publisher(MarkerArray, MARKERS, VIEW_QOS))
        # Sent once and kept for late joiners by DDS itself (never through the in-process bus, which keeps none).
        self.description = node.create_publisher(String, ROBOT_DESCRIPTION, DESCRIPTION_QOS)
        self.description.publish(String(data=robot_urdf(sim_cfg)))
        self.joint_msg = JointState(name=self.motors)
        self.odom_msg = Odometry(child_frame_id=BASE)
        self.odom_msg.header.frame_id = ODOM_FRAME
        self.task, self.active = task, None
        self.marker_bytes, self.stamp_offsets = bytearray(), []

    def configure(self, task) -> None:
        """A changed task (the reach radius): the markers are drawn again."""
        self.task, self.active = task, None

    def publish(self, obs, active_goal: int) -> None:
        sec, nanosec = stamp_of(obs.time)
        js = self.joint_msg
        js.header.stamp = t = Time(sec=sec, nanosec=nanosec)
        js.position, js.velocity, js.effort = obs.joints
        self._joint_states(serialize_message(js))
        od = self.odom_msg
        od.header.stamp = t
        x, y, yaw = (float(v) for v in obs.pose)
        vx, vy, wz = (float(v) for v in obs.velocity)
        od.pose.pose.position = Point(x=x, y=y, z=0.0)
        od.pose.pose.orientation = Quaternion(z=math.sin(yaw / 2), w=math.cos(yaw / 2))
        c, s = math.cos(yaw), math.sin(yaw)
        od.twist.twist.linear = Vector3(x=c * vx + s * vy, y=-s * vx + c * vy, z=0.0)    # world -> base_link
        od.twist.twist.angular = Vector3(z=wz)
        self._odom(serialize_message(od))
        if active_goal != self.active:
            self._draw(active_goal)
        data = self.marker_bytes
        stamp = struct.pack("<iI", sec, nanosec)
        for at in self.stamp_offsets:
            data[at:at + 8] = stamp
        self._markers(bytes(data))

    def _draw(self, active_goal: int) -> None:
        """Serialize the markers for this active goal, their stamps a sentinel whose places are then noted."""
        self.active = active_goal
        markers = marker_list(self.sim_cfg, self.task, active_goal)
        sentinel = Time(sec=0x5EC0DE01, nanosec=0x0DE0DE02)
        for m in markers:
            m.header.stamp = sentinel
        data = serialize_message(MarkerArray(markers=markers))
        offsets, at = [], data.find(_SENTINEL)
        while at >= 0:
            offsets.append(at)
            at = data.find(_SENTINEL, at + 1)
        if len(offsets) != len(markers):
            raise RuntimeError(f"found {len(offsets)} marker stamps in the serialized array of {len(markers)}")
        self.marker_bytes, self.stamp_offsets = bytearray(data), offsets


def marker_list(sim_cfg, task, active_goal: int) -> list[Marker]:
    """The arena's walls and boxes, and each goal's reach circle and label, in frame odom (stamps unset)."""
    markers = []

    def marker(ns, i, kind, x, y, z, size, color, text=""):
        m = Marker(ns=ns, id=i, type=kind, action=Marker.ADD, frame_locked=False, text=text, color=color)
        m.header.frame_id = ODOM_FRAME
        m.pose.position = Point(x=float(x), y=float(y), z=float(z))
        m.pose.orientation.w = 1.0
        m.scale = Vector3(x=float(size[0]), y=float(size[1]), z=float(size[2]))
        markers.append(m)

    for i, (centre, (hx, hy, hz)) in enumerate(sim_cfg.boxes):
        marker("arena", i, Marker.CUBE, *centre, (2 * hx, 2 * hy, 2 * hz), WALL)
    r = task.reach_radius
    for i, (gx, gy) in enumerate(task.goal_points):
        active = i == active_goal
        marker("goals", i, Marker.CYLINDER, gx, gy, 0.01, (2 * r, 2 * r, 0.02), ACTIVE_GOAL if active else GOAL)
        marker("goal_labels", i, Marker.TEXT_VIEW_FACING, gx, gy, 0.9, (0.0, 0.0, 0.6), TEXT,
               f"goal {i}" + (" (active)" if active else ""))
    return markers
