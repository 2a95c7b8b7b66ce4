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

from .bodies import body_class

BASE, CHASSIS = "base_link", "chassis"


def robot_urdf(cfg) -> str:
    """The URDF (XML text) of the body the configuration's `robot` key names (its links and joints: the body's
    ``urdf``, with the body's parameters from ``cfg``)."""
    root = ET.Element("robot", name=cfg.robot)
    ET.SubElement(root, "link", name=BASE)
    body_class(cfg.robot).urdf(root, cfg)
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


# The elements a body's ``urdf`` is made of.
def capsule_inertia(mass: float, radius: float, length: float) -> tuple[float, float, float]:
    """Ixx, Iyy, Izz of a solid capsule of uniform density with its axis along x."""
    cylinder = math.pi * radius ** 2 * length
    ball = 4 / 3 * math.pi * radius ** 3
    mc, mb = mass * cylinder / (cylinder + ball), mass * ball / (cylinder + ball)
    axial = mc * radius ** 2 / 2 + mb * 2 / 5 * radius ** 2
    # each half sphere's centre of mass lies 3r/8 from the flat face; parallel axis to the capsule's centre
    across = (mc * (3 * radius ** 2 + length ** 2) / 12
              + mb * (2 / 5 * radius ** 2 + length ** 2 / 4 + 3 * radius * length / 8))
    return axial, across, across


def num(v: float) -> str:
    return repr(float(v))


def origin(parent, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> None:
    ET.SubElement(parent, "origin", xyz=" ".join(map(num, xyz)), rpy=" ".join(map(num, rpy)))


def shape(link, tag: str, kind: str, attributes: dict, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> None:
    element = ET.SubElement(link, tag)
    origin(element, xyz, rpy)
    geometry = ET.SubElement(element, "geometry")
    ET.SubElement(geometry, kind, {k: v if isinstance(v, str) else num(v) for k, v in attributes.items()})


def inertial(link, mass: float, diagonal, xyz=(0.0, 0.0, 0.0)) -> None:
    element = ET.SubElement(link, "inertial")
    origin(element, xyz)
    ET.SubElement(element, "mass", value=num(mass))
    ixx, iyy, izz = diagonal
    ET.SubElement(element, "inertia", ixx=num(ixx), ixy="0", ixz="0", iyy=num(iyy), iyz="0", izz=num(izz))


def joint(root, name: str, kind: str, parent: str, child: str, xyz, rpy=(0.0, 0.0, 0.0), axis=None):
    joint = ET.SubElement(root, "joint", name=name, type=kind)
    origin(joint, xyz, rpy)
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    if axis is not None:
        ET.SubElement(joint, "axis", xyz=" ".join(map(num, axis)))
    return joint
