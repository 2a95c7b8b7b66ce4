"""Many runs on dask.distributed: sweeps of seeds x paradigms x parameter values, and the reproduction. Imports no
rclpy (a graph run is a subprocess of its task).

A task is one run: a configuration (the base parameters file with one setting of the swept keys, a paradigm and a
seed), done by the batch runner or through the ROS 2 graph. It writes its run directory, whose summary.json (with
the configuration's fingerprint) is the task's row; a rerun skips every task whose summary is complete for the
same fingerprint, and since every file is written whole or not at all (write_atomic), an interrupted sweep
leaves finished rows and no half-written one.

The engine is a dask.distributed Client: by default on a LocalCluster of one single-threaded worker process per
core, started and stopped here; or on the user's cluster (``scheduler="tcp://HOST:8786"``). A worker that dies
mid-task costs that task a retry (``RETRIES``), a task that fails is reported with its settings and the others go
on.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from hk_common.config import ConfigError, nearest, specs
from hk_common.files import write_atomic
from hk_common.inputs import parse_yaml

from .manifest import ManifestError, check_manifest, write_manifest
from .params import ExperimentConfig, load_experiment
from .results import first_difference
from .rundir import LOCK, claim_run_dir, interrupted

RUN_GRAPH = Path(__file__).resolve().parents[3] / "scripts" / "run_graph.py"
RETRIES = 2                 # a task whose worker died is run again up to this many times
# The fields of a task's row (its summary.json) that the sweep reports.
ROW = ("paradigm", "seed", "goals_normal", "goals_defect", "path_m_normal", "path_m_defect", "collisions_normal",
       "collisions_defect", "wall_s")
SECTIONS = ("sim", "task", "h1", "prepost", "h2")
# The parameters files' names for the sections (their nodes): a grid key may use either.
NODE_SECTIONS = {"hk_sim": "sim", "hk_h1": "h1", "hk_pre": "prepost", "hk_post": "prepost", "hk_h2": "h2"}


def fingerprint(cfg: ExperimentConfig) -> str:
    """What identifies a run's configuration (the same for the same complete parameters)."""
    return hashlib.sha256(yaml.safe_dump(cfg.to_params(), sort_keys=True).encode()).hexdigest()[:16]


# -- the grid ----------------------------------------------------------------------------------------------------
def grid_key(cfg: ExperimentConfig, key: str) -> tuple[str, str]:
    """(section, name) of a grid key: ``section.name`` (sim, task, h1, prepost, h2, or the parameters file's node
    names: hk_sim, hk_h1, hk_pre, hk_post, hk_h2) or a name only one section has. ConfigError naming the key, with
    the nearest one, if the configuration does not know it."""
    owners = {s: {f.name for f in specs(type(getattr(cfg, s)))} for s in SECTIONS}
    section, _, name = key.rpartition(".")
    section = NODE_SECTIONS.get(section, section)
    if section:
        if section not in owners:
            hint = nearest([section], [*SECTIONS, *NODE_SECTIONS])
            raise ConfigError(f"grid key {key!r}: no section {section!r}{hint} (sections: {', '.join(SECTIONS)}, "
                              f"or the nodes {', '.join(NODE_SECTIONS)})")
        if name not in owners[section]:
            raise ConfigError(f"grid key {key!r}: the configuration has no {name!r} in {section!r}"
                              f"{nearest([name], owners[section])}")
        return section, name
    found = [s for s in SECTIONS if name in owners[s]]
    if not found:
        raise ConfigError(f"grid key {key!r}: no section of the configuration has it"
                          f"{nearest([name], set().union(*owners.values()))} (e.g. h1.eps, h2.learning_rate, "
                          f"sim.wheel_speed)")
    if len(found) > 1:
        raise ConfigError(f"grid key {key!r} is in {', '.join(found)}: write it as section.{key}")
    return found[0], name


