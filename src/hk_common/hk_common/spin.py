"""Running nodes: one events executor, and a clean shutdown on Ctrl-C or SIGTERM."""
from __future__ import annotations

from collections.abc import Callable, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node


def spin_nodes(factories: Sequence[Callable[[], Node]], args=None) -> int:
    """Make the nodes, spin them on one events executor, and shut down cleanly on Ctrl-C or SIGTERM (each
    node's ``close()`` runs, e.g. to save what it learned). A node that cannot start raises SystemExit."""
    rclpy.init(args=args)
    nodes = []
    try:
        for make in factories:
            nodes.append(make())
        executor = make_executor()
        for node in nodes:
            executor.add_node(node)
        # rclpy 7.1's EventsExecutor.spin() never serves services (parameters, ~/start); spin_once() does.
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.5)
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
