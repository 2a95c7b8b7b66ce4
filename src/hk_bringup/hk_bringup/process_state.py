"""What a run changes in the process that supervises it, given back at its end: environment variables (the run's
ROS_DOMAIN_ID and DDS profile) and signal handlers (the supervisor's own for SIGINT and SIGTERM), so that a second
run, or whatever the process does next, starts from what was there before. Imports no rclpy."""
from __future__ import annotations

import os
import signal
from collections.abc import Iterable, Iterator
from contextlib import contextmanager

SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextmanager
def kept(variables: Iterable[str], signals: Iterable[int] = SIGNALS) -> Iterator[None]:
    """Within the block the variables and the signals' handlers may change; after it they are as before (a
    variable that was unset is unset again)."""
    env = {v: os.environ.get(v) for v in variables}
    handlers = {s: signal.getsignal(s) for s in signals}
    try:
        yield
    finally:
        for variable, value in env.items():
            if value is None:
                os.environ.pop(variable, None)
            else:
                os.environ[variable] = value
        for s, handler in handlers.items():
            signal.signal(s, handler)
