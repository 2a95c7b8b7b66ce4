"""The live view in Foxglove (run_graph.py --foxglove): a WebSocket client sees every topic of the running graph
byte for byte as the bag recorded it, and the 3D scene at the recorded poses; a second client can join mid-run, a
client that sends garbage harms nothing, a client that stops reading holds no step, the viewer also watches a
graph it was not started with, and a port in use is refused at once."""
import json
import os
import signal
import socket
import subprocess
import sys
import time
from collections import Counter

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.serialization import deserialize_message
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import connect

from graph_helpers import ROOT, TOPICS, start_graph, wait_graph_info
from hk_bringup.bag import read_bag
from hk_bringup.results import columns, read_trace
from hk_common import cdr
from hk_common.discovery import configure_discovery
from hk_common.topics import STANDARD_TOPICS
from hk_view.client import Client, free_port, wait_listening
from hk_view.decode import decode

pytestmark = [pytest.mark.graph, pytest.mark.timeout(300)]

FLOAT_TOPICS = {f"/hk/{t}" for t in TOPICS}
STANDARD = {f"/hk/{t}" for t in STANDARD_TOPICS}
CHANNELS = FLOAT_TOPICS | STANDARD | {"/clock", "/diagnostics", "/hk/scene", "/hk/trace", "/hk/tf"}
DT_NS = 100_000_000                         # one control step: 0.1 s of simulated time


def recorded(bag_dir):
    """The bag's graph messages by (topic, step) (/clock by its time in ns), and the poses by step."""
    out, poses = {}, {}
    for topic, _, raw in read_bag(bag_dir):
        if topic in FLOAT_TOPICS:
            data = cdr.decode(raw)
            out[(topic, int(data[0]))] = raw
            if topic == "/hk/pose":
                poses[int(data[0])] = data[2:5]
        elif topic == "/clock":
            out[(topic, cdr.decode_clock(raw))] = raw
    return out, poses


