"""hkros2's shape (one module per verb, ros2cli's) and the parts of its verbs that need no graph: the rate ros2's
hz prints, the typing of `param set`, the argument errors. tests/test_cli.py runs every verb against a graph."""
import pytest

from hk_bringup.hkros2.main import parser, verb_module
from hk_bringup.hkros2.verbs import VERBS
from hk_bringup.hkros2.verbs.param_set import parameter_value
from hk_bringup.hkros2.verbs.topic_hz import Rate


@pytest.mark.parametrize("noun, verb", [(n, v) for n, verbs in VERBS.items() for v in verbs])
def test_every_verb_is_a_module_of_its_own(noun, verb):
    module = verb_module(noun, verb)
    assert module.__name__.endswith(f".verbs.{noun}_{verb}")
    assert module.HELP and callable(module.add_arguments) and callable(module.main)


def test_arguments_are_each_verbs_own():
    args = parser().parse_args(["--run", "r", "topic", "hz", "/hk/b", "--window", "5"])
    assert (args.noun, args.verb, args.topic_name, args.window) == ("topic", "hz", "/hk/b", 5)
    args = parser().parse_args(["param", "set", "/hk/hk_h1", "eps", "0.05"])
    assert (args.node_name, args.parameter_name, args.value) == ("/hk/hk_h1", "eps", "0.05")
    for bad in (["node", "info"], ["topic", "hz", "/hk/b", "--window", "0"], ["topic", "nosuch"], ["nosuch"]):
        with pytest.raises(SystemExit) as stop:
            parser().parse_args(bad)
        assert stop.value.code == 2, bad


def test_hz_reports_once_a_second_of_arrivals_over_its_window():
    rate = Rate(window=3)
    for t in (0.0, 0.1, 0.2, 0.4, 0.6, 0.8):
        rate.arrived(t)
    assert rate.report() is None                          # less than a second of arrivals
    rate.arrived(1.0)
    report = rate.report()
    assert report.startswith("average rate: 5.000") and "min: 0.200s max: 0.200s" in report and "window: 3" in report
    assert rate.report() is None                          # nothing new since


def test_param_set_types_values_as_ros2_does():
    from rcl_interfaces.msg import ParameterType as T
    assert parameter_value(True).type == T.PARAMETER_BOOL
    assert parameter_value(3).type == T.PARAMETER_INTEGER and parameter_value(3.0).type == T.PARAMETER_DOUBLE
    assert parameter_value([1.0, 2.0]).type == T.PARAMETER_DOUBLE_ARRAY
    assert parameter_value([1, 2]).type == T.PARAMETER_INTEGER_ARRAY
    assert parameter_value("text").type == T.PARAMETER_STRING
