"""bench.py: one module per benchmark behind one command line, each writing what it measured with when, on what
commit and at what load it was measured."""
import json
import subprocess
import sys

import pytest

from graph_helpers import ROOT


def test_every_benchmark_module_registers_its_benchmarks_in_order():
    from benchmarks import BENCHES
    modules = {fn.__module__.rpartition(".")[2] for fn in BENCHES.values()}
    files = {p.stem for p in (ROOT / "scripts" / "benchmarks").glob("*.py")} - {"__init__", "common", "tables"}
    assert modules == files
    names = list(BENCHES)
    assert names.index("simulator") < names.index("controller")       # the controller reads the simulator's figure


def test_a_benchmark_writes_its_figures_with_their_provenance(tmp_path):
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench.py"), "--only", "controller", "--steps",
                          "50", "--repeats", "1", "--results", str(tmp_path), "--json", str(tmp_path / "all.json")],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    kept = json.loads((tmp_path / "controller.json").read_text())
    assert set(kept["measured"]) >= {"date", "commit", "cpus", "load_before", "load_after"}
    assert kept["options"]["steps"] == 50 and kept["figures"]["h1_exact_step_us"] > 0
    assert json.loads((tmp_path / "all.json").read_text())["controller"] == kept["figures"]


def test_a_benchmark_writes_under_runs_and_leaves_the_kept_figures_alone_unless_told_to_publish(tmp_path):
    kept = [ROOT / "docs" / "bench" / "controller.json", ROOT / "README.md", ROOT / "docs" / "performance.md"]
    before = [(p.read_bytes(), p.stat().st_mtime_ns) for p in kept]
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench.py"), "--only", "controller", "--steps", "50",
                          "--repeats", "1", "--json", str(tmp_path / "all.json")], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert [(p.read_bytes(), p.stat().st_mtime_ns) for p in kept] == before
    assert f"in {ROOT / 'runs' / 'bench'}, controller.json" in out.stdout and "NAME" not in out.stdout
    assert json.loads((ROOT / "runs" / "bench" / "controller.json").read_text())["options"]["steps"] == 50
    refused = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench.py"), "--publish", "--results",
                              str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert refused.returncode == 2 and "--publish keeps the figures in docs/bench/" in refused.stderr


def test_the_performance_tables_of_the_readme_and_docs_are_the_kept_figures():
    from benchmarks import BENCHES
    from benchmarks.tables import HEADLINES, tables_in
    kept = ROOT / "docs" / "bench"
    assert set(HEADLINES) == set(BENCHES)                               # every benchmark has its row
    for page, readme in ((ROOT / "README.md", True), (ROOT / "docs" / "performance.md", False)):
        text = page.read_text()
        assert tables_in(text, kept, readme) == text, f"{page.name}: its table is not docs/bench/ (bench.py makes it)"
    for name in [p.stem for p in kept.glob("*.json")]:                 # every headline names a figure there is
        figures = json.loads((kept / f"{name}.json").read_text())["figures"]
        assert not [key for key, _ in HEADLINES[name][1] if key not in figures and "skipped" not in figures], name


def test_a_table_is_made_from_the_files_it_is_given(tmp_path):
    from benchmarks.tables import README_END, README_START, tables_in
    (tmp_path / "env.json").write_text(json.dumps({"measured": {"date": "2026-12-22T10:00:00+00:00", "commit": "abc",
                                                                "cpus": 2, "load_before": [0.5, 0.4, 0.3]},
                                                   "figures": {"env_control_steps_per_s": 1250.4, "env_vs_batch": 0.981,
                                                               "target": "within 10 %"}}))
    page = tables_in(f"intro\n{README_START}\nstale table\n{README_END}\nrest", tmp_path, readme=True)
    assert "control steps/s 1,250; env / batch 0.981 | within 10 % | 2026-12-22, abc, 2 cores, load 0.5 |" in page
    assert "stale" not in page and page.endswith("rest") and "Not measured into docs/bench/ yet: graph" in page


def test_the_work_by_node_is_the_batch_runners_step_by_part():
    from benchmarks.features import work_by_node
    figures = work_by_node(40)
    parts = {f"work_{n}_us" for n in ("hk_sim", "hk_h2", "hk_pre", "hk_h1", "hk_post")}
    assert parts | {"work_h1_loop_us", "work_h1_woken_us", "work_h1_woken_vs_loop"} == set(figures)
    assert all(figures[k] > 0 for k in figures)
    # The physics is the step's dearest part; H1 its dearest node.
    assert figures["work_hk_sim_us"] > figures["work_hk_h1_us"] > max(figures["work_hk_pre_us"],
                                                                         figures["work_hk_post_us"])


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_the_engines_benchmark_measures_its_figures_and_writes_its_paragraph(tmp_path):
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench.py"), "--only", "engines", "--graph-steps",
                          "100", "--graph-rounds", "1", "--results", str(tmp_path), "--json", str(tmp_path / "a.json")],
                         capture_output=True, text=True, timeout=280)
    assert out.returncode == 0, out.stderr
    figures = json.loads((tmp_path / "engines.json").read_text())["figures"]
    assert figures["mujoco_batch_steps_per_s"] > 0 and 0 < figures["mujoco_core_vs_floor"] < 1.5
    from benchmarks import engines
    said = " ".join(engines.speed_text(figures).split())
    assert f"makes {figures['mujoco_vs_pybullet_batch']:.2f} (rounds" in said and "target 3: " in said
