"""The performance tables of the README and docs/performance.md, made from the figures that bench.py keeps (one
JSON per benchmark in docs/bench/): a figure in either table is one of those files, with when and on what it was
measured. bench.py writes them after each run; tests/test_bench.py checks that the pages hold them."""
from __future__ import annotations

import json
from pathlib import Path

# benchmark -> (what it measures, the figures the README shows: (key, what the figure is))
HEADLINES = {
    "graph": ("the lock-step graph, recording every topic, beside the batch runner and its floor", [
        ("batch_steps_per_s", "batch runner, control steps/s"), ("composed_steps_per_s", "composed graph"),
        ("composed_vs_batch", "composed / batch"), ("composed_vs_floor", "composed / its floor"),
        ("processes_steps_per_s", "one process per node"), ("processes_vs_floor", "processes / their floor")]),
    "simulator": ("the simulator core beside its floor (its own pybullet calls alone) and Bullet alone", [
        ("core_steps_per_s", "core, control steps/s"), ("floor_steps_per_s", "floor"),
        ("bullet_alone_steps_per_s", "Bullet alone"), ("core_vs_floor", "core / floor"),
        ("core_vs_bullet_alone", "core / Bullet alone")]),
    "controller": ("one H1 step with the pre-/post-processing", [
        ("h1_exact_step_us", "us"), ("h1_share_of_control_step", "share of the control step")]),
    "env": ("the Gymnasium environment (hk/GoalEnv-v0) beside the batch runner", [
        ("env_control_steps_per_s", "control steps/s"), ("env_vs_batch", "env / batch")]),
    "hexapod": ("the hexapod beside the Nimm4", [
        ("hexapod_full_run_s", "hexapod full run, s"), ("nimm4_full_run_s", "Nimm4"),
        ("full_run_ratio", "hexapod / Nimm4")]),
    "sweep": ("sweeps on dask (LocalCluster) beside a process pool", [
        ("dask_1_workers_tasks_per_min", "short tasks a minute, 1 worker"),
        ("dask_2_workers_tasks_per_min", "2 workers"), ("pool_2_workers_tasks_per_min", "a pool of 2"),
        ("full_run_s", "a full run, s")]),
    "video": ("rendering a run to a video beside the encoder alone", [
        ("render_s", "render, s"), ("floor_encode_only_s", "encoder alone"),
        ("render_vs_floor", "render / encoder")]),
    "features": ("what each of a run's guarantees costs the lock-step step, beside the floor", [
        ("composed_vs_floor", "composed / its floor"), ("composed_share_views", "share of its step: the views"),
        ("composed_share_partition", "the partition"), ("composed_share_parameter_events", "/parameter_events"),
        ("composed_unnamed", "unnamed"), ("processes_vs_floor", "processes / their floor"),
        ("processes_share_views", "share of their step: the views"), ("processes_share_partition", "the partition"),
        ("processes_share_parameter_events", "/parameter_events"), ("processes_unnamed", "unnamed"),
        ("processes_cpu_gap_to_floor", "share of their CPU a step the floor does not spend"),
        ("processes_cpu_share_views", "the views' share of that CPU"),
        ("processes_cpu_over_floor_supervisor_us", "CPU a step beyond the floor's process, us: the supervisor"),
        ("processes_cpu_over_floor_hk_h1_us", "H1"), ("work_hk_h1_us", "H1's part of the batch runner's step, us"),
        ("work_h1_loop_us", "H1's step in a loop"), ("work_h1_woken_us", "woken once a step in a process of its own")]),
    "viewer": ("the live Foxglove view against the graph without it", [
        ("processes_with_client_vs_without", "one process per node, a client on every channel"),
        ("composed_with_client_vs_without", "composed")]),
    "robot": ("the graph on the MuJoCo robot through the bridge", [
        ("highest_factor_under_1pct_late_processes", "highest real-time factor under 1 % late, processes"),
        ("highest_factor_under_1pct_late_composed", "composed"),
        ("node_death_to_zero_command_s", "a node's death to the zero command, s"),
        ("bridge_cpu_per_step_us", "the bridge's CPU, us a step")]),
    "cli": ("one hkros2.py call against a graph that is up", [
        ("node_list_s", "node list, s"), ("topic_list_s", "topic list"), ("param_get_s", "param get"),
        ("floor_node_discovery_s", "floor: seeing the graph's nodes")]),
    "engines": ("the MuJoCo engine beside pybullet and its floor (MuJoCo alone), the graph on it beside its batch "
                "runner", [
        ("pybullet_batch_steps_per_s", "batch runner, control steps/s: pybullet"),
        ("mujoco_batch_steps_per_s", "MuJoCo"), ("mujoco_vs_pybullet_batch", "MuJoCo / pybullet"),
        ("mujoco_core_vs_floor", "MuJoCo core / MuJoCo alone"),
        ("best_ratio_with_the_core_at_its_floor", "MuJoCo / pybullet with the core at its floor"),
        ("mujoco_composed_vs_batch", "composed graph / batch on MuJoCo"),
        ("mujoco_processes_vs_batch", "processes / batch"),
        ("mujoco_30_runs_on_2_cores_s", "30 full runs on 2 cores, s")]),
    "contact": ("the contact model's rewrite: the batch runner against its sources before", [
        ("batch_speedup", "batch runner, x"), ("full_run_speedup", "a full run, x")]),
}
README_START, README_END = "<!-- performance table: scripts/bench.py -->", "<!-- end of the performance table -->"
FULL_START, FULL_END = "<!-- every kept figure: scripts/bench.py -->", "<!-- end of the kept figures -->"


