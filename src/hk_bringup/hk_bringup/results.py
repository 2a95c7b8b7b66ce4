"""What a run leaves behind: the trajectory's columns, the statistics of the test windows, the summary and the
run directory, and reading a trajectory back. Imports no rclpy."""
from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np

from hk_common.files import write_atomic
from hk_h1.controller import save_state
from hk_h2.qlearning import save_tables
from hk_h2.schedule import Schedule
from hk_h2.task import GoalReferee

from .params import ExperimentConfig

TRACE_COLUMNS = ("step", "time", "x", "y", "yaw", "vx", "vy", "yaw_rate", "wheel_fl", "wheel_fr", "wheel_rl",
                 "wheel_rr", "cmd_fl", "cmd_fr", "cmd_rl", "cmd_rr", "b_fl", "b_fr", "b_rl", "b_rr",
                 "active_goal", "contact", "defect")


def window_stats(cfg: ExperimentConfig, trace: np.ndarray) -> dict:
    """Path length and collisions (contacts begun) in each test window of the trace."""
    col = {name: i for i, name in enumerate(TRACE_COLUMNS)}
    out = {}
    for window, (a, b) in Schedule(cfg.h2, cfg.sim.control_dt).windows.items():
        part = trace[a:b]
        xy = part[:, [col["x"], col["y"]]]
        contact = part[:, col["contact"]] > 0
        out[f"path_m_{window}"] = float(np.hypot(*np.diff(xy, axis=0).T).sum()) if len(part) > 1 else 0.0
        out[f"collisions_{window}"] = int(np.count_nonzero(contact[1:] & ~contact[:-1])) if len(part) > 1 else 0
    return out


def goals_reached(cfg: ExperimentConfig, trace: np.ndarray) -> dict:
    """The goals reached in each test window (and outside them), refereed from the trace's own poses."""
    referee = GoalReferee(cfg.h2, cfg.sim.control_dt)
    x, y = TRACE_COLUMNS.index("x"), TRACE_COLUMNS.index("y")
    for row in trace:
        referee.follow(int(row[0]), (row[x], row[y]))
    return referee.reached


def summarize(cfg: ExperimentConfig, trace: np.ndarray, wall: float, complete: bool, graph: str, **extra) -> dict:
    """summary.json of a run, batch or graph alike; ``extra`` adds what only one of them measures."""
    reached = goals_reached(cfg, trace)
    return {"paradigm": cfg.paradigm, "seed": cfg.seed, "complete": complete, "steps": int(len(trace)),
            "simulated_s": float(len(trace) * cfg.sim.control_dt), "wall_s": wall, "graph": graph, **extra,
            "goals_normal": reached["normal"], "goals_defect": reached["defect"],
            "goals_outside_tests": reached["other"], **window_stats(cfg, trace)}


def write_run_dir(run_dir: Path, cfg: ExperimentConfig, trace: np.ndarray, summary: dict,
                  tables: list | None, write_config: bool = True, h1=None) -> None:
    """config.yaml (every parameter), trajectory.csv (exact doubles), q_tables.json, h1_state.json (H1's
    controller ``h1``), trace.png, and last summary.json; each file is complete or absent, never half-written."""
    from hk_sim.trace import plot_traces
    run_dir.mkdir(parents=True, exist_ok=True)
    if write_config:
        cfg.dump(run_dir / "config.yaml")
    tmp = run_dir / ".trajectory.csv.tmp"
    np.savetxt(tmp, trace, delimiter=",", header=",".join(TRACE_COLUMNS), comments="", fmt="%.17g")
    tmp.replace(run_dir / "trajectory.csv")
    if tables is not None:
        save_tables(run_dir / "q_tables.json", tables)
    if h1 is not None:
        save_state(run_dir / "h1_state.json", h1)
    a, b = Schedule(cfg.h2, cfg.sim.control_dt).windows["normal"]
    xy = trace[a:b, 2:4] if len(trace) > a else trace[:, 2:4]
    plot_traces(run_dir / "trace.png", cfg.sim, [(f"paradigm {cfg.paradigm}, seed {cfg.seed}: normal test, "
                                                  f"{summary['goals_normal']} goals", xy)], cfg.h2.reach_radius)
    write_atomic(run_dir / "summary.json", json.dumps(summary, indent=2))


def read_trace(path: Path) -> np.ndarray:
    """A trajectory.csv back as an array (columns TRACE_COLUMNS); a run stopped before its first step has none."""
    with open(path) as f:
        f.readline()                                   # the header
        rest = f.read()
    if not rest.strip():
        return np.empty((0, len(TRACE_COLUMNS)))
    return np.loadtxt(io.StringIO(rest), delimiter=",", ndmin=2)
