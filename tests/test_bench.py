"""bench.py: one module per benchmark behind one command line, each writing what it measured with when, on what
commit and at what load it was measured."""
import json
import subprocess
import sys

from graph_helpers import ROOT


def test_every_benchmark_module_registers_its_benchmarks_in_order():
    from benchmarks import BENCHES
    modules = {fn.__module__.rpartition(".")[2] for fn in BENCHES.values()}
    files = {p.stem for p in (ROOT / "scripts" / "benchmarks").glob("*.py")} - {"__init__", "common"}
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
