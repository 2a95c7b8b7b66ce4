"""H2: angle, state, reward, Q-learning, Q-table files, the paradigms' outputs."""
import json
import math

import numpy as np
import pytest

from hk_common.config import ConfigError, build
from hk_common.task import TaskConfig
from hk_h2.config import H2Config
from hk_h2.goal_controller import GoalController
from hk_h2.qlearning import QTable, QTableError, load_tables, save_tables
from hk_h2.task import angle_reward, angle_state, goal_in_robot_frame, motion_angle, sign


def test_goal_vector_in_the_robot_frame():
    # Robot at (1, 1) facing +y: a goal at (1, 3) is 2 m ahead, one at (3, 1) 2 m to the right.
    pose = (1.0, 1.0, math.pi / 2)
    assert goal_in_robot_frame(pose, (1.0, 3.0)) == pytest.approx((2.0, 0.0), abs=1e-12)
    assert goal_in_robot_frame(pose, (3.0, 1.0)) == pytest.approx((0.0, 2.0), abs=1e-12)
    assert goal_in_robot_frame(pose, (-1.0, 1.0)) == pytest.approx((0.0, -2.0), abs=1e-12)


@pytest.mark.parametrize("forward, right, wheel0, expected", [
    (10.0, 0.0, 0.5, 0.0),            # straight ahead, driving forward
    (10.0, 10.0, 0.5, 45.0),          # ahead right
    (10.0, -10.0, 0.5, -45.0),        # ahead left
    (-10.0, 10.0, 0.5, 135.0),        # behind right, driving forward: turn right
    (-10.0, -10.0, 0.5, -135.0),      # behind left
    (-10.0, 0.0, 0.5, 180.0),         # straight behind: +180 (range (-180, 180])
    (-10.0, 10.0, -0.5, 45.0),        # driving backwards, goal behind and right: ahead of the motion, right
    (10.0, 0.0, -0.5, 180.0),         # driving backwards, goal straight ahead = behind the motion
    (10.0, 10.0, -0.5, 135.0),
    (0.0, 5.0, 0.5, 90.0),            # exactly abeam
    (0.0, -5.0, 0.5, -90.0),
    (10.0, 10.0, 0.0, 45.0),          # sign(0) = +1: standing counts as forward
])
def test_motion_angle_edge_cases(forward, right, wheel0, expected):
    alpha = motion_angle(forward, right, wheel0)
    assert alpha == pytest.approx(expected)
    assert -180.0 < alpha <= 180.0


def test_sign_of_zero_is_plus_one():
    assert sign(0.0) == 1.0 and sign(-0.0) == 1.0 and sign(-1e-9) == -1.0


@pytest.mark.parametrize("alpha, state", [(-5.0001, 0), (-5.0, 1), (0.0, 1), (5.0, 1), (5.0001, 2),
                                          (180.0, 2), (-179.9, 0)])
def test_state_thresholds(alpha, state):
    assert angle_state(alpha, 5.0) == state


@pytest.mark.parametrize("alpha, old, reward", [
    (2.9, -2.9, 1.0),      # kept within +-3 degrees
    (3.0, 0.0, 0.0),       # exactly on the boundary is not within
    (2.0, 4.0, 0.0),
    (7.0, 6.5, -1.0),      # drifting further right beyond 6
    (7.0, 8.0, 0.0),       # right of 6 but coming back
    (-7.0, -6.5, -1.0),    # drifting further left
    (6.0, 5.0, 0.0),       # exactly 6 is not beyond
    (180.0, 170.0, -1.0),
])
def test_reward_rule(alpha, old, reward):
    assert angle_reward(alpha, old, 3.0, 6.0) == reward


