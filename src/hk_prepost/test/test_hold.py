"""The learning hold (hk_prepost.hold): which steps H1 learns at, around changes of b."""
import numpy as np
import pytest

from hk_prepost.hold import LearningHold

LEFT, STRAIGHT = [0.5, 1.0, 0.5, 1.0], [1.0, 1.0, 1.0, 1.0]


def learned(hold: LearningHold, sensed_b) -> list[bool]:
    return [hold.learns(b) for b in sensed_b]


def test_it_holds_the_steps_after_each_change_and_learns_otherwise():
    # b_{k-1} as the sensors of steps 0.. saw it: no b yet, then straight, a change to left at step 3, back at 8.
    sensed = [None, STRAIGHT, STRAIGHT, LEFT, LEFT, LEFT, LEFT, LEFT, STRAIGHT, STRAIGHT, STRAIGHT, STRAIGHT]
    assert learned(LearningHold(3), sensed) == [True, True, True, False, False, False, True, True,
                                                False, False, False, True]


def test_a_change_within_a_hold_starts_it_again():
    sensed = [STRAIGHT, LEFT, STRAIGHT, STRAIGHT, STRAIGHT, STRAIGHT]
    assert learned(LearningHold(2), sensed) == [True, False, False, False, True, True]


def test_zero_steps_is_the_papers_framework_learning_every_step():
    hold = LearningHold(0)
    assert all(learned(hold, [STRAIGHT, LEFT, STRAIGHT, LEFT]))


def test_the_same_values_in_a_new_array_are_no_change():
    hold = LearningHold(5)
    assert learned(hold, [np.array(LEFT), list(LEFT), tuple(LEFT)]) == [True, True, True]


@pytest.mark.parametrize("bad", [-1, 1.5, True, "3"])
def test_a_bad_number_of_steps_is_refused(bad):
    with pytest.raises(ValueError, match="steps"):
        LearningHold(bad)