def _unique(values: list) -> list:
    """``values`` without repeats, in their order (a value given twice is one task, not two)."""
    out = []
    for v in values:
        if not any(v == u and type(v) is type(u) for u in out):
            out.append(v)
    return out


def parse_grid(text: str) -> tuple[str, list]:
    """'KEY=V1,V2,...' as (KEY, [values]); each value read as YAML 1.2 (1e-2 and 0.5 are numbers, true a
    bool, anything else text), repeats dropped."""
    key, sep, values = text.partition("=")
    if not sep or not key.strip() or not values:
        raise ValueError(f"--grid {text!r}: write KEY=V1,V2,... (e.g. h1.eps=0.05,0.1)")
    return key.strip(), _unique([parse_yaml(v, f"--grid {key.strip()}") for v in values.split(",")])


def parse_seeds(text: str | Sequence[str]) -> list[int]:
    """'1-10', '1,3,5' or '1-3,7', or a list of such words as a command line gives them ('1 2 3'), repeats
    dropped."""
    words = [text] if isinstance(text, str) else list(text)
    out = []
    for part in filter(None, (p for word in words for p in word.split(","))):
        a, sep, b = part.partition("-")
        try:
            out.extend(range(int(a), int(b) + 1) if sep else [int(a)])
        except ValueError:
            raise ValueError(f"--seeds {part!r}: write e.g. 1-10, 1,3,5 or 1 2 3") from None
    if not out:
        raise ValueError("--seeds: no seed given")
    return _unique(out)


class SeedsArgument(argparse.Action):
    """--seeds SEEDS...: each word a seed, a range or a comma list (1-10, 1,3,5, 1 2 3: every script takes all),
    parsed into a list of seeds."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs="+", metavar="SEEDS", **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        try:
            setattr(namespace, self.dest, parse_seeds(values))
        except ValueError as err:
            parser.error(str(err))


class ParadigmsArgument(argparse.Action):
    """--paradigms P...: each word a paradigm or a comma list (p,h,m or p h m: every script takes both), among
    ``among`` (default every paradigm)."""

    def __init__(self, option_strings, dest, among=None, **kwargs):
        from hk_common.paradigms import PARADIGMS
        self.among = tuple(among or PARADIGMS)
        super().__init__(option_strings, dest, nargs="+", metavar="PARADIGMS", **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        names = [p for word in values for p in word.split(",") if p]
        unknown = [p for p in names if p not in self.among]
        if unknown:
            parser.error(f"--paradigms: {', '.join(map(repr, unknown))} is not one of {', '.join(self.among)}")
        setattr(namespace, self.dest, list(dict.fromkeys(names)))


@dataclass(frozen=True)
class Task:
    """One run of a sweep: the swept keys' values, a paradigm, a seed."""
    values: tuple[tuple[str, object], ...]        # (grid key, value) pairs, in the grid's order
    paradigm: str
    seed: int

    @property
    def name(self) -> str:
        swept = "_".join(f"{k.rpartition('.')[2]}{v}" for k, v in self.values)
        return f"{self.paradigm}_s{self.seed}" + (f"_{swept}" if swept else "")

    def describe(self) -> str:
        return ", ".join([f"paradigm {self.paradigm}", f"seed {self.seed}",
                          *(f"{k} = {v}" for k, v in self.values)])


