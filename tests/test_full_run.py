"""Whole runs of the paper's schedule (33 simulated minutes each) with the batch runner."""
import pytest

from graph_helpers import ROOT
from hk_bringup.batch import run_batch
from hk_bringup.params import load_experiment

pytestmark = pytest.mark.timeout(600)


@pytest.fixture(scope="module")
def summaries():
    return {p: run_batch(load_experiment(ROOT / "config" / ("paper.yaml" if p == "p" else f"paper_{p}.yaml"),
                                         seed=2)) for p in ("p", "h")}


def test_the_framework_reaches_goals_in_both_tests(summaries):
    p = summaries["p"]
    assert p["complete"] and p["steps"] == 19600
    # The authors' body in ODE reaches 31.7 +- 0.6 (docs/physics.md); this seed reaches 26 and 27 here.
    assert p["goals_normal"] >= 22 and p["goals_defect"] >= 0.8 * p["goals_normal"]


def test_pure_homeokinesis_reaches_fewer_goals_than_the_framework(summaries):
    h = summaries["h"]
    assert h["complete"] and h["goals_normal"] < summaries["p"]["goals_normal"]


def test_manual_primitives_reach_goals_and_fail_with_the_inverted_motor():
    # In the paper's open arena (with the boxes of the authors' code the forward-only primitives get stuck at the
    # box across the leg 1 -> 2, see README Results).
    cfg = load_experiment(ROOT / "config" / "paper_m.yaml", seed=2)
    m = run_batch(cfg)
    assert m["complete"] and m["goals_normal"] >= 30
    assert m["goals_defect"] <= m["goals_normal"] / 3


def test_the_framework_steers_round_the_boxes_of_the_variant_arena():
    cfg = load_experiment(ROOT / "config" / "obstacles.yaml", seed=2)
    assert len(cfg.sim.obstacle_boxes) == 4
    p = run_batch(cfg)
    assert p["complete"] and p["goals_normal"] >= 15 and p["goals_defect"] >= 0.8 * p["goals_normal"]