def kept(results: Path) -> dict[str, dict]:
    """The kept files, benchmark name -> its JSON, in HEADLINES' order."""
    return {name: json.loads((results / f"{name}.json").read_text()) for name in HEADLINES
            if (results / f"{name}.json").exists()}


def shown(value) -> str:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    return f"{value:,.3g}" if abs(value) < 1000 else f"{value:,.0f}"


def when(measured: dict) -> str:
    load = measured.get("load_before", [None])[0]
    return (f"{measured['date'][:10]}, {measured['commit']}, {measured['cpus']} cores"
            + (f", load {load:.1f}" if load is not None else ""))


def readme_table(results: Path) -> list[str]:
    """A row per kept benchmark: what it measures, its headline figures, its target, when it was measured."""
    lines = ["| what (`bench.py --only NAME`) | figures (median; [min, max] over rounds) | target | measured |",
             "|---|---|---|---|"]
    for name, doc in kept(results).items():
        what, keys = HEADLINES[name]
        figures = doc["figures"]
        cells = "; ".join(f"{label} {shown(figures[key])}" for key, label in keys if key in figures)
        lines.append(f"| {what} (`{name}`) | {cells} | {figures.get('target', '')} | {when(doc['measured'])} |")
    missing = [name for name in HEADLINES if not (results / f"{name}.json").exists()]
    if missing:
        lines += ["", f"Not measured into docs/bench/ yet: {', '.join(missing)}."]
    return lines


def full_tables(results: Path) -> list[str]:
    """Every figure of every kept file, a table per benchmark."""
    lines = []
    for name, doc in kept(results).items():
        lines += [f"**{name}** ({when(doc['measured'])}; options {doc.get('options', {})})", "",
                  "| figure | value |", "|---|---|"]
        lines += [f"| {key} | {shown(value)} |" for key, value in doc["figures"].items() if key != "target"]
        lines.append("")
    return lines


def between(text: str, start: str, end: str, lines: list[str]) -> str:
    """``text`` with what lies between the markers ``start`` and ``end`` replaced by ``lines``."""
    head, found, rest = text.partition(start)
    if not found or end not in rest:
        raise ValueError(f"the page has no {start} ... {end}")
    return "\n".join([head + start, *lines, end]) + rest.partition(end)[2]


def tables_in(page: str, results: Path, readme: bool) -> str:
    """``page`` (the README or docs/performance.md) with its table made from ``results``."""
    if readme:
        return between(page, README_START, README_END, readme_table(results))
    return between(page, FULL_START, FULL_END, full_tables(results))
