"""Which Foxglove clients the live viewer lets in: the WebSocket subprotocol each offers (the Foxglove app and
Lichtblick from its PR #819 offer foxglove.sdk.v1; older Lichtblick releases and @foxglove/ws-protocol's client
only the legacy foxglove.websocket.v1), and the one line a refused client leaves in the viewer's output."""
import os
import subprocess
import sys

import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from hk_view.client import free_port, wait_listening

pytestmark = pytest.mark.timeout(120)
OFFERS = {   # the subprotocols a client offers -> whether the viewer lets it in
    ("foxglove.sdk.v1",): True,
    ("foxglove.websocket.v1", "foxglove.sdk.v1"): True,
    ("foxglove.sdk.v1", "foxglove.websocket.v1"): True,
    ("foxglove.websocket.v1",): False,
    (): False,
}


def test_each_client_is_let_in_or_refused_with_a_line_that_says_why():
    port = free_port()
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"}      # the viewer alone, no graph
    viewer = subprocess.Popen([sys.executable, "-m", "hk_view.node", "--ros-args", "-r", "__ns:=/hk", "-p",
                               f"port:={port}", "-p", "motors:=[fl,fr,rl,rr]"], env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True)
    try:
        wait_listening(port, viewer)
        for offer, admitted in OFFERS.items():
            if admitted:
                with connect(f"ws://127.0.0.1:{port}", subprotocols=list(offer) or None, open_timeout=10) as ws:
                    assert ws.subprotocol == "foxglove.sdk.v1" and '"op":"serverInfo"' in ws.recv(timeout=10)
            else:
                with pytest.raises(InvalidStatus, match="HTTP 400"):
                    connect(f"ws://127.0.0.1:{port}", subprotocols=list(offer) or None, open_timeout=10)
    finally:
        viewer.terminate()
        output = viewer.communicate(timeout=30)[0]
    refused = [line for line in output.splitlines() if "was refused" in line]
    assert len(refused) == 3, output        # the two above, and wait_listening's bare TCP probe
    assert all("[WARN]" in line and "subprotocol foxglove.sdk.v1" in line and "README" in line for line in refused)