@dataclass
class Sweep:
    """The tasks of a sweep and how each is configured and run: the parameters file of the task's paradigm in
    ``files`` (or the one under "*"), with the task's paradigm (and its h2_settings) and seed, ``changes`` (section ->
    keys, for every task: e.g. a short schedule) and the task's grid values."""
    out: Path
    tasks: list[Task]
    files: dict[str, Path]
    changes: dict = field(default_factory=dict)
    graph: bool = False

    def config(self, task: Task) -> ExperimentConfig:
        """The task's configuration; ConfigError for a bad value."""
        cfg = load_experiment(self.files.get(task.paradigm, self.files.get("*")), seed=task.seed,
                              paradigm=task.paradigm)
        sections = {s: dict(v) for s, v in self.changes.items()}
        for key, value in task.values:
            section, name = grid_key(cfg, key)
            sections.setdefault(section, {})[name] = value
        return cfg.with_changes(**sections) if sections else cfg

    def run_dir(self, task: Task) -> Path:
        return self.out / "runs" / task.name

    def finished(self, task: Task) -> dict | None:
        """The task's row if its run is complete for its configuration as it is now; None (the task runs again)
        for a summary that is missing, unreadable, foreign or lacks a field of the row."""
        try:
            summary = json.loads((self.run_dir(task) / "summary.json").read_bytes().decode())
            ok = (isinstance(summary, dict) and summary.get("complete") is True and all(k in summary for k in ROW)
                  and summary.get("fingerprint") == fingerprint(self.config(task)))
        except (OSError, ValueError, RecursionError, ConfigError):      # (UnicodeDecodeError, JSONDecodeError)
            return None
        return summary if ok else None


def run_task(sweep: Sweep, task: Task) -> dict:
    """One task, in a worker: run it, write its summary (the row) last and whole; return the row."""
    from .batch import run_batch
    cfg = sweep.config(task)
    run_dir = sweep.run_dir(task)
    # What an earlier, unfinished run of the task left is replaced (an interrupted one is said to be).
    if interrupted(run_dir) is not None:
        print(f"task {task.name}: its earlier run was interrupted; running it again", file=sys.stderr)
    if sweep.graph:                     # (run_graph.py claims the directory for itself)
        params = run_dir.with_name(f"{task.name}.yaml")
        cfg.dump(params)
        proc = subprocess.run([sys.executable, str(RUN_GRAPH), "--quiet", "--config", str(params), "--run-dir",
                               str(run_dir), "--overwrite"], capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"graph run failed: {proc.stderr.strip()[-500:]}")
        summary = json.loads((run_dir / "summary.json").read_text())
        add_task_fields(run_dir, summary, cfg, task)
        write_manifest(run_dir, leave_out=(LOCK,))
        return summary
    claim = claim_run_dir(run_dir, overwrite=True)
    try:
        summary = run_batch(cfg, run_dir)
        add_task_fields(run_dir, summary, cfg, task)
    except Exception as err:
        claim.finish("failed", error=str(err))
        raise
    except BaseException:
        claim.release()                 # (its status says running: the task reads as interrupted)
        raise
    claim.finish("complete")
    return summary


