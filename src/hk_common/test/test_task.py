"""The goal task: its schedule, the referee's counting and goal switching, and its checks."""
import pytest

from hk_common.config import ConfigError, build
from hk_common.schedule import Schedule
from hk_common.task import GoalReferee, TaskConfig


def test_decayed_schedule_values():
    s = Schedule(TaskConfig(), 0.1)
    assert s.phase(599) == "h1_only" and s.phase(600) == "learning"
    assert s.rates(1000, 0.1, 0.9, 0.5) == (0.1, 0.9)
    # 4350 steps = 435 s: a quarter into the decay from 360 s to 660 s -> f = 0.75
    rate, explore = s.rates(4350, 0.1, 0.9, 0.5)
    assert rate == pytest.approx(0.075) and explore == pytest.approx(0.375)
    assert s.rates(6600, 0.1, 0.9, 0.5) == (0.0, 0.0) and s.phase(6600) == "frozen"
    assert s.window(6599) is None and s.window(6600) == "normal" and s.window(12599) == "normal"
    assert s.window(12600) is None and s.window(13600) == "defect" and s.window(19599) == "defect"
    assert s.steps == 19600


def test_goal_reached_advances_and_counts_only_in_a_test_window():
    referee = GoalReferee(TaskConfig(), 0.1)
    referee.follow(6000, (-10.0, -10.5))                    # training: counted as "other"
    assert referee.active == 1 and referee.reached == {"normal": 0, "defect": 0, "other": 1}
    referee.follow(7000, (10.0, 10.0))                      # goal 1 in the normal test
    referee.follow(14000, (10.0, -9.0))                     # goal 2 in the defective test
    assert referee.reached == {"normal": 1, "defect": 1, "other": 1} and referee.active == 3
    assert referee.values() == [3, 1, 1, 1, pytest.approx(1.0)]


def test_training_advances_the_goal_after_its_period():
    referee = GoalReferee(TaskConfig(), 0.1)
    for k in range(0, 1001):
        referee.follow(k, (0.0, 0.0))
    assert referee.active == 2                              # at 50 s and at 100 s
    referee.follow(7000, (0.0, 0.0))
    referee.follow(7600, (0.0, 0.0))                        # frozen: no forced switching
    assert referee.active == 2


def test_the_task_is_checked():
    with pytest.raises(ConfigError, match="constant_end"):
        build(TaskConfig, {"constant_end": 700.0})
    with pytest.raises(ConfigError, match="goal 1 at"):
        build(TaskConfig, {"goals": [0.0, 0.0, 20.0, 0.0]}).check_inside(16.0)


def test_the_stages_of_a_run_and_what_it_covered():
    s = Schedule(TaskConfig(), 0.1)
    assert [s.stage(k) for k in (0, 599, 600, 3600, 6599, 6600, 12599, 12600, 13600, 19599, 19600)] == [
        "H1 alone", "H1 alone", "learning", "decay", "decay", "normal test", "normal test", "between the tests",
        "defective test", "defective test", "after the tests"]
    assert s.stages(700) == ["H1 alone", "learning"]
    assert s.stages(19600) == ["H1 alone", "learning", "decay", "normal test", "between the tests", "defective test"]
    assert s.coverage(700) == {"normal": "not reached", "defect": "not reached"}
    assert s.coverage(9000) == {"normal": "partial", "defect": "not reached"}
    assert s.coverage(19600) == {"normal": "complete", "defect": "complete"}
    # A schedule with a frozen spell before the normal test names it.
    frozen = Schedule(build(TaskConfig, {"test_normal_start": 700.0}), 0.1)
    assert frozen.stages(7100) == ["H1 alone", "learning", "decay", "frozen", "normal test"]
