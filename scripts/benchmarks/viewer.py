"""The graph with the live view serving a Foxglove client, against the graph without it."""
from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import numpy as np

from .common import ROOT, bench, spread

WINDOW_START = 300         # viewer benchmark: the first step measured
# A bare process holding best-effort, keep-last-1 subscriptions to every topic of the graph on a node that nothing
# spins (as the viewer on its own does), taking nothing: what one more reader process costs the graph in DDS.
BARE_READER = """
import json, signal, sys, time
from pathlib import Path
import rclpy
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray
from hk_common.discovery import configure_discovery
run = Path(sys.argv[1])
while not (run / "graph.json").exists():
    time.sleep(0.05)
info = json.loads((run / "graph.json").read_text())
configure_discovery()
rclpy.init(domain_id=info["domain_id"])
node = rclpy.create_node("bare_reader")
qos = QoSProfile(reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST, depth=1)
subs = [node.create_subscription(Clock if t == "/clock" else Float64MultiArray, t, lambda m: None, qos, raw=True)
        for t in info["topics"]]
signal.sigwait([signal.SIGINT, signal.SIGTERM])
"""


def _watch(port: int, proc, stop, seen: list) -> None:
    """A Foxglove client subscribed to every channel, receiving until ``stop`` is set; ``seen`` gets the
    simulated time (ns) of the first pose it received."""
    from websockets.exceptions import ConnectionClosed

    from hk_view.client import Client, wait_listening
    wait_listening(port, proc)
    client = Client(port)
    client.wait_channels(14)
    client.subscribe_all()
    try:
        while not stop.is_set():
            client.receive(0.2)
            if not seen:
                seen.extend([log_time for topic, log_time, _ in client.messages if topic == "/hk/pose"][:1])
            client.messages.clear()
    except ConnectionClosed:            # the run is over: its viewer has stopped
        return
    client.close()


@bench
def viewer(args) -> dict:
    """Lock-step control steps per second of the graph with the live view (run_graph.py --foxglove) serving a
    client in this process that subscribes to every channel, and with the viewer up but no client, against the
    same graph without it, in both modes. The rate is taken from the bag's pose times over the same steps in each
    run (from step 300, after the client has subscribed, to the end), so the start-up does not count. Beside them,
    one process per node, the graph with a bare process that only subscribes to every topic as the viewer does on
    its own (.venv/bin/python -m hk_view.node): what any reader process more costs the graph.
    ``--graph-rounds`` rounds, each measuring the three once, in an order that turns with the round; median
    [min, max] of the ratios."""
    import tempfile
    import threading

    from hk_bringup.bag import read_bag
    from hk_common.cdr import decode
    from hk_view.client import free_port
    steps = args.graph_steps
    rounds: dict[str, list[float]] = {}

    def pose_times(extra: list[str], view: str) -> np.ndarray:
        """Wall time (s) of each step's pose in the bag, and the step the client first saw (or None)."""
        port, stop, seen = free_port(), threading.Event(), []
        with tempfile.TemporaryDirectory() as tmp:
            cmd = [sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--quiet", "--steps", str(steps),
                   "--run-dir", tmp, *extra] + (["--foxglove", str(port)] if view in ("idle", "client") else [])
            reader = None
            if view == "reader":                      # the run starts once the bare reader has matched
                cmd += ["--wait-for", "*"]
                reader = subprocess.Popen([sys.executable, "-c", BARE_READER, tmp])
            proc = subprocess.Popen(cmd)
            watcher = threading.Thread(target=_watch, args=(port, proc, stop, seen)) if view == "client" else None
            if watcher:
                watcher.start()
            code = proc.wait()
            if reader is not None:
                reader.send_signal(signal.SIGINT)
                reader.wait(timeout=30)
            if code != 0:
                raise SystemExit(f"bench: {' '.join(cmd)} failed")
            stop.set()
            if watcher:
                watcher.join()
            times = {int(decode(raw)[0]): t * 1e-9 for topic, t, raw in read_bag(Path(tmp) / "bag")
                     if topic == "/hk/pose"}
        first = seen[0] // 100_000_000 if seen else None
        return np.array([times[k] for k in range(steps)]), first

    for r in range(args.graph_rounds):
        for mode, extra in (("processes", []), ("composed", ["--composed"])):
            # (Composed, the viewer is in the container: a reader process outside it is another matter.)
            variants = ("none", "idle", "client", "reader") if mode == "processes" else ("none", "idle", "client")
            rate = {}
            for view in variants[r % len(variants):] + variants[:r % len(variants)]:     # each place in turn
                t, first = pose_times(extra, view)
                if view == "client" and (first is None or first >= WINDOW_START - 100):
                    raise SystemExit(f"bench: the client saw its first message at step {first}, after the "
                                     f"measured window's start ({WINDOW_START})")
                if view == "client":
                    rounds.setdefault(f"{mode}_client_from_step", []).append(float(first))
                rate[view] = (steps - 1 - WINDOW_START) / (t[-1] - t[WINDOW_START])
            rounds.setdefault(f"{mode}_steps_per_s_without", []).append(rate["none"])
            rounds.setdefault(f"{mode}_with_client_vs_without", []).append(rate["client"] / rate["none"])
            rounds.setdefault(f"{mode}_idle_viewer_vs_without", []).append(rate["idle"] / rate["none"])
            if "reader" in rate:
                rounds.setdefault(f"{mode}_bare_reader_process_vs_without", []).append(rate["reader"] / rate["none"])
    out = {"steps": steps, "rounds": args.graph_rounds}
    out.update({key: spread(values) for key, values in rounds.items()})
    out["target"] = "with the viewer and a client: at most 5 % slower (ratio >= 0.95)"
    return out
