"""Where the live viewer serves, checked before a graph starts. Imports no rclpy."""
from __future__ import annotations

import logging
import socket

from hk_common.config import ConfigError

VIEWER = "hk_viewer"          # the viewer's node name
DEFAULT_PORT = 8765           # Foxglove's default for a WebSocket connection
DEFAULT_HOST = "127.0.0.1"    # this machine only, unless asked


def check_port(host: str, port: int) -> None:
    """ConfigError if a server cannot listen on ``host``:``port`` now (taken by another program, or not an
    address of this machine). As the server binds (SO_REUSEADDR), so only a listener in the way counts."""
    if not 1 <= port <= 65535:
        raise ConfigError(f"--foxglove {port}: a port is 1..65535")
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as err:
        raise ConfigError(f"--foxglove-host {host!r}: not an address ({err.strerror})") from None
    family, _, _, _, address = infos[0]
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind(address)
        except OSError as err:
            raise ConfigError(f"the live view cannot listen on {host}:{port}: {err.strerror} (another viewer or "
                              f"Foxglove bridge? choose another port: --foxglove PORT)") from None


SUBPROTOCOL = "foxglove.sdk.v1"     # the only WebSocket subprotocol foxglove-sdk's server accepts
REFUSED = ("a Foxglove client at {peer} was refused: its WebSocket handshake failed (the server speaks only the "
           f"subprotocol {SUBPROTOCOL}: the Foxglove app does, Lichtblick from its PR #819 on; the README lists "
           "the clients)")


class RefusedClients(logging.Handler):
    """The SDK's log of a refused client ("Dropping client HOST:PORT: handshake failed", logger
    foxglove.websocket.server) as one line that says why, handed to ``say``; its other records to ``say`` as
    they are."""

    def __init__(self, say):
        super().__init__()
        self.say = say

    def emit(self, record: logging.LogRecord) -> None:
        text = record.getMessage()
        if text.startswith("Dropping client ") and text.endswith("handshake failed"):
            text = REFUSED.format(peer=text[len("Dropping client "):].split(": ")[0])
        self.say(record.levelno, text)
