"""DDS discovery settings shared by every participant of a graph: set before rclpy.init() (and inherited by the
node processes). Imports no rclpy."""
from __future__ import annotations

import os
from pathlib import Path

PROFILE = Path(__file__).with_name("fastdds_profile.xml")
PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")   # Fast DDS 2.x, 3.x


def configure_discovery(environ=os.environ) -> None:
    """Discovery on this host only, and the quick-announcing Fast DDS profile, unless the user chose otherwise."""
    environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    if not any(environ.get(v) for v in PROFILE_VARIABLES):
        for v in PROFILE_VARIABLES:
            environ[v] = str(PROFILE)