def test_q_table_prior_update_and_selection():
    t = QTable(prior=1.0)
    assert t.q.tolist() == [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    # Q(0,2) += 0.1 (r + 0.9 max Q(1,:) - Q(0,2)) = 0.1 (0.5 + 0.9 * 1 - 0) = 0.14
    t.update(0, 2, 0.5, 1, rate=0.1, discount=0.9)
    assert t.q[0, 2] == pytest.approx(0.14)
    assert t.visits[0, 2] == 1 and t.visits.sum() == 1
    rng = np.random.default_rng(0)
    assert all(t.select(0, 0.0, rng) == 0 for _ in range(20))    # greedy: argmax, ties to the lowest index
    t.q[1] = 0.0
    assert t.greedy(1) == 0
    picks = [t.select(2, 1.0, rng) for _ in range(300)]            # full exploration: uniform
    assert set(picks) == {0, 1, 2}


NO_H1_PHASE = build(TaskConfig, {"h1_only_end": 0.0})
NIMM4 = ("fl", "fr", "rl", "rr")


def test_every_table_learns_from_the_shared_action_and_only_the_active_one_chooses():
    h2 = GoalController(build(H2Config), NO_H1_PHASE, NIMM4, 0.1, np.random.default_rng(0))
    wheel = np.array([0.5, 0.5, 0.5, 0.5])
    h2.step(0, np.array([0.0, 0.0, 0.0]), wheel, 0)         # tick: states stored, an action chosen
    first = h2.action
    h2.step(1, np.array([0.1, 0.0, 0.0]), wheel, 0)         # no tick (every 2nd step)
    assert h2.action == first
    h2.step(2, np.array([0.2, 0.0, 0.3]), wheel, 0)         # tick: all four tables learn (state, first action)
    for table in h2.tables:
        assert table.visits.sum() == 1
        assert table.visits[:, first].sum() == 1
    assert len({tuple(np.argwhere(t.visits)[0]) for t in h2.tables}) >= 2   # each from its own goal's state


def test_the_active_goal_comes_from_outside_and_picks_the_table():
    pose, wheel = np.array([0.0, 0.0, 0.0]), np.ones(4)
    h2 = GoalController(build(H2Config), NO_H1_PHASE, NIMM4, 0.1, np.random.default_rng(0))
    h2.tables[2].q[:] = [[0, 0, 5], [0, 0, 5], [0, 0, 5]]    # goal 2's table: always turn right
    h2.cfg = build(H2Config, {"exploration": 0.0})
    h2.step(0, pose, wheel, 2)
    assert h2.active == 2 and h2.action == 2
    with pytest.raises(ValueError, match="not one of the 4 goals"):
        h2.step(1, pose, wheel, 4)
    with pytest.raises(ValueError, match="steps must increase"):
        h2.step(0, pose, wheel, 0)


def test_paradigm_outputs():
    pose, wheel = np.array([0.0, 0.0, 0.0]), np.ones(4)
    for paradigm, key in (("p", "b"), ("h", "b"), ("m", "motors")):
        h2 = GoalController(build(H2Config, {"paradigm": paradigm}), NO_H1_PHASE, NIMM4, 0.1, np.random.default_rng(1))
        d = h2.step(0, pose, wheel, 0)
        out = getattr(d, key)
        assert out is not None and out.shape == (4,)
        if paradigm == "h":
            assert out.tolist() == [1.0] * 4 and h2.action is None
        if paradigm == "m":
            assert out.tolist() in ([0.3, 0.6, 0.3, 0.6], [0.6] * 4, [0.6, 0.3, 0.6, 0.3])


def test_saved_tables_load_back_identically(tmp_path):
    tables = [QTable() for _ in range(4)]
    rng = np.random.default_rng(2)
    for t in tables:
        t.q = rng.normal(size=(3, 3))
        t.visits = rng.integers(0, 100, (3, 3))
    path = tmp_path / "q.json"
    save_tables(path, tables)
    back = load_tables(path, 4)
    for a, b in zip(tables, back):
        assert np.array_equal(a.q, b.q) and np.array_equal(a.visits, b.visits)


@pytest.mark.parametrize("corrupt, match", [
    (lambda d: "{ not json", "malformed JSON"),
    (lambda d: {**d, "format": "pickle"}, "not a hk_h2.qtables"),
    (lambda d: {**d, "tables": d["tables"][:3]}, "expected 4 tables"),
    (lambda d: {**d, "tables": [{**d["tables"][0], "q": [[1, 2], [3, 4]]}] + d["tables"][1:]}, "3 x 3"),
    (lambda d: {**d, "tables": [{**d["tables"][0], "visits": [[-1, 0, 0]] * 3}] + d["tables"][1:]}, "negative"),
    (lambda d: {**d, "tables": [{**d["tables"][0], "visits": [[0.5, 0, 0]] * 3}] + d["tables"][1:]}, "integers"),
    (lambda d: {**d, "tables": [{**d["tables"][0], "goal": 2}] + d["tables"][1:]}, "out of order"),
])
def test_a_corrupt_or_misshapen_table_file_is_refused(tmp_path, corrupt, match):
    path = tmp_path / "q.json"
    save_tables(path, [QTable() for _ in range(4)])
    doc = corrupt(json.loads(path.read_text()))
    path.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    with pytest.raises(QTableError, match=match):
        load_tables(path, 4)


def test_non_finite_q_value_is_refused(tmp_path):
    path = tmp_path / "q.json"
    save_tables(path, [QTable() for _ in range(4)])
    path.write_text(path.read_text().replace("1.0", "NaN", 1))
    with pytest.raises(QTableError, match="non-finite"):
        load_tables(path, 4)


def test_bad_h2_config_is_refused():
    with pytest.raises(ConfigError, match="paradigm"):
        build(H2Config, {"paradigm": "x"})
    with pytest.raises(ConfigError, match="b_actions"):
        build(H2Config, {"b_actions": [0.0] * 12})
    with pytest.raises(ConfigError, match="unknown key"):
        build(H2Config, {"goals": [0.0, 0.0]})             # the task's, not H2's
    h2 = GoalController(build(H2Config), TaskConfig(), NIMM4, 0.1, np.random.default_rng(0))
    with pytest.raises(ConfigError, match="only be set at start"):
        h2.set_params({"b_actions": [1.0] * 12})
    with pytest.raises(ConfigError, match="'b_actions' must have 3 x 6 entries"):
        GoalController(build(H2Config), TaskConfig(), NIMM4 + ("ml", "mr"), 0.1, np.random.default_rng(0))
    h2.set_params({"exploration": 0.2})
    assert h2.cfg.exploration == 0.2
