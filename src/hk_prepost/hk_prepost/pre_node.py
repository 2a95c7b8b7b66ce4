"""Pre-processing node: x^C_k = x^R_k / b_{k-1} (equation 2; the sensors of step k see the b in force before it)."""
from __future__ import annotations

from hk_common.spin import spin_node

from .framework import preprocess
from .stage import PrePostStage, as_array


class PreNode(PrePostStage):
    def __init__(self, **kwargs):
        super().__init__("hk_pre", **kwargs)
        self.pub = self.publisher("sensors_c")

    def process(self, step: int, inputs) -> None:
        x_robot, b = inputs
        self.pub.send(step, preprocess(as_array(x_robot), b, self.prepost.sensor_map))


NODE = PreNode  # what a composed graph (hk_bringup.container) instantiates


def main(args=None) -> int:
    return spin_node(PreNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
