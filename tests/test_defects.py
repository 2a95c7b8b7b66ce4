"""The family of defects in the experiment: the graph gives the batch runner's numbers under them, the study
script runs them resumably and tabulates them, and docs/defects.md holds its table."""
import csv
import json

import numpy as np
import pytest
import yaml

from graph_helpers import ROOT, start_graph
from hk_bringup.batch import Run
from hk_bringup.params import load_experiment
from hk_bringup.results import read_trace
from hk_sim.defects import DEFECTS


@pytest.mark.graph
@pytest.mark.timeout(240)
@pytest.mark.parametrize("defect", ["stuck_wheel", "heavy_chassis"])
def test_the_graph_runs_a_defect_exactly_as_the_batch_runner(tmp_path, defect):
    doc = yaml.safe_load((ROOT / "config" / "paper.yaml").read_text())
    doc["/**/hk_sim"]["ros__parameters"].update(defect=defect, defect_time=40.0)
    config = tmp_path / "defect.yaml"
    config.write_text(yaml.safe_dump(doc))
    steps = 700                                   # past the H1-only minute, so H2 acts under the defect
    proc = start_graph(tmp_path / "run", "--config", str(config), "--steps", str(steps))
    assert proc.wait(timeout=200) == 0, proc.stderr.read()
    graph = read_trace(tmp_path / "run" / "trajectory.csv")
    run = Run(load_experiment(config))
    batch = np.array([run.step() for _ in range(steps)])
    run.close()
    assert np.array_equal(graph, batch)
    healthy = Run(load_experiment(ROOT / "config" / "paper.yaml"))
    before = np.array([healthy.step() for _ in range(steps)])
    healthy.close()
    assert np.array_equal(before[:400], batch[:400]) and not np.array_equal(before, batch)   # from 40 s on


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_the_study_script_runs_every_form_resumably_and_publishes_its_table(tmp_path):
    import defects
    out = tmp_path / "study"
    args = ["--quick", "--seeds", "1", "2", "--defects", "invert", "sensor_noise", "--jobs", "1", "--out", str(out)]
    assert defects.main(args) == 0
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert len(rows) == 2 * 2 * (3 + 1)
    assert {(r["form"], r["paradigm"]) for r in rows} == {("hk", "h"), ("hk", "p"), ("hk", "m"), ("dep", "p")}
    report = (out / "report.md").read_text()
    assert "| invert |" in report and "| sensor_noise |" in report and "so it is in every run" in report
    assert len(list(csv.DictReader((out / "behaviour.csv").open()))) == 2 * 2 * 2        # p's runs, both forms
    summaries = sorted((out / "hk" / "runs").glob("*/summary.json"))
    stamps = [s.stat().st_mtime_ns for s in summaries]
    assert defects.main(args) == 0                                          # resumed: nothing run again
    assert stamps == [s.stat().st_mtime_ns for s in summaries]
    assert json.loads(summaries[0].read_text())["swept"]["sim.defect"] in ("invert", "sensor_noise")
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "defects.md").write_text(f"head\n{defects.TABLE_START}\nold\n{defects.TABLE_END}\ntail\n")
    defects.publish(out, [], defects.parse_args(args), docs_dir=docs)
    page = (docs / "defects.md").read_text()
    assert page.startswith("head\n") and page.endswith("tail\n") and "old" not in page and "| invert |" in page


def test_docs_defects_md_holds_the_table_of_its_published_results():
    import defects
    page = (ROOT / "docs" / "defects.md").read_text()
    shown = page.partition(defects.TABLE_START)[2].partition(defects.TABLE_END)[0].strip().splitlines()
    rows = [{**r, **{k: float(r[k]) for k in defects.COLUMNS if k.startswith(("goals", "path", "collisions",
                                                                                 "wall"))}, "seed": int(r["seed"])}
            for r in csv.DictReader((ROOT / "docs" / "defects_results.csv").open())]
    present = list(dict.fromkeys(r["defect"] for r in rows))
    labels = list(dict.fromkeys(defects.label(r) for r in rows))
    assert shown == defects.table(rows, present, labels)
    assert set(present) == set(DEFECTS)


def test_docs_defects_md_describes_every_defect_of_the_family_where_it_acts():
    rows = [line.split("|")[1:-1] for line in (ROOT / "docs" / "defects.md").read_text().splitlines()
            if line.startswith("| `")]
    assert [(name.strip().strip("`"), where.strip()) for name, _, where, _ in rows] == [
        (n, d.where) for n, d in DEFECTS.items()]
    for (name, _, _, strength), d in zip(rows, DEFECTS.values()):
        assert (d.strength is None) == (strength.strip() == "-"), name
        assert d.strength is None or f"({d.strength:g})" in strength, name


def test_the_variants_are_tried_where_p_lost_more_than_a_fifth_and_tabulated_against_the_papers_framework():
    import defects

    def row(form, paradigm, defect, seed, normal, defect_goals, variant=None):
        return {"form": form, "paradigm": paradigm, "defect": defect, "seed": seed, "goals_normal": normal,
                "goals_defect": defect_goals, **({"variant": variant} if variant else {})}
    rows = [row("hk", "p", "invert", 1, 10, 9), row("hk", "p", "stuck_wheel", 1, 10, 2),
            row("dep", "p", "stuck_wheel", 1, 8, 8), row("hk", "m", "stuck_wheel", 1, 10, 0)]
    assert defects.lost(rows, ["invert", "stuck_wheel"]) == [("stuck_wheel", "hk")]
    tried = [row("hk", "p", "stuck_wheel", 1, 10, 7, "strong_b")]
    lines = defects.variant_lines(rows, tried)
    assert "| strong_b | stuck_wheel | p | 2.0 +- 0.0 -> 7.0 +- 0.0 | 0.20 -> 0.70 |" in lines
    assert f"- strong_b: {defects.VARIANTS['strong_b'][0]}" in lines
