"""The step, declared once (hk_common.dataflow): each of the project's nodes reads and publishes what the
declaration says, its joins in the declared order, and what follows from it (readiness, the floor graph) is it."""
import importlib

import numpy as np
import pytest
import rclpy
from rclpy.context import Context
from rclpy.parameter import Parameter

from hk_common import dataflow

MODULES = {"hk_sim": "hk_sim.node", "hk_h2": "hk_h2.node", "hk_pre": "hk_prepost.pre_node", "hk_h1": "hk_h1.node",
           "hk_post": "hk_prepost.post_node"}


@pytest.fixture(scope="module")
def context():
    ctx = Context()
    rclpy.init(context=ctx)
    yield ctx
    rclpy.shutdown(context=ctx)


# The parameters that give a node the learning hold's part (hk_prepost.hold), where it has one.
HOLD = {"hk_pre": Parameter("learning_hold", value=3), "hk_h1": Parameter("learn_flag", value=True)}


@pytest.mark.parametrize("name, paradigm, hold", [*((n, "p", False) for n in MODULES), ("hk_h2", "m", False),
                                                  *((n, "p", True) for n in HOLD)])
def test_each_node_reads_and_publishes_what_the_step_declares(context, name, paradigm, hold):
    node = importlib.import_module(MODULES[name]).NODE(context=context, namespace="/hk", parameter_overrides=[
        Parameter("motors", value=["fl", "fr", "rl", "rr"]), *([Parameter("paradigm", value=paradigm)]
                                                                if name == "hk_h2" else []),
        *([HOLD[name]] if hold else [])])
    try:
        assert node.reads() == [f"/hk/{t}" for t in dataflow.reads(name, hold)]          # in its join's order
        topics = {t for role in dataflow.STEP.values() for t, _ in role.publishes}
        assert sorted(node.writes()) == sorted(f"/hk/{t}" for t in topics
                                               if dataflow.publisher(t, paradigm, hold) == name)
    finally:
        node.destroy_node()


def test_what_follows_from_the_declaration():
    import floor_graph
    assert dataflow.needed("p") == ("motor_commands", "pose", "wheel_velocities", "b", "sensors_c", "motors_c")
    assert set(dataflow.needed("p", hold=True)) - set(dataflow.needed("p")) == {"learn"}
    assert dataflow.needed("m") == ("motor_commands", "pose", "wheel_velocities")       # no framework, no b
    assert {n: inputs for n, (inputs, _) in floor_graph.NODES.items()} == {         # the paper's step: no hold
        n: dataflow.inputs(n) for n in dataflow.STEP}
    assert dataflow.publisher("motor_commands", "m") == "hk_h2" and dataflow.publisher("b", "m") is None
    assert dataflow.periodic() == {"h1_state"}


@pytest.mark.parametrize("stepping", ["lockstep", "realtime"])
def test_h1_with_a_hold_learns_where_the_flag_says_and_until_its_first_flag(context, stepping):
    from hk_h1.node import H1Node
    node = H1Node(context=context, namespace="/hk", parameter_overrides=[
        Parameter("motors", value=["fl", "fr", "rl", "rr"]), Parameter("learn_flag", value=True),
        Parameter("stepping", value=stepping)])
    try:
        calls, sent = [], []
        node.controller.step = lambda x: calls.append("learned") or np.zeros(4)
        node.controller.step_no_learning = lambda x: calls.append("held") or np.zeros(4)
        node.pub_motors.send = lambda step, y: sent.append(step)
        if stepping == "realtime":          # the sensors of step 0 before any flag
            node.join.push(0, 0, [0.1] * 4)
        else:
            node.join.push(1, 0, [1.0])
            node.join.push(0, 0, [0.1] * 4)
        node.join.push(1, 1, [0.0])
        node.join.push(0, 1, [0.1] * 4)
        assert calls == ["learned", "held"] and sent == [0, 1]
    finally:
        node.destroy_node()
