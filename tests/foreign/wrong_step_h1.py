"""A broken H1: tanh_h1's answer, sent under the next step's number, which hk_post must refuse."""
from tanh_h1 import TanhH1


class WrongStepH1(TanhH1):
    def on_sensors(self, msg):
        msg.data[0] += 1.0
        super().on_sensors(msg)


NODE = WrongStepH1
