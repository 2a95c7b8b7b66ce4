"""Running nodes: one events executor, and a clean shutdown on Ctrl-C or SIGTERM."""
from __future__ import annotations

import signal
from collections.abc import Callable, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from . import intra

# In-process messages delivered between two executor rounds (hk_common.intra): about 10 lock-step steps, so that
# services, timers and DDS are served every few milliseconds.
DRAIN_BUDGET = 100


def spin_nodes(factories: Sequence[Callable[[], Node]], args=None) -> int:
    """Make the nodes, spin them on one events executor, and shut down cleanly on Ctrl-C or SIGTERM (each
    node's ``close()`` runs, e.g. to save what it learned). A node that cannot start raises SystemExit."""
    # Ctrl-C and SIGTERM are noted and end the spin between callbacks, with the context still valid, so that
    # close() can still log (rclpy's own handler would shut the context down at once, even inside a callback).
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: stop.append(signum))
    nodes = []
    try:
        for make in factories:
            nodes.append(make())
        executor = make_executor()
        for node in nodes:
            executor.add_node(node)
        bus = intra.current()
        waiting = False
        # rclpy 7.1's EventsExecutor.spin() never serves services (parameters, ~/start); spin_once() does, one
        # event at a time. In a container, a message that also went out to a subscriber elsewhere comes back over
        # DDS to each local reader: as many events more a round, or they would pile up without bound.
        while rclpy.ok() and not stop:
            executor.spin_once(timeout_sec=0.0 if waiting else 0.25)
            for _ in range(bus.take_copies() if bus is not None else 0):
                executor.spin_once(timeout_sec=0.0)
            waiting = bus is not None and bus.drain(DRAIN_BUDGET)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in reversed(nodes):
            close = getattr(node, "close", None)
            if close:
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def spin_node(node_factory: Callable[[], Node], args=None) -> int:
    """main() of every node."""
    return spin_nodes([node_factory], args)


def make_executor():
    """rclpy's EventsExecutor: 10x the single-threaded executor's rate for small messages (measured on the rclpy
    wheels this project pins)."""
    from rclpy.experimental import EventsExecutor
    return EventsExecutor()
