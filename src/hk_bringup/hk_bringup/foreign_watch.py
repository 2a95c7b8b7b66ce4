"""Publishers outside the graph on its topics, as the supervisor watches for them: each named as it shows (the
run's DDS partition keeps its messages out of the run), and what they send counted from outside the partition
by hk_bringup.foreign_counter, started once the first one shows. Imports rclpy only through the node it is given.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from collections import Counter
from collections.abc import Callable
from pathlib import Path

from hk_common.discovery import PROFILE, PROFILE_VARIABLES

from .bag import BagError, read_bag
from .foreign_counter import digest, foreign_messages
from .processes import die_with_parent


class ForeignWatch:
    """The graph's topics (fully qualified) and its own nodes; ``publishers``: topic -> the foreign ones seen on
    it; ``messages``: topic -> how many of theirs the recording does not hold (after ``count``)."""

    def __init__(self, topics: list[str], own: set[str], run_dir: Path, clock: str,
                 progress: Callable[[str], None]):
        self.topics, self.own, self.run_dir, self.clock, self.progress = topics, own, run_dir, clock, progress
        self.publishers: dict[str, list[str]] = {}
        self.messages: dict[str, int] = {}
        self.counter: subprocess.Popen | None = None

    def note(self, node) -> None:
        """Remember every publisher of a graph topic that is not a node of the graph; start the counter at the
        first."""
        for topic in self.topics:
            for info in node.get_publishers_info_by_topic(topic):
                who = f"{info.node_namespace.rstrip('/')}/{info.node_name}"
                if who not in self.own and who not in self.publishers.get(topic, []):
                    self.publishers.setdefault(topic, []).append(who)
                    self.progress(f"warning: a publisher outside the graph on {topic} ({who}); its messages do "
                                  f"not reach the run")
        if self.publishers and self.counter is None:
            self.start_counter()

    def start_counter(self) -> None:
        """Count what the foreign publishers send, from outside the run's partition, on every topic of the graph
        from now on."""
        env = os.environ.copy()
        for variable in PROFILE_VARIABLES:
            env[variable] = str(PROFILE)
        logs = self.run_dir / "logs"
        with open(logs / "foreign_counter.log", "w") as log:
            self.counter = subprocess.Popen([sys.executable, "-m", "hk_bringup.foreign_counter",
                                             str(logs / "foreign_seen.json"), *self.topics, self.clock], env=env,
                                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=log,
                                            preexec_fn=die_with_parent)

    def count(self) -> None:
        """With the bag closed: the messages the counter saw that the recording does not hold, per topic."""
        if self.counter is None:
            return
        self.counter.send_signal(signal.SIGINT)
        try:
            self.counter.wait(timeout=10)
            seen = json.loads((self.run_dir / "logs" / "foreign_seen.json").read_text())
            recorded: dict[str, Counter] = {}
            for topic, _, raw in read_bag(self.run_dir / "bag", recover=True):
                if topic in seen:
                    recorded.setdefault(topic, Counter())[digest(raw)] += 1
        except (subprocess.TimeoutExpired, OSError, ValueError, BagError) as err:
            self.counter.kill()
            self.progress(f"warning: the foreign messages could not be counted: {err}")
            return
        self.messages = foreign_messages(seen, recorded)
