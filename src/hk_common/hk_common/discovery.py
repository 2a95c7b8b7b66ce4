"""DDS discovery settings shared by every participant of a graph: set before rclpy.init() (and inherited by the
node processes). Imports no rclpy.

A graph run also keeps its traffic to itself: its readers of the graph's topics sit in a DDS partition of the run's
own, its writers in that partition and in the default one. So tools outside the graph (ros2 CLI, Foxglove, an
observer) read every topic as usual, while nothing published from outside (a replayed bag, a user's test
publisher, another run's stray node) ever reaches a node, the recorder or the supervisor: DDS does not match a
writer of the default partition to a reader of the run's. (rclpy gives no publisher identity with a message, so
this is where a foreign message can be kept out; rmw_fastrtps takes an endpoint's partitions from the Fast DDS
profile named after its topic.)
"""
from __future__ import annotations

import os
import re
from pathlib import Path
from xml.sax.saxutils import escape

PROFILE = Path(__file__).with_name("fastdds_profile.xml")
PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")   # Fast DDS 2.x, 3.x
DISCOVERY_VARIABLES = ("ROS_AUTOMATIC_DISCOVERY_RANGE", *PROFILE_VARIABLES)     # what configure_discovery sets
_PARTITION = re.compile(r"^[A-Za-z0-9_-]{1,64}$")


def own_profile(environ=os.environ) -> bool:
    """Whether the user set a Fast DDS profile file of their own (then it is theirs, and a run is not isolated)."""
    return any(environ.get(v) and Path(environ[v]) != PROFILE and not Path(environ[v]).name.startswith("hk_run_")
               for v in PROFILE_VARIABLES)


def configure_discovery(environ=os.environ, partition: str | None = None, topics=(), profile_dir: Path | None = None
                        ) -> Path | None:
    """Discovery on this host only, and the quick-announcing Fast DDS profile, unless the user chose otherwise.

    With ``partition`` (and ``topics``, fully qualified), the profile written into ``profile_dir`` also puts the
    graph's endpoints of those topics in that partition as the module's doc says; returns that file (None when
    the user's own profile is in force, or without a partition)."""
    environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    if own_profile(environ):
        return None
    path = PROFILE
    if partition is not None:
        if not _PARTITION.match(partition):
            raise ValueError(f"a run's partition is 1-64 letters, digits, _ or -, got {partition!r}")
        path = Path(profile_dir) / f"hk_run_{partition}.xml"
        path.write_text(run_profile(partition, topics))
    for v in PROFILE_VARIABLES:
        environ[v] = str(path)
    return path if partition is not None else None


def run_profile(partition: str, topics) -> str:
    """The quick-discovery profile plus, for each topic, a writer in the default partition and ``partition``
    and a reader in ``partition`` only (with the default writer's heartbeat, which a named profile replaces)."""
    base = PROFILE.read_text()
    heartbeat = re.search(r"<times>.*?</times>", base, re.S).group(0)
    entries = []
    for topic in topics:
        name = escape(topic, {'"': "&quot;"})
        entries.append(
            f'  <data_writer profile_name="{name}">\n    {heartbeat}\n'
            f'    <propertiesPolicy><properties><property><name>partitions</name><value>;{partition}</value>'
            f'</property></properties></propertiesPolicy>\n  </data_writer>\n'
            f'  <data_reader profile_name="{name}">\n'
            f'    <propertiesPolicy><properties><property><name>partitions</name><value>{partition}</value>'
            f'</property></properties></propertiesPolicy>\n  </data_reader>')
    return base.replace("</profiles>", "\n".join(entries) + "\n</profiles>")
