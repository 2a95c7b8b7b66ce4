"""The simulation in ROS's standard message types, beside the topic contract: what RViz, Foxglove's stock panels
and robot_state_publisher read. The simulator node publishes them (hk_common.topics.STANDARD_TOPICS):

- ``joint_states`` (sensor_msgs/JointState), every step: each motor's joint (named as the motor and as the URDF
  names it) with its true position (rad), velocity (rad/s) and motor torque (N m), before the defect and the noise.
- ``odom`` (nav_msgs/Odometry), every step: the robot's exact pose and velocity, frame ``odom`` (the arena: its
  centre, x and y as the world's) to ``base_link`` (on the ground under the robot's centre, heading as the body),
  in the plane: z 0, a yaw-only orientation; the twist in ``base_link``. Covariances 0: the pose is exact.
- ``markers`` (visualization_msgs/MarkerArray), at the first step and whenever the active goal or the task
  changes, latched: the walls and boxes (namespace ``arena``), the goals' reach circles (``goals``, the active one
  green) and labels (``goal_labels``), in frame ``odom``. (Each step, they were the views' dearest message, for a
  scene that stays as it is between goals: RViz and Foxglove keep a marker until it is replaced.)
- ``robot_description`` (std_msgs/String), once, transient local: the URDF of the body (hk_sim.urdf).

Each message is stamped with the step's simulated time; the per-step ones are sent reliable, keep-last
(VIEW_QOS): a slow or absent reader loses old messages and never holds a lock-step run. Serializing a message
object costs 30-45 us (JointState, Odometry), as much as the graph may spend on them all: so each is serialized
once, with sentinel values where the numbers change, and at each step only the numbers are written into those bytes
(Patched).
"""
from __future__ import annotations

import math
import struct

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Vector3
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA, String
from visualization_msgs.msg import Marker, MarkerArray

from hk_common import intra
from hk_common.node import LATCHED_QOS, VIEW_QOS
from hk_common.topics import JOINT_STATES, MARKERS, ODOM, ROBOT_DESCRIPTION

from .urdf import BASE, robot_urdf

ODOM_FRAME = "odom"
WALL = ColorRGBA(r=0.55, g=0.55, b=0.6, a=1.0)
GOAL = ColorRGBA(r=0.45, g=0.45, b=0.45, a=0.35)
ACTIVE_GOAL = ColorRGBA(r=0.1, g=0.75, b=0.25, a=0.55)
TEXT = ColorRGBA(r=0.0, g=0.0, b=0.0, a=1.0)
_STAMP = Time(sec=0x5EC0DE01, nanosec=0x0DE0DE02)           # a stamp no message has: where the stamps lie
_STAMP_BYTES = struct.pack("<iI", _STAMP.sec, _STAMP.nanosec)


def _sentinel(k: int) -> float:
    """The k-th of some doubles no simulation produces (finite, about 1.1e308, each its own bit pattern)."""
    return struct.unpack("<d", struct.pack("<Q", 0x7FE0DEAD00000000 + k))[0]


def _find_all(data: bytes, pattern: bytes) -> list[int]:
    found, at = [], data.find(pattern)
    while at >= 0:
        found.append(at)
        at = data.find(pattern, at + 1)
    return found


class Patched:
    """A message serialized once, its header's stamp and chosen numbers sentinels (``fill`` puts the doubles it is
    given into the fields that change, in the order ``write`` will give their values): ``write`` copies the bytes
    with the new stamp and values in those places. The layout cannot move: strings and sequence lengths stay."""

    def __init__(self, message, fill=None, count: int = 0):
        message.header.stamp = _STAMP
        sentinels = [_sentinel(k) for k in range(count)]
        if fill is not None:
            fill(iter(sentinels))
        data = serialize_message(message)
        stamps = _find_all(data, _STAMP_BYTES)
        self.places = [_find_all(data, struct.pack("<d", v)) for v in sentinels]
        if len(stamps) != 1 or any(len(p) != 1 for p in self.places):
            raise RuntimeError(f"{type(message).__name__}: the sentinels are not each in one place of its bytes")
        self.stamp_at, self.places = stamps[0], [p[0] for p in self.places]
        self.data = bytearray(data)

    def write(self, sec: int, nanosec: int, values=()) -> bytes:
        data = self.data
        struct.pack_into("<iI", data, self.stamp_at, sec, nanosec)
        for at, value in zip(self.places, values):
            struct.pack_into("<d", data, at, value)
        return bytes(data)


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
        # Sent when they change and kept for late joiners by DDS itself (never through the in-process bus, which
        # keeps none).
        self.markers = node.create_publisher(MarkerArray, MARKERS, LATCHED_QOS)
        self.description = node.create_publisher(String, ROBOT_DESCRIPTION, LATCHED_QOS)
        self.description.publish(String(data=robot_urdf(sim_cfg)))
        n = len(self.motors)

        def joints(s):
            js.position, js.velocity, js.effort = ([next(s) for _ in range(n)] for _ in range(3))
        js = JointState(name=self.motors)
        self.joint_states = Patched(js, joints, 3 * n)

        def pose(s):
            od.pose.pose.position.x, od.pose.pose.position.y = next(s), next(s)
            od.pose.pose.orientation.z, od.pose.pose.orientation.w = next(s), next(s)
            od.twist.twist.linear.x, od.twist.twist.linear.y, od.twist.twist.angular.z = next(s), next(s), next(s)
        od = Odometry(child_frame_id=BASE)
        od.header.frame_id = ODOM_FRAME
        self.odom = Patched(od, pose, 7)
        self.task, self.active = task, None

    def configure(self, task) -> None:
        """A changed task (the reach radius): the markers are drawn again."""
        self.task, self.active = task, None

    def publish(self, obs, active_goal: int) -> None:
        sec, nanosec = stamp_of(obs.time)
        positions, velocities, efforts = obs.joints
        self._joint_states(self.joint_states.write(sec, nanosec, (*positions, *velocities, *efforts)))
        x, y, yaw = obs.pose.tolist()
        vx, vy, wz = obs.velocity.tolist()
        c, s = math.cos(yaw), math.sin(yaw)         # the twist from the world's frame into base_link
        self._odom(self.odom.write(sec, nanosec, (x, y, math.sin(yaw / 2), math.cos(yaw / 2),
                                                  c * vx + s * vy, -s * vx + c * vy, wz)))
        if active_goal != self.active:
            self.active = active_goal
            markers = marker_list(self.sim_cfg, self.task, active_goal)
            for m in markers:
                m.header.stamp = Time(sec=sec, nanosec=nanosec)
            self.markers.publish(MarkerArray(markers=markers))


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
