"""When a lock-step graph may start: read from the DDS graph itself, so that any node that keeps the topic contract
counts, whether or not it is one of the project's. Imports no rclpy: the supervisor fills a GraphView from
rclpy's graph API and asks ``problems``.

In lock-step the first message of a run is sent once, to the subscribers its publisher has matched by then; one
that is lost stalls the run. So the graph starts only when
- every node of the graph description is discovered, and the simulator's start service answers;
- every topic of the paradigm's data flow has a publisher and a reader besides the recorder;
- the recorder has matched every publisher of every topic and of /clock (so the bag misses nothing);
- every node that sends /diagnostics (the project's nodes do) reports each of its outputs matched to every
  subscription the graph shows on it: for those publishers the match is known, not assumed;
- each ``wait_for`` pattern has its count of outside subscribers (observers of the user's) on every topic it
  names;
and all of this has held for a settling time, in which the publishers of nodes that say nothing about their
matches (a user's minimal node) complete the matches that discovery has begun.
"""
from __future__ import annotations

import fnmatch
from dataclasses import dataclass, field

from hk_common.dataflow import HOLD_TOPICS, needed

RECORDER = "hk_recorder"
SETTLE_S = 0.5          # s the graph must look ready before the start: far above a local match's milliseconds


@dataclass
class GraphView:
    """What one participant sees of the graph, topics relative to the graph's namespace."""
    nodes: set[str]                                              # node names in the namespace
    publishers: dict[str, list[str]] = field(default_factory=dict)    # topic (or /clock) -> publishing nodes
    subscribers: dict[str, list[str]] = field(default_factory=dict)   # topic -> names of its subscribing nodes
    recorder_matched: dict[str, int] = field(default_factory=dict)    # topic -> publishers the recorder matched
    reports: dict[str, dict[str, str]] = field(default_factory=dict)  # node -> its latest /diagnostics values
    diagnostics: set[str] = field(default_factory=set)                # nodes that publish /diagnostics
    start_ready: bool = False


def parse_wait_for(text: str) -> tuple[str, int]:
    """'PATTERN' or 'PATTERN=N' (N outside subscribers, default 1); ValueError with the reason."""
    pattern, _, count = text.partition("=")
    if not pattern:
        raise ValueError(f"--wait-for {text!r}: give a topic pattern, e.g. '*' or 'pose=2'")
    try:
        n = int(count) if count else 1
    except ValueError:
        raise ValueError(f"--wait-for {text!r}: the count after '=' must be a whole number") from None
    if n < 1:
        raise ValueError(f"--wait-for {text!r}: the count must be at least 1")
    return pattern.lstrip("/"), n


def pairs(text: str) -> dict[str, int]:
    """'a=1,b=2' (as the nodes' diagnostics give counts and steps per topic) as a dict."""
    out = {}
    for item in filter(None, text.split(",")):
        key, _, value = item.partition("=")
        out[key] = int(value)
    return out


def problems(view: GraphView, nodes: set[str], paradigm: str, topics, wait_for=()) -> list[str]:
    """What keeps the graph from starting, each as a phrase for a message; empty when it may start.
    ``topics`` are all topics of the run's contract (a learning hold's among them only in a run with one),
    ``wait_for`` (pattern, count) pairs."""
    out = [f"node {n}" for n in sorted(nodes - view.nodes)]
    if not view.start_ready:
        out.append("the service hk_sim/start")
    for t in needed(paradigm, hold=bool(HOLD_TOPICS & set(topics))):      # what a step cannot do without
        if not view.publishers.get(t):
            out.append(f"a publisher of {t}")
        if not [n for n in view.subscribers.get(t, []) if n != RECORDER]:
            out.append(f"a reader of {t}")
    for t, names in view.publishers.items():          # the contract's topics and /clock
        pubs, matched = len(names), view.recorder_matched.get(t, 0)
        if matched < pubs:
            out.append(f"the recorder's match of {t} ({matched} of {pubs} publishers)")
    for n in sorted(view.diagnostics & nodes):
        report = view.reports.get(n)
        if report is None:
            out.append(f"the diagnostics of {n}")
            continue
        for t, count in pairs(report.get("subscribers", "")).items():
            want = len(view.subscribers.get(t, []))
            if count < want:
                out.append(f"{n}'s match of {t} ({count} of {want} subscribers)")
    for pattern, n in wait_for:
        for t in [t for t in topics if fnmatch.fnmatchcase(t, pattern)]:
            outside = [s for s in view.subscribers.get(t, []) if s not in nodes and s != RECORDER]
            if len(outside) < n:
                out.append(f"{n} outside subscriber(s) of {t} ({len(outside)} so far)")
    return out
