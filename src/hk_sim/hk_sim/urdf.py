"""A URDF of the simulated body, from the dimensions the simulator builds it with: what the simulator node
publishes on ``robot_description`` for RViz, Foxglove and robot_state_publisher. Imports no rclpy, no pybullet.

Frames as ROS has them (REP 103/105): ``base_link`` lies on the ground under the body's centre, x forward, y left,
z up (the frame of the odom topic's pose and of the Foxglove scene's robot); the body's own link, ``chassis``,
sits on it at the ride height. A joint is named after the motor that drives it (the ``motors`` of the topic
contract), so a sensor_msgs/JointState of the simulator names the URDF's joints. The wheels' joints are
continuous; the hexapod's are revolute within the angle its servos reach at command +-1. Each inertia is the
solid's own (a capsule: cylinder plus two half spheres); Bullet's, for the same masses, differs slightly.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET

from . import hexapod, robot

BASE, CHASSIS = "base_link", "chassis"


def robot_urdf(cfg) -> str:
    """The URDF (XML text) of the body the configuration's `robot` key names."""
    build = {"nimm4": _nimm4, "hexapod": _hexapod}[cfg.robot]
    root = ET.Element("robot", name=cfg.robot)
    ET.SubElement(root, "link", name=BASE)
    build(root, cfg)
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def _nimm4(root, cfg) -> None:
    r = robot
    chassis = ET.SubElement(root, "link", name=CHASSIS)
    along_x = (0.0, math.pi / 2, 0.0)
    half = r.BODY_LENGTH / 2
    for tag in ("visual", "collision"):             # the capsule: a cylinder and its two end spheres
        _shape(chassis, tag, "cylinder", {"radius": r.BODY_RADIUS, "length": r.BODY_LENGTH}, rpy=along_x)
        for end in (half, -half):
            _shape(chassis, tag, "sphere", {"radius": r.BODY_RADIUS}, xyz=(end, 0.0, 0.0))
    _inertial(chassis, r.BODY_MASS, _capsule_inertia(r.BODY_MASS, r.BODY_RADIUS, r.BODY_LENGTH))
    _joint(root, "chassis_mount", "fixed", BASE, CHASSIS, (0.0, 0.0, r.RIDE_HEIGHT))
    wheel_inertia = 0.4 * r.WHEEL_MASS * r.WHEEL_RADIUS ** 2
    for motor, offset in zip(r.WHEEL_NAMES, r.WHEEL_OFFSETS):
        link = ET.SubElement(root, "link", name=f"wheel_{motor}")
        for tag in ("visual", "collision"):
            _shape(link, tag, "sphere", {"radius": r.WHEEL_RADIUS})
        _inertial(link, r.WHEEL_MASS, (wheel_inertia,) * 3)
        joint = _joint(root, motor, "continuous", CHASSIS, link.get("name"), offset, axis=(0.0, 1.0, 0.0))
        ET.SubElement(joint, "limit", effort=_num(cfg.max_torque), velocity=_num(cfg.wheel_speed))


