"""Calling a service from outside the graph, robust to a lost answer.

A client is "ready" once the server's request reader has matched it; the server's response writer may match the
client's response reader later. Fast DDS waits a short while for that match before it sends a response, then drops
it, so on a loaded machine the first answer to a new client can be lost. A request that got no answer is therefore
sent again (only idempotent requests belong here: parameter queries and sets, not ``~/start``)."""
from __future__ import annotations

import time

RESEND_AFTER_S = 1.0


class ServiceTimeout(RuntimeError):
    """The service was not discovered, or never answered, within the time given."""


def call_idempotent(client, request, spin_once, timeout: float, resend_after: float = RESEND_AFTER_S):
    """The response to ``request`` on ``client``, sending it again each ``resend_after`` seconds without an answer.
    ``spin_once(seconds)`` serves the client's node; raises ServiceTimeout after ``timeout`` seconds."""
    end = time.monotonic() + timeout
    while not client.service_is_ready():          # (rclpy's wait_for_service looks only every 0.25 s)
        if time.monotonic() > end:
            raise ServiceTimeout(f"no such node or service: {client.srv_name}")
        spin_once(0.01)
    while time.monotonic() < end:
        future = client.call_async(request)
        resend_at = min(time.monotonic() + resend_after, end)
        while not future.done() and time.monotonic() < resend_at:
            spin_once(0.02)
        if future.done():
            return future.result()
        client.remove_pending_request(future)
    raise ServiceTimeout(f"{client.srv_name} did not answer within {timeout:g} s")
