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
    bad.write_text("/**/hk_h1: {ros__parameters: {learning_hold: 3}}\n")    # where H1's node had it
    with pytest.raises(ConfigError, match="node hk_h1: 'learning_hold' is not its key but hk_pre and hk_post's"):
        load_experiment(bad)
    bad.write_text("/**/hk_pre: {ros__parameters: {learning_hold: 3}}\n")   # one of the framework's two nodes
    with pytest.raises(ConfigError, match="hk_pre and hk_post .* differ in learning_hold"):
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


def test_the_pages_figures_are_those_of_the_files_the_scripts_kept():
    """docs/generality.md's tables and a sample of its account's figures, against generality_variants.csv and
    generality_mechanisms.json (scripts/generality_variants.py --publish) and the main table's runs
    (generality_results.csv, scripts/generality.py)."""
    import json

    from generality_variants import table
    docs = ROOT / "docs"
    page = (docs / "generality.md").read_text()
    text = " ".join(page.split())
    with open(docs / "generality_variants.csv", newline="") as f:
        variants = [{**r, "seed": int(r["seed"]), "goals_normal": int(r["goals_normal"]),
                     "goals_defect": int(r["goals_defect"])} for r in csv.DictReader(f)]
    assert "\n".join(table(variants)) in page
    m = json.loads((docs / "generality_mechanisms.json").read_text())
    first = m["response"]["1"]
    assert (f"median {first['after_1'][1]:.2f} [quartiles {first['after_1'][0]:.2f}, {first['after_1'][2]:.2f}] and "
            f"{first['after_2'][1]:.2f} [{first['after_2'][0]:.2f}, {first['after_2'][2]:.2f}] over "
            f"{first['changes']} changes in seed 1") in text

    def span(form: str, how: str, key: str) -> list[float]:
        return sorted(m[form][f"{how}_seed{s}"][key] for s in (1, 2, 3))
    same, cross = span("sox_coupled", "framework", "same_side"), span("sox_coupled", "framework", "between_sides")
    assert f"+{same[0]:.2f} to +{same[-1]:.2f} between wheels of one side and {cross[-1]:.2f} to {cross[0]:.2f}" in text
    yaw, speed = span("sox_coupled", "turn_left_held", "yaw_rate"), span("sox_coupled", "turn_left_held", "speed")
    assert f"{yaw[0]:.2f}-{yaw[-1]:.2f} rad/s to the left at {speed[0]:.2f}-{speed[-1]:.2f} m/s" in text
    yaw, speed = span("dep_theta2", "turn_left_held", "yaw_rate"), span("dep_theta2", "turn_left_held", "speed")
    assert f"turns at {yaw[0]:.2f}-{yaw[-1]:.2f} rad/s at {speed[0]:.2f}-{speed[-1]:.2f} m/s" in text
    rolls = m["dep_alone_seed2"]["time_dist2"]
    assert f"{rolls['speed']:.2f} m/s and moving {100 * rolls['moving']:.0f} % of the time at theta = 2" in text
    from generality import FORMS

    from hk_bringup.experiments import goals, spread
    with open(docs / "generality_results.csv", newline="") as f:
        runs = [{**r, "seed": int(r["seed"]), "goals_normal": int(r["goals_normal"]),
                 "goals_defect": int(r["goals_defect"])} for r in csv.DictReader(f)]
    for form, (label, _, _) in FORMS.items():               # the main table, every cell of it
        mine = [r for r in runs if r["form"] == form]
        cells = [spread(goals(mine, p, case)) for p in "hp" for case in ("normal", "defect")]
        assert f"| {label} | {' | '.join(cells)} |" in page, form
    later = [r for r in runs if r["paradigm"] == "p" and r["seed"] >= 5]
    for form in ("sox", "dep"):
        mine = [r for r in later if r["form"] == form]
        means = [np.mean([r[f"goals_{case}"] for r in mine]) for case in ("normal", "defect")]
        assert f"{means[0]:.1f} / {means[1]:.1f}" in text, form


def test_the_variants_script_runs_each_variant_once_and_publishes_its_table(tmp_path):
    import generality_variants as gv
    placed = gv.variant_tasks(gv.DEP, [1])
    tasks = {t for _, _, t in placed}
    assert len(placed) == 8 and len(tasks) == 7                  # dep.yaml's own hold 3 is one run, in two rows
    assert {dict(t.values).get("prepost.learning_hold") for t in tasks} == {0, 3, 4, 6}
    rows = [{"row": row, "column": column, "seed": 1, "goals_normal": 3, "goals_defect": 2}
            for row, (_, _, cells) in gv.VARIANTS.items() for column in cells]
    (tmp_path / "out").mkdir()
    for name in ("variants.csv", "mechanisms.json"):
        (tmp_path / "out" / name).write_text("kept\n")
    (tmp_path / "generality.md").write_text(f"head\n{gv.TABLE_START}\nstale table\n{gv.TABLE_END}\ntail\n")
    gv.publish(tmp_path / "out", rows, docs_dir=tmp_path)
    page = (tmp_path / "generality.md").read_text()
    assert "| DEP, theta = 1 | no hold: 3.0 / 2.0 | hold 4: 3.0 / 2.0 |" in page and "stale" not in page
    assert page.startswith("head\n") and page.endswith("tail\n")
    assert (tmp_path / "generality_variants.csv").read_text() == "kept\n"


def test_the_wheels_response_to_a_change_of_b_is_measured_toward_the_command_in_force():
    import generality_variants as gv
    response = gv.wheel_response(load_experiment(ROOT / "config" / "paper.yaml"), (60.0, 75.0))
    assert response["changes"] > 10
    assert 0.2 < response["after_1"][1] < response["after_2"][1] < 1.3