def _hexapod(root, cfg) -> None:
    h = hexapod
    chassis = ET.SubElement(root, "link", name=CHASSIS)
    for tag in ("visual", "collision"):
        _shape(chassis, tag, "box", {"size": " ".join(map(_num, h.BODY_SIZE))})
    sx, sy, sz = h.BODY_SIZE
    _inertial(chassis, h.BODY_MASS, (h.BODY_MASS / 12 * (sy ** 2 + sz ** 2), h.BODY_MASS / 12 * (sx ** 2 + sz ** 2),
                                     h.BODY_MASS / 12 * (sx ** 2 + sy ** 2)))
    _joint(root, "chassis_mount", "fixed", BASE, CHASSIS, (0.0, 0.0, h.RIDE_HEIGHT))
    foot = (0.0, h.LEG_REACH, -h.LEG_DROP)                 # in the hip's frame, +y outward along the leg
    middle = tuple(v / 2 for v in foot)
    strut = math.hypot(h.LEG_REACH, h.LEG_DROP)
    for leg, hip_x in zip(h.LEGS, h.LEG_X):
        side = 1.0 if leg.endswith("l") else -1.0
        hip = ET.SubElement(root, "link", name=f"hip_{leg}")
        _inertial(hip, h.HIP_MASS, (1e-6,) * 3)          # a point mass (Bullet gives a shapeless link a tiny one)
        swing = _joint(root, f"swing_{leg}", "revolute", CHASSIS, hip.get("name"), (hip_x, side * h.HIP_Y, 0.0),
                       rpy=(0.0, 0.0, (side - 1) * math.pi / 2), axis=(0.0, 0.0, -side))
        ET.SubElement(swing, "limit", lower=_num(-cfg.swing_range), upper=_num(cfg.swing_range),
                      effort=_num(cfg.servo_torque), velocity="10")
        link = ET.SubElement(root, "link", name=f"leg_{leg}")
        _shape(link, "visual", "cylinder", {"radius": 0.025, "length": strut}, xyz=middle, rpy=(math.pi / 4, 0, 0))
        _shape(link, "collision", "sphere", {"radius": h.FOOT_RADIUS}, xyz=foot)
        _inertial(link, h.LEG_MASS, (h.LEG_MASS * strut ** 2 / 12,) * 3, xyz=middle)
        lift = _joint(root, f"lift_{leg}", "revolute", hip.get("name"), link.get("name"), (0.0, 0.0, 0.0),
                      axis=(1.0, 0.0, 0.0))
        ET.SubElement(lift, "limit", lower=_num(-cfg.lift_range), upper=_num(cfg.lift_range),
                      effort=_num(cfg.servo_torque), velocity="10")


def _capsule_inertia(mass: float, radius: float, length: float) -> tuple[float, float, float]:
    """Ixx, Iyy, Izz of a solid capsule of uniform density with its axis along x."""
    cylinder = math.pi * radius ** 2 * length
    ball = 4 / 3 * math.pi * radius ** 3
    mc, mb = mass * cylinder / (cylinder + ball), mass * ball / (cylinder + ball)
    axial = mc * radius ** 2 / 2 + mb * 2 / 5 * radius ** 2
    # each half sphere's centre of mass lies 3r/8 from the flat face; parallel axis to the capsule's centre
    across = (mc * (3 * radius ** 2 + length ** 2) / 12
              + mb * (2 / 5 * radius ** 2 + length ** 2 / 4 + 3 * radius * length / 8))
    return axial, across, across


def _num(v: float) -> str:
    return repr(float(v))


def _origin(parent, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> None:
    ET.SubElement(parent, "origin", xyz=" ".join(map(_num, xyz)), rpy=" ".join(map(_num, rpy)))


def _shape(link, tag: str, kind: str, attributes: dict, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> None:
    element = ET.SubElement(link, tag)
    _origin(element, xyz, rpy)
    geometry = ET.SubElement(element, "geometry")
    ET.SubElement(geometry, kind, {k: v if isinstance(v, str) else _num(v) for k, v in attributes.items()})


def _inertial(link, mass: float, diagonal, xyz=(0.0, 0.0, 0.0)) -> None:
    element = ET.SubElement(link, "inertial")
    _origin(element, xyz)
    ET.SubElement(element, "mass", value=_num(mass))
    ixx, iyy, izz = diagonal
    ET.SubElement(element, "inertia", ixx=_num(ixx), ixy="0", ixz="0", iyy=_num(iyy), iyz="0", izz=_num(izz))


def _joint(root, name: str, kind: str, parent: str, child: str, xyz, rpy=(0.0, 0.0, 0.0), axis=None):
    joint = ET.SubElement(root, "joint", name=name, type=kind)
    _origin(joint, xyz, rpy)
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    if axis is not None:
        ET.SubElement(joint, "axis", xyz=" ".join(map(_num, axis)))
    return joint
