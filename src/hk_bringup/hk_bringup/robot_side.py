"""The supervisor's hold on a robot: it drives the robot bridge's lifecycle (configure and activate before the
start, deactivate at the end: the bridge commands zero and holds it), and it commands zero on the robot's own
command topic itself whenever the run ends, so that the wheels stop when the bridge itself has died (a SIGKILL, an
OOM kill, a crash in a C extension): a forward_command_controller keeps its last command for ever.
"""
from __future__ import annotations

import time
from collections.abc import Callable

from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState

from hk_robot.command import CommandSender

from .processes import GraphError

BRIDGE = "hk_sim"                     # the bridge takes the simulator's place and name
ACKED_S = 0.5                         # how long the zero may take to reach the robot before the run goes on


class RobotSide:
    def __init__(self, node, bridge_params, namespace: str):
        self.command = CommandSender(node, bridge_params)
        self.lifecycle = node.create_client(ChangeState, f"{namespace}/{BRIDGE}/change_state")

    def activate(self, spin: Callable[[], None], deadline: float) -> None:
        """Configure and activate the bridge (GraphError if it refuses, or does not answer by ``deadline``)."""
        while not self.lifecycle.service_is_ready():
            if time.monotonic() > deadline:
                raise GraphError(f"the robot bridge's lifecycle service {self.lifecycle.srv_name} did not come up")
            spin()
        for transition in (Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_ACTIVATE):
            if not self.change(transition, spin, deadline):
                raise GraphError(f"the robot bridge refused the lifecycle transition {transition} "
                                 f"(see logs/{BRIDGE}.log)")

    def change(self, transition: int, spin: Callable[[], None], deadline: float) -> bool:
        future = self.lifecycle.call_async(ChangeState.Request(transition=Transition(id=transition)))
        while not future.done():
            if time.monotonic() > deadline:
                return False
            spin()
        return future.result().success

    def stop(self, spin: Callable[[], None] | None, bridge_alive: bool) -> None:
        """At the end of the run, whatever ended it: the bridge deactivated if it is alive (it commands zero), and
        zero on the robot's topic from here in any case."""
        if bridge_alive and spin is not None:
            self.change(Transition.TRANSITION_DEACTIVATE, spin, time.monotonic() + 1.0)
        self.command.zero()
        self.command.wait_acked(ACKED_S)
