"""Sox and DEP steered by the framework (config/sox.yaml, config/dep.yaml; docs/generality.md), and the script that
tabulates every H1 alone and in the framework (scripts/generality.py)."""
import csv
import subprocess
import sys

import numpy as np
import pytest

from graph_helpers import ROOT
from hk_bringup.batch import Run, run_batch
from hk_bringup.params import load_experiment

pytestmark = pytest.mark.timeout(300)

# The paper's schedule shortened: H1 alone for its minute, 4 min of learning, then two tests of 3 min each.
SHORT = {"task": {"h1_only_end": 60.0, "constant_end": 240.0, "decay_end": 300.0, "test_normal_start": 300.0,
                  "test_normal_end": 480.0, "test_defect_start": 490.0, "test_defect_end": 670.0,
                  "training_goal_period": 50.0},
         "sim": {"defect_time": 485.0}}


def goals(config: str, paradigm: str, seed: int) -> int:
    """Goals of both tests of one run on the short schedule."""
    cfg = load_experiment(ROOT / "config" / config, seed=seed, paradigm=paradigm).with_changes(**SHORT)
    summary = run_batch(cfg)
    return summary["goals_normal"] + summary["goals_defect"]


@pytest.mark.slow
@pytest.mark.parametrize("config", ["sox.yaml", "dep.yaml"])
def test_each_steered_h1_reaches_goals_where_it_alone_does_not(config):
    from shared_runs import two_at_a_time
    runs = [(config, paradigm, seed) for paradigm in "hp" for seed in (1, 2)]
    h1, h2, p1, p2 = two_at_a_time(goals, runs)
    alone, steered = h1 + h2, p1 + p2                   # summed over the seeds
    assert steered >= 2 * alone + 5, (alone, steered)


def test_the_hold_keeps_h1_from_learning_only_in_the_steps_after_b_changes():
    cfg = load_experiment(ROOT / "config" / "sox.yaml")
    assert cfg.learning_hold == 3 and not cfg.h1.coupled
    run, changes, frozen = Run(cfg), [], []
    b_before = run.framework.prepost.b
    for k in range(700):                          # H2 acts from step 600
        c_before = run.framework.controller.C.copy()
        run.step()
        c_after = run.framework.controller.C
        frozen.append(np.array_equal(c_before, c_after))
        changes.append(not np.array_equal(run.framework.prepost.b, b_before))
        b_before = run.framework.prepost.b
    run.close()
    changed_at = [k for k, c in enumerate(changes) if c]
    assert changed_at and min(changed_at) >= 600
    held = {k + d for k in changed_at for d in (1, 2, 3)}
    assert all(frozen[k] for k in held if k < 700)
    learned = [k for k in range(12, 700) if k not in held]        # (Sox learns from step 11 on)
    assert not any(frozen[k] for k in learned)


def test_the_papers_framework_has_no_hold_and_sox_as_published_is_fully_coupled():
    from hk_h1.sox import SoxConfig
    cfg = load_experiment(ROOT / "config" / "paper.yaml")
    assert cfg.learning_hold == 0 and SoxConfig().coupled
    run = Run(cfg)
    assert run.framework.hold is None
    run.close()


def test_the_hold_is_the_frameworks_key_that_a_sweep_sets_and_a_run_tells_h1_of(tmp_path):
    from hk_common.config import ConfigError
    cfg = load_experiment(ROOT / "config" / "paper.yaml").with_changes(prepost={"learning_hold": 2})
    assert cfg.learning_hold == 2 and "learn" in cfg.topics
    params = cfg.to_params()
    assert [params[f"/**/{n}"]["ros__parameters"]["learning_hold"] for n in ("hk_pre", "hk_post")] == [2, 2]
    assert params["/**/hk_h1"]["ros__parameters"]["learn_flag"] is True
    cfg.dump(tmp_path / "config.yaml")
    assert load_experiment(tmp_path / "config.yaml") == cfg             # a run directory's config reads back
    run = Run(cfg)
    assert run.framework.hold.steps == 2
    run.close()
    without = load_experiment(tmp_path / "config.yaml", paradigm="m")
    assert without.learning_hold == 0 and "learn" not in without.topics   # no framework, no hold
    bad = tmp_path / "bad.yaml"
    bad.write_text("/**/hk_h1: {ros__parameters: {learn_flag: true}}\n")  # H1 would wait for a flag none sends
    with pytest.raises(ConfigError, match="learn_flag.*leave it out"):
        load_experiment(bad)


@pytest.mark.slow
def test_the_script_runs_every_form_resumably_and_tabulates_it(tmp_path):
    out = tmp_path / "generality"

    def script():
        return subprocess.run([sys.executable, str(ROOT / "scripts" / "generality.py"), "--quick", "--seeds", "1",
                               "--forms", "sox", "dep_published", "--out", str(out)], capture_output=True,
                              text=True, timeout=240)
    first = script()
    assert first.returncode == 0, first.stderr
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert {(r["form"], r["paradigm"]) for r in rows} == {(f, p) for f in ("sox", "dep_published") for p in "hp"}
    with open(out / "behaviour.csv", newline="") as f:
        behaviour = list(csv.DictReader(f))
    assert len(behaviour) == 4 and all(float(r["speed"]) >= 0 for r in behaviour)
    assert "controller: dep" in (out / "configs" / "dep_published.yaml").read_text()
    report = (out / "report.md").read_text()
    assert "Sox, steerable" in report and "DEP as published" in report
    assert (out / "goals.png").stat().st_size > 10_000
    again = script()
    assert again.returncode == 0 and again.stdout.count("2 already done") == 2
