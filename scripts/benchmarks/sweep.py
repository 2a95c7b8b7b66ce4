"""Sweep tasks per minute on dask.distributed against a plain process pool."""
from __future__ import annotations

from pathlib import Path

from .common import ROOT, bench, timed


def _pool_tasks(job) -> None:
    """One task on the plain process pool (the engine reproduce.py used before dask), for the comparison."""
    from hk_bringup.sweep import run_task
    run_task(*job)


@bench
def sweep(args) -> dict:
    """Sweep tasks per minute on dask.distributed (a LocalCluster of 1 and of 2 workers, started and stopped as
    the sweep command does, so its start is counted) against the process pool of the same 2 workers, on the same
    short-schedule tasks; and one full run's wall time, from which a 1,000-run sweep's cost follows."""
    import multiprocessing as mp
    import tempfile

    from hk_bringup.params import load_experiment
    from hk_bringup.sweep import Sweep, run_sweep, run_task, tasks_of
    short = {"task": {"h1_only_end": 20.0, "constant_end": 60.0, "decay_end": 90.0, "test_normal_start": 90.0,
                      "test_normal_end": 150.0, "test_defect_start": 160.0, "test_defect_end": 220.0},
             "sim": {"defect_time": 155.0}}
    n = 8
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        def make(name):
            return Sweep(Path(tmp) / name, tasks_of([], ["p"], range(1, n + 1)), {"*": ROOT / "config" / "paper.yaml"},
                         short)
        for workers in (1, 2):
            out[f"dask_{workers}_workers_tasks_per_min"] = n / timed(
                lambda w=workers: run_sweep(make(f"dask{w}"), workers=w, progress=lambda line: None), 1) * 60
        pool_sweep = make("pool")

        def pool():
            with mp.get_context("spawn").Pool(2) as workers:
                workers.map(_pool_tasks, [(pool_sweep, t) for t in pool_sweep.tasks])
        out["pool_2_workers_tasks_per_min"] = n / timed(pool, 1) * 60
        cfg = load_experiment(ROOT / "config" / "paper.yaml")
        full = Sweep(Path(tmp) / "full", tasks_of([], ["p"], [1]), {"*": ROOT / "config" / "paper.yaml"})
        out["full_run_s"] = timed(lambda: run_task(full, full.tasks[0]), 1)
    out["dask_vs_pool_2_workers"] = out["dask_2_workers_tasks_per_min"] / out["pool_2_workers_tasks_per_min"]
    out["short_task_simulated_s"] = short["task"]["test_defect_end"]
    out["full_run_simulated_s"] = cfg.task.test_defect_end
    out["target"] = "dask not slower than the pool by more than 5 % (the 30-run reproduction: see README)"
    return out
