"""One hkros2.py call against a running graph, beside the floors of rclpy's start and node discovery."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from .common import ROOT, bench, timed

NODE_DISCOVERY_FLOOR = """
import json, sys
import rclpy
from hk_common.discovery import configure_discovery
configure_discovery()
info = json.load(open(sys.argv[1]))
rclpy.init(domain_id=info["domain_id"])
node = rclpy.create_node("floor")
want = {(n, info["namespace"]) for n in info["nodes"]}
while not want <= set(node.get_node_names_and_namespaces()):
    rclpy.spin_once(node, timeout_sec=0.01)
"""


@bench
def cli(args) -> dict:
    """Wall time of one hkros2.py call against a graph that is up (real time at factor 1, so the machine is
    otherwise idle), beside the floors: a Python process that only starts rclpy and makes a node, and one that
    also waits until it sees the graph's nodes."""
    import tempfile
    floor = "import rclpy; rclpy.init(); rclpy.create_node('floor'); rclpy.shutdown()"
    out = {"floor_rclpy_start_s": timed(lambda: subprocess.run([sys.executable, "-c", floor], check=True),
                                        args.repeats)}
    with tempfile.TemporaryDirectory() as tmp:
        graph = subprocess.Popen([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--quiet", "--realtime",
                                  "--steps", "100000", "--run-dir", tmp], start_new_session=True)
        try:
            while not (Path(tmp) / "graph.json").exists():
                time.sleep(0.1)
            time.sleep(3.0)                                  # the graph up and stepping
            out["floor_node_discovery_s"] = timed(lambda: subprocess.run(
                [sys.executable, "-c", NODE_DISCOVERY_FLOOR, str(Path(tmp) / "graph.json")], check=True),
                args.repeats)
            for verb in (["node", "list"], ["topic", "list"], ["param", "get", "/hk/hk_h1", "eps"]):
                cmd = [sys.executable, str(ROOT / "scripts" / "hkros2.py"), "--run", tmp, *verb]
                out[f"{'_'.join(verb[:2])}_s"] = timed(lambda: subprocess.run(cmd, check=True, capture_output=True),
                                                       args.repeats)
        finally:
            os.killpg(graph.pid, signal.SIGINT)
            graph.wait(timeout=30)
    out["target"] = "each call under 1.5 s (node list: at most its floor, node discovery, plus 0.3 s)"
    return out
