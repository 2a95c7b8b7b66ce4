"""Post-processing node: y^R_k = b_k * y^C_k (equation 1; a b chosen during step k scales that step's command)."""
from __future__ import annotations

from hk_common.spin import spin_node

from .framework import postprocess
from .stage import PrePostStage, as_array


class PostNode(PrePostStage):
    def __init__(self, **kwargs):
        super().__init__("hk_post", **kwargs)
        self.pub = self.publisher("motor_commands")

    def process(self, step: int, inputs) -> None:
        y_controller, b = inputs
        self.pub.send(step, postprocess(as_array(y_controller), b))


NODE = PostNode  # what a composed graph (hk_bringup.container) instantiates


def main(args=None) -> int:
    return spin_node(PostNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
