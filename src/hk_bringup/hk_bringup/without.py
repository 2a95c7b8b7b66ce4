"""The guarantees a run can be measured without: ``run_graph.py --without NAME[,NAME]`` leaves them out, so that
scripts/benchmarks/features.py can set what each costs the step against the same run with it. The run's
summary.json lists what it ran without (``without``); such a run lacks what they guarantee (README: What a run
directory guarantees), so it is for measuring only. Imports no rclpy."""
from __future__ import annotations

from hk_common.config import ConfigError

FEATURES = {
    "views": "the standard views (joint_states, odom, markers), published and recorded every step",
    "partition": "the run's own DDS partition, which keeps what is published outside the graph from its readers",
    "parameter_events": "the recording of the graph nodes' /parameter_events (every change made while it runs)",
}


def parse_without(text: str) -> tuple[str, ...]:
    """The feature names of a --without value (comma-separated, each once); ConfigError naming a wrong one."""
    names = tuple(dict.fromkeys(n.strip() for n in text.split(",") if n.strip()))
    unknown = [n for n in names if n not in FEATURES]
    if not names:
        raise ConfigError(f"--without needs the name of one or more of {', '.join(FEATURES)}")
    if unknown:
        raise ConfigError(f"--without {text!r}: {', '.join(map(repr, unknown))} is not one of {', '.join(FEATURES)}")
    return names
