"""ROS 2 node of H1: x^C (sensors_c) -> y^C (motors_c), with the controller's state on h1_state and, at
shutdown, in h1_state_out.

The `controller` parameter (fixed at start) picks the core from hk_h1.controllers: the paper's homeokinetic
controller by default, or another of hk_h1.controllers; the node declares that controller's parameters.
h1_state carries what the controller shows of itself (``internals``), named by its ``internal_names`` (the
homeokinetic controller: its error E and the diagonals of its controller matrix C and model matrix A).
With `learn_flag` (a run sets it where the framework has a learning hold, hk_prepost.hold) the node also joins
the pre-processing's per-step flag `learn` and acts without learning where it is 0: H1 knows nothing of b.
"""
from __future__ import annotations

import numpy as np

from hk_common.dataflow import offsets, reads
from hk_common.joins import make_join
from hk_common.node import HkNode
from hk_common.seeding import derive_rng
from hk_common.spin import spin_node
from hk_common.topics import h1_state_layout

from .controller import save_state
from .controllers import CONTROLLERS, H1NodeParams


class H1Node(HkNode):
    def __init__(self, **kwargs):
        super().__init__("hk_h1", lambda params: CONTROLLERS[params.controller].Config, H1NodeParams,
                         fixed={k for cls in CONTROLLERS.values() for k in cls.FIXED}, **kwargs)
        cls = CONTROLLERS[self.params.controller]
        n = len(self.params.motors)                # one wheel-velocity sensor per motor
        self.controller = cls(n, n, derive_rng(self.params.seed, "h1"), self.config)
        self.topics["h1_state"] = h1_state_layout(cls.internal_names(self.params.motors))
        self.pub_motors = self.publisher("motors_c")
        self.pub_state = self.publisher("h1_state")
        hold = self.params.learn_flag
        topics = reads("hk_h1", hold)         # sensors_c (and learn), hk_common.dataflow
        # (In real time a step's sensors may come before any flag: until one comes, H1 learns.)
        self.join = make_join(self.params.stepping, len(topics), self.act, offsets=offsets("hk_h1", hold),
                              initial=[None] + [[1.0]] * (len(topics) - 1))
        for i, topic in enumerate(topics):
            self.subscribe(topic, lambda step, v, i=i: self.reject_if(self.join.push(i, step, v)))

    def on_config(self, new_config, changes) -> None:
        self.controller.set_params(changes)

    def act(self, step: int, inputs) -> None:
        learns = len(inputs) == 1 or inputs[1][0] != 0.0
        y = (self.controller.step if learns else self.controller.step_no_learning)(np.asarray(inputs[0]))
        self.pub_motors.send(step, y)
        period = self.params.state_period
        if period > 0 and step % period == 0:
            self.pub_state.send(step, self.controller.internals())

    def close(self) -> None:
        if self.params.h1_state_out:
            save_state(self.params.h1_state_out, self.controller)
            self.get_logger().info(f"saved the controller's state to {self.params.h1_state_out}")
        super().close()


NODE = H1Node  # what a composed graph (hk_bringup.container) instantiates


def main(args=None) -> int:
    return spin_node(H1Node, args)


if __name__ == "__main__":
    raise SystemExit(main())
