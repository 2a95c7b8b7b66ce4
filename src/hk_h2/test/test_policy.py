"""The learned continuous H2 (paradigm c): its observation, the linear policy and its file, and H2 running it."""
import json

import numpy as np
import pytest

from hk_common.config import ConfigError, build
from hk_common.task import TaskConfig
from hk_h2.config import H2Config
from hk_h2.goal_controller import GoalController
from hk_h2.policy import FEATURES, SHIPPED_POLICY, LinearPolicy, features, observation

MOTORS = ("wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr")


def test_the_observation_is_the_papers_goal_angle_the_distance_and_the_wheels():
    obs = observation((0.0, 0.0, 0.0), [0.5, 0.5, 0.5, 0.5], (10.0, 10.0))    # facing +x: ahead and 45 deg left
    assert obs[0] == pytest.approx(-0.25) and obs[1] == pytest.approx(np.hypot(10, 10))
    assert obs[2:].tolist() == [0.5] * 4


def test_the_steering_shape_slows_the_goals_side_down_to_the_bound():
    policy = LinearPolicy.steering_rule(0.5, 1.5)
    left_goal = observation((0.0, 0.0, 0.0), [0.5] * 4, (10.0, 10.0))
    assert policy.act(left_goal).tolist() == pytest.approx([0.5, 1.0])
    ahead = observation((0.0, 0.0, 0.0), [0.5] * 4, (10.0, 0.0))
    assert policy.act(ahead).tolist() == [1.0, 1.0]
    assert features(ahead).tolist() == [0.0, 0.0, 1.0, 0.5, 1.0]


def test_a_policy_file_round_trips_and_a_bad_one_is_refused(tmp_path):
    policy = LinearPolicy(np.arange(10.0).reshape(2, 5) / 10, 0.5, 1.5, {"method": "test"})
    policy.save(tmp_path / "p.json")
    back = LinearPolicy.load(tmp_path / "p.json")
    assert np.array_equal(back.weights, policy.weights) and back.trained == {"method": "test"}
    doc = json.loads((tmp_path / "p.json").read_text())
    for change, match in ((lambda d: d.update(features=["x"]), "features"),
                          (lambda d: d.update(weights=[[1.0]]), "shape"),
                          (lambda d: d.update(b_low=2.0), "b_low < b_high"),
                          (lambda d: d.pop("weights"), "weights")):
        bad = json.loads(json.dumps(doc))
        change(bad)
        (tmp_path / "bad.json").write_text(json.dumps(bad))
        with pytest.raises(ConfigError, match=match):
            LinearPolicy.load(tmp_path / "bad.json")
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(ConfigError, match="bad.json"):
        LinearPolicy.load(tmp_path / "bad.json")


def test_the_shipped_policy_loads_and_was_trained():
    policy = LinearPolicy.load(SHIPPED_POLICY)
    assert policy.weights.shape == (2, len(FEATURES)) and policy.trained["method"].startswith("CMA-ES")


def test_h2_in_paradigm_c_sets_b_per_side_from_the_policy_on_its_ticks(tmp_path):
    weights = np.array([[-2.0, 0.0, 0.0, 0.0, 1.0], [0.0, -2.0, 0.0, 0.0, 1.0]])
    LinearPolicy(weights, 0.5, 1.5).save(tmp_path / "p.json")
    cfg = build(H2Config, {"paradigm": "c", "policy_in": str(tmp_path / "p.json")})
    task = build(TaskConfig, {"goals": (10.0, 10.0), "h1_only_end": 1.0})
    h2 = GoalController(cfg, task, MOTORS, 0.1, np.random.default_rng(0))
    pose, wheel = (0.0, 0.0, 0.0), [0.5] * 4
    assert h2.step(0, pose, wheel, 0).b.tolist() == [1.0] * 4           # H1 alone: b = 1
    decision = h2.step(10, pose, wheel, 0)                              # the first tick: goal 45 deg left
    assert decision.tick and decision.b.tolist() == pytest.approx([0.5, 1.0, 0.5, 1.0])
    held = h2.step(11, (0.0, 0.0, 0.0), wheel, 0)
    assert not held.tick and held.b.tolist() == decision.b.tolist()


def test_h2_refuses_a_missing_policy_file():
    cfg = build(H2Config, {"paradigm": "c", "policy_in": "/nonexistent/policy.json"})
    with pytest.raises(ConfigError, match="policy file"):
        GoalController(cfg, TaskConfig(), MOTORS, 0.1, np.random.default_rng(0))
