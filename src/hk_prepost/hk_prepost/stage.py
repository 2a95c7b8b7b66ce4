"""What the pre- and the post-processing node share: the factors b from H2, validated, paired by step."""
from __future__ import annotations

import numpy as np

from hk_common.config import ConfigError
from hk_common.dataflow import offsets, reads
from hk_common.joins import make_join
from hk_common.node import HkNode

from .config import PrePostConfig
from .framework import FactorError, check_factors


class PrePostStage(HkNode):
    """Joins a data topic with b as the step declares it (hk_common.dataflow): the pre-processing pairs step k's
    sensors with b_{k-1} (they see the b in force before the step), the post-processing its commands with b_k."""

    def __init__(self, name: str, **kwargs):
        super().__init__(name, PrePostConfig, **kwargs)
        try:
            self.prepost = self.config.make(len(self.params.motors))
        except ConfigError as err:
            raise SystemExit(f"{self.get_fully_qualified_name()}: bad parameters: {err}") from None
        self.last_b = self.prepost.b
        data_topic, b_topic = reads(name)              # (the data, then b)
        self.join = make_join(self.params.stepping, 2, self.process, offsets=offsets(name),
                              initial=[None, self.prepost.b])
        self.subscribe(data_topic, lambda step, v: self.reject_if(self.join.push(0, step, v)))
        self.subscribe(b_topic, self.on_b)

    def on_b(self, step: int, values) -> None:
        try:
            b = check_factors(values, self.prepost.motors)
        except FactorError as err:
            self.reject(f"b of step {step}: {err}; the last valid b stays in force")
            b = self.last_b
        self.last_b = b
        self.reject_if(self.join.push(1, step, b))

    def process(self, step: int, inputs) -> None:
        raise NotImplementedError


def as_array(values) -> np.ndarray:
    return np.asarray(values, dtype=float)
