"""Pre-processing node: x^C_k = x^R_k / b_{k-1} (equation 2; the sensors of step k see the b in force before it).
With a learning hold (``learning_hold`` > 0, hk_prepost.hold) it also says on ``learn`` whether H1 learns at step k:
1 it does, 0 it acts without learning."""
from __future__ import annotations

from hk_common.spin import spin_node

from .framework import preprocess
from .stage import PrePostStage, as_array


class PreNode(PrePostStage):
    def __init__(self, **kwargs):
        super().__init__("hk_pre", **kwargs)
        self.pub = self.publisher("sensors_c")
        self.hold = self.config.make_hold()
        self.pub_learn = self.publisher("learn") if self.hold else None

    def process(self, step: int, inputs) -> None:
        x_robot, b = inputs
        if self.hold:
            self.pub_learn.send(step, [float(self.hold.learns(b))])
        self.pub.send(step, preprocess(as_array(x_robot), b, self.prepost.sensor_map))


NODE = PreNode  # what a composed graph (hk_bringup.container) instantiates


def main(args=None) -> int:
    return spin_node(PreNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
