"""The lock-step (and real-time) joins on their own: pairing by step with offsets, refusals, the latest values."""
import pytest

from hk_common.config import ConfigError
from hk_common.joins import LatestJoin, StepJoin, make_join


def test_step_join_pairs_inputs_by_step_in_order_with_offsets():
    out = []
    join = StepJoin(2, lambda k, row: out.append((k, row)), offsets=[0, -1], initial=[None, "b0"])
    assert join.push(0, 0, "x0") is None and out == [(0, ["x0", "b0"])]      # step 0 uses input 1's initial
    assert join.push(0, 1, "x1") is None and out[-1:] == [(0, ["x0", "b0"])]  # waits for input 1 of step 0
    assert join.push(1, 0, "bA") is None and out[-1] == (1, ["x1", "bA"])


@pytest.mark.parametrize("pushes, reason", [
    ([(0, 0), (1, 0), (0, 0)], "out of date"),
    ([(0, 0), (0, 0)], "duplicate"),
    ([(0, 1)], "skips ahead of step 0"),                    # an answer under the next step's number
    ([(0, 0), (0, 2000)], "skips ahead of step 1"),
])
def test_step_join_refuses_duplicates_late_and_skipping_messages(pushes, reason):
    join = StepJoin(2, lambda k, row: None)
    results = [join.push(i, step, None) for i, step in pushes]
    assert results[:-1] == [None] * (len(pushes) - 1) and reason in results[-1]


def test_latest_join_emits_on_input_zero_with_the_newest_others_and_make_join_checks_the_mode():
    out = []
    join = LatestJoin(2, lambda k, row: out.append((k, row)), initial=[None, "init"])
    join.push(0, 5, "a")
    join.push(1, 3, "b")
    join.push(1, 4, "c")
    join.push(0, 6, "d")
    assert out == [(5, ["a", "init"]), (6, ["d", "c"])]
    assert isinstance(make_join("lockstep", 1, print), StepJoin)
    with pytest.raises(ConfigError, match="stepping"):
        make_join("sometimes", 1, print)
