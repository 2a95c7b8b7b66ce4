"""A minimal Foxglove WebSocket client, written from the protocol with websockets' sync client: what the tests and
bench.py use to watch a live view as Foxglove would (connect, read the advertised channels, subscribe, receive)."""
from __future__ import annotations

import base64
import json
import socket
import struct
import time

from websockets.sync.client import connect

SUBPROTOCOL = "foxglove.sdk.v1"      # what foxglove-sdk's server speaks (the protocol's former foxglove.websocket.v1)
MESSAGE_DATA, TIME = 1, 2            # the server's binary opcodes


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_listening(port: int, proc, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise AssertionError(f"the run ended before its viewer listened ({proc.returncode}): {proc.stderr.read()}")
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return
        except OSError:
            time.sleep(0.2)
    raise AssertionError(f"nothing listens on port {port}")


class Client:
    """Connects, reads the advertised channels, subscribes and collects (topic, log time, payload)."""

    def __init__(self, port: int):
        self.ws = connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL], max_size=None,
                          open_timeout=10).__enter__()          # (closed by close())
        self.channels: dict[int, dict] = {}
        self.subscribed: dict[int, int] = {}        # subscription id -> channel id
        self.messages: list[tuple[str, int, bytes]] = []
        self.statuses: list[dict] = []
        self.times: list[int] = []

    def wait_channels(self, count: int, timeout: float = 10.0) -> dict[str, dict]:
        deadline = time.monotonic() + timeout
        while len(self.channels) < count and time.monotonic() < deadline:
            self.receive(0.5)
        return {c["topic"]: c for c in self.channels.values()}

    def subscribe_all(self) -> None:
        subs = [{"id": i, "channelId": cid} for i, cid in enumerate(sorted(self.channels))]
        self.subscribed = {s["id"]: s["channelId"] for s in subs}
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def receive(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while (left := deadline - time.monotonic()) > 0:
            try:
                frame = self.ws.recv(timeout=left)
            except TimeoutError:
                return
            if isinstance(frame, str):
                msg = json.loads(frame)
                if msg["op"] == "advertise":
                    self.channels.update({c["id"]: c for c in msg["channels"]})
                elif msg["op"] == "status":
                    self.statuses.append(msg)
            elif frame[0] == MESSAGE_DATA:
                sub, log_time = struct.unpack_from("<IQ", frame, 1)
                self.messages.append((self.channels[self.subscribed[sub]]["topic"], log_time, frame[13:]))
            elif frame[0] == TIME:
                self.times.append(struct.unpack_from("<Q", frame, 1)[0])

    def schema(self, topic: str) -> tuple[str, bytes]:
        """(name, data) of a protobuf channel's schema."""
        c = next(c for c in self.channels.values() if c["topic"] == topic)
        return c["schemaName"], base64.b64decode(c["schema"])

    def close(self) -> None:
        self.ws.close()