def verify_sample(sweep: Sweep, done: list[Task], count: int, into: Path) -> dict[Task, str | None]:
    """``count`` of the finished tasks ``done``, spread evenly over them, each verified (verify_task) into
    ``into``/<task>: task -> None where its run directory holds and its rerun is identical, else what differs."""
    count = min(count, len(done))
    picked = [done[i * len(done) // count] for i in range(count)]
    return {task: verify_task(sweep, task, into / task.name) for task in picked}


def verify_task(sweep: Sweep, task: Task, into: Path) -> str | None:
    """None if the task's run directory is what its manifest says and its run, repeated from the directory's own
    config.yaml into ``into``, writes the same trajectory.csv byte for byte; otherwise the first difference."""
    from .batch import run_batch
    run_dir = sweep.run_dir(task)
    if sweep.graph:
        proc = subprocess.run([sys.executable, str(RUN_GRAPH), "--quiet", "--no-figure", "--verify", str(run_dir),
                               "--run-dir", str(into), "--overwrite"], capture_output=True, text=True)
        return None if proc.returncode == 0 else (proc.stderr.strip().splitlines() or ["(no message)"])[-1]
    try:
        check_manifest(run_dir, leave_out=(LOCK,))
    except ManifestError as err:
        return str(err)
    claim = claim_run_dir(into, overwrite=True)
    try:
        run_batch(load_experiment(run_dir / "config.yaml"), into)
    except BaseException:
        claim.release()
        raise
    claim.finish("complete")
    differs = first_difference(run_dir / "trajectory.csv", into / "trajectory.csv")
    return None if differs is None else f"its rerun's trajectory.csv differs {differs}"


def add_task_fields(run_dir: Path, summary: dict, cfg: ExperimentConfig, task: Task) -> None:
    """The task's row: its run's summary with the configuration's fingerprint and the swept values."""
    summary["fingerprint"] = fingerprint(cfg)
    summary["swept"] = dict(task.values)
    write_atomic(run_dir / "summary.json", json.dumps(summary, indent=2))


@dataclass
class Outcome:
    rows: dict[Task, dict]                 # every finished task's row, those of earlier runs included
    failed: dict[Task, str]                # task -> its error
    wall_s: float
    ran: int                               # tasks this call ran
    earlier: int = 0                       # tasks found done by an earlier call


def run_sweep(sweep: Sweep, scheduler: str | None = None, workers: int | None = None,
              progress: Callable[[str], None] = print) -> Outcome:
    """Run the tasks that are not finished yet on dask.distributed; every configuration is checked first, so that
    a bad one fails its task without starting it."""
    import dask
    from dask.distributed import Client, LocalCluster, as_completed
    rows = {t: row for t in sweep.tasks if (row := sweep.finished(t)) is not None}
    earlier = len(rows)
    todo = [t for t in sweep.tasks if t not in rows]
    failed: dict[Task, str] = {}
    for t in todo:
        try:
            sweep.config(t)
        except ConfigError as err:
            failed[t] = str(err)
    todo = [t for t in todo if t not in failed]
    t0 = time.perf_counter()
    progress(f"{len(sweep.tasks)} tasks: {len(rows)} already done, {len(failed)} with a bad configuration, "
             f"{len(todo)} to run")
    for t, err in failed.items():
        progress(f"  failed: {t.describe()}: {err}")
    if not todo:
        return Outcome(rows, failed, 0.0, 0, len(rows))
    cluster = None
    if scheduler is None:
        # Without the workers' statistical profiler: sampling the task's stack every 10 ms takes the GIL from a
        # run that needs all of it (the 30-run reproduction: 6 % slower than a process pool with it).
        with dask.config.set({"distributed.worker.profile.enabled": False}):
            cluster = LocalCluster(n_workers=workers or os.cpu_count(), threads_per_worker=1, processes=True,
                                   dashboard_address="127.0.0.1:0", silence_logs=40)
    client = Client(scheduler or cluster)
    try:
        progress(f"dask: {len(client.scheduler_info(n_workers=-1)['workers'])} worker(s), dashboard "
                 f"{client.dashboard_link}")
        futures = {client.submit(run_task, sweep, t, key=f"run-{t.name}-{sweep.out.name}", retries=RETRIES,
                                 pure=False): t for t in todo}
        done = 0
        for finished, future in enumerate(as_completed(futures), 1):
            task = futures[future]
            if future.status == "finished":
                rows[task] = future.result()
                done += 1
            else:
                failed[task] = f"{type(future.exception()).__name__}: {future.exception()}"
                progress(f"  failed: {task.describe()}: {failed[task]}")
            elapsed = time.perf_counter() - t0
            progress(f"  [{finished}/{len(todo)}] {done} done, {finished - done} failed, "
                     f"{elapsed:.0f} s elapsed, ETA {elapsed / finished * (len(todo) - finished):.0f} s"
                     + (f" ({task.describe()}: {rows[task]['goals_normal']} / {rows[task]['goals_defect']} goals)"
                        if task in rows else ""))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return Outcome(rows, failed, time.perf_counter() - t0, len(todo), earlier)


def tasks_of(grid: Iterable[tuple[str, list]], paradigms: Iterable[str], seeds: Iterable[int]) -> list[Task]:
    """Every combination of the grid's values, each paradigm and seed."""
    settings: list[tuple] = [()]
    for key, values in grid:
        settings = [s + ((key, v),) for s in settings for v in values]
    return [Task(s, p, seed) for s in settings for p in paradigms for seed in seeds]