def check_against_recording(client: Client, bag_dir) -> Counter:
    """Every message the client received is the recorded one of its step, stamped with that step's simulated
    time; every transform puts the robot at the recorded pose. Returns the count per topic."""
    bag, poses = recorded(bag_dir)
    tf_schema = client.schema("/hk/tf")
    seen = Counter()
    for topic, log_time, payload in client.messages:
        seen[topic] += 1
        if topic in FLOAT_TOPICS:
            step = int(cdr.decode(payload)[0])
            assert log_time == step * DT_NS and bag[(topic, step)] == payload, (topic, step)
        elif topic == "/clock":
            assert bag[(topic, log_time)] == payload
        elif topic == "/hk/tf":
            (tf,) = decode(*tf_schema, payload).transforms
            x, y, yaw = poses[log_time // DT_NS]
            assert (tf.translation.x, tf.translation.y) == (x, y) and log_time % DT_NS == 0
    return seen


def watching(port: int, proc, seconds: float) -> Client:
    """A client that has connected to the run's viewer, subscribed to every channel and received for a while."""
    wait_listening(port, proc)
    client = Client(port)
    assert set(client.wait_channels(len(CHANNELS))) == CHANNELS
    client.subscribe_all()
    client.receive(seconds)
    return client


def assert_every_channel(seen: Counter, at_least: int) -> None:
    """Each channel that carries a message a step got at least ``at_least`` of them, a latched one (sent when it
    changes) its newest."""
    latched = {"/hk/robot_description", "/hk/markers"}
    assert all(seen[t] >= at_least for t in CHANNELS - {"/hk/h1_state", "/hk/scene", "/diagnostics", *latched}), seen
    assert all(seen[t] >= 1 for t in latched), seen


def test_a_client_sees_the_graph_as_recorded_a_second_joins_and_garbage_harms_nothing(tmp_path):
    port = free_port()
    proc = start_graph(tmp_path, "--realtime", "--factor", "10", "--steps", "1600", "--foxglove", str(port))
    first = watching(port, proc, 3.0)
    before = len(first.messages)

    # Garbage: bytes that are no WebSocket handshake, messages the protocol does not know, broken framing.
    with socket.create_connection(("127.0.0.1", port), timeout=5) as raw:
        raw.sendall(b"\x16\x03\x01\x00\xffnot a handshake\r\n\r\n")
        while raw.recv(4096):            # (an HTTP error, then the end)
            pass
    with pytest.raises(InvalidStatus, match="400"):      # the protocol's former name: foxglove-sdk speaks the new
        connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.websocket.v1"], open_timeout=10)
    bad = Client(port)
    bad.wait_channels(len(CHANNELS))
    for junk in ("not json", b"\xff\x00\x01", json.dumps({"op": "nosuch"}), json.dumps({"op": "subscribe"})):
        bad.ws.send(junk)
    bad.receive(1.0)
    assert bad.statuses and all(s["level"] == 2 for s in bad.statuses)      # answered with errors
    bad.ws.socket.sendall(b"\xff" * 64)                                      # not a WebSocket frame at all
    with pytest.raises(ConnectionClosed):
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            bad.ws.recv(timeout=1)
    # A second client mid-run gets the world and the whole trace of the last minute at once.
    second = watching(port, proc, 2.0)
    first.receive(2.0)
    first.close()
    second.close()
    assert proc.wait(timeout=120) == 0, proc.stderr.read()

    assert len(first.messages) > before + 100                # the first client went on receiving
    seen = check_against_recording(first, tmp_path / "bag")
    assert_every_channel(seen, 30)
    assert seen["/hk/h1_state"] >= 1 and seen["/hk/scene"] >= 1
    reporting = {s.name for t, _, p in first.messages if t == "/diagnostics"
                 for s in deserialize_message(p, DiagnosticArray).status}
    assert {"/hk/hk_sim", "/hk/hk_h1", "/hk/hk_h2"} <= reporting, reporting
    check_against_recording(second, tmp_path / "bag")
    scene_schema, trace_schema = second.schema("/hk/scene"), second.schema("/hk/trace")
    worlds = [decode(*scene_schema, p) for t, _, p in second.messages if t == "/hk/scene"]
    assert worlds and [e.id for e in worlds[0].entities][:2] == ["arena", "goal/0"]
    first_trace = next(decode(*trace_schema, p) for t, _, p in second.messages if t == "/hk/trace")
    stamp = first_trace.entities[0].timestamp
    step = (stamp.seconds * 10 ** 9 + stamp.nanos) // DT_NS
    segments = sorted(int(e.id.split("/")[1]) for e in first_trace.entities)
    assert segments == list(range(segments[0], step // 10 + 1)) and segments[0] * 10 <= max(0, step - 600)
    assert first.times and first.times == sorted(first.times)     # the server's clock: simulated time


def test_the_live_view_of_a_composed_graph(tmp_path):
    port = free_port()
    proc = start_graph(tmp_path, "--composed", "--realtime", "--factor", "10", "--steps", "900",
                       "--foxglove", str(port))
    client = watching(port, proc, 4.0)
    client.close()
    assert proc.wait(timeout=120) == 0, proc.stderr.read()
    assert_every_channel(check_against_recording(client, tmp_path / "bag"), 20)


def test_a_client_that_stops_reading_holds_no_lockstep_step(tmp_path):
    port = free_port()
    proc = start_graph(tmp_path, "--steps", "2500", "--foxglove", str(port))
    client = watching(port, proc, 0.5)
    assert client.messages
    # Reads nothing more until the run is over: its queue fills, the server's backlog for it overflows.
    assert proc.wait(timeout=150) == 0, proc.stderr.read()
    client.close()
    trace = read_trace(tmp_path / "trajectory.csv")
    assert len(trace) == 2500 and columns(trace, "step")[-1, 0] == 2499


def test_the_viewer_on_its_own_against_a_running_graph(tmp_path):
    """python -m hk_view.node watches any graph that keeps the topic contract: it subscribes (best effort) to what
    its clients ask for, and takes the newest at its rate."""
    proc = start_graph(tmp_path, "--realtime", "--factor", "10", "--steps", "1500")
    info = wait_graph_info(tmp_path, proc)
    port = free_port()
    env = {**os.environ, "ROS_DOMAIN_ID": str(info["domain_id"])}
    configure_discovery(env)
    viewer = subprocess.Popen([sys.executable, "-m", "hk_view.node", "--ros-args", "-r", "__ns:=/hk",
                               "--params-file", str(tmp_path / "config.yaml"), "-p", f"port:={port}"],
                              env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        client = watching(port, viewer, 5.0)
        client.close()
    finally:
        viewer.send_signal(signal.SIGINT)
        log = viewer.communicate(timeout=30)[0]
    assert proc.wait(timeout=120) == 0, proc.stderr.read()
    assert "reads /hk/pose, /hk/task" in log, log
    assert_every_channel(check_against_recording(client, tmp_path / "bag"), 20)


def test_a_port_in_use_is_refused_before_anything_starts(tmp_path):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        t0 = time.monotonic()
        out = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--run-dir", str(tmp_path),
                              "--foxglove", str(port), "--steps", "10"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and f"cannot listen on 127.0.0.1:{port}" in out.stderr
    assert time.monotonic() - t0 < 30 and not (tmp_path / "graph.json").exists()
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--foxglove-host", "0.0.0.0"],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "add --foxglove" in bad.stderr
