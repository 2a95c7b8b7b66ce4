"""Everything a run saves is the same on every repetition of the same graph run, in either mode, and equals the batch
cores' after the same steps: nothing depends on which messages happen to arrive before the stop."""
import json

import numpy as np
import pytest

from graph_helpers import SHARED_STEPS, start_graph
from hk_bringup.results import read_trace
from hk_h1.controller import save_state
from hk_h2.qlearning import save_tables

pytestmark = pytest.mark.graph
TIMING = {"wall_s", "stepping_s", "steps_per_s", "rss_mb", "cpu_s", "graph"}


@pytest.mark.timeout(400)
def test_four_repetitions_save_identical_files_equal_to_the_batch_cores(tmp_path, shared_graph_runs, shared_batch):
    runs = [run.dir for run in shared_graph_runs.values()]             # one process per node, and composed
    for k in range(2):                                  # and twice more, one process per node
        run_dir = tmp_path / f"run{k}"
        proc = start_graph(run_dir, "--steps", str(SHARED_STEPS))
        assert proc.wait(timeout=90) == 0, proc.stderr.read()
        runs.append(run_dir)
    trace, batch = shared_batch
    save_tables(tmp_path / "q_tables.json", batch.h2.tables)
    save_state(tmp_path / "h1_state.json", batch.framework.controller)
    for name in ("q_tables.json", "h1_state.json"):
        want = (tmp_path / name).read_text()
        for run_dir in runs:
            assert (run_dir / name).read_text() == want, f"{run_dir.name}/{name} differs from the batch cores'"
    for run_dir in runs:
        assert np.array_equal(read_trace(run_dir / "trajectory.csv"), trace)
    summaries = [{k: v for k, v in json.loads((d / "summary.json").read_text()).items() if k not in TIMING}
                 for d in runs]
    assert all(s == summaries[0] for s in summaries) and summaries[0]["steps"] == SHARED_STEPS
    visits = json.loads((runs[0] / "q_tables.json").read_text())["tables"][0]["visits"]
    assert sum(map(sum, visits)) > 0                  # the tables did learn in these steps
