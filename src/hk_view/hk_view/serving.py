"""Where the live viewer serves, checked before a graph starts. Imports no rclpy."""
from __future__ import annotations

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
