"""One experiment run: its configuration file, and the batch runner that wires the cores in one process.

The configuration is a ROS 2 parameters file, the same one the node graph is started with (``--params-file``):

    /**:                     {ros__parameters: {seed: 1}}          # every node
    /**/hk_sim:              {ros__parameters: {defect_time: 1300.0, ...}}   # SimConfig
    /**/hk_h1:               {ros__parameters: {eps: 0.1, ...}}    # HomeokineticConfig, or with
                                                                    # controller: sox | dep that one's config
    /**/hk_pre, /**/hk_post: {ros__parameters: {...}}              # PrePostConfig
    /**/hk_h2:               {ros__parameters: {paradigm: p, ...}} # H2Config

The batch runner steps exactly the dataflow of the lock-step graph: H2 sees the observation of step k and picks
b_k; the pre-processing divides x^R_k by b_{k-1}; H1 maps x^C_k to y^C_k; the post-processing sends b_k y^C_k;
the simulator steps. So the same seed and configuration give the same numbers in both.
"""
from __future__ import annotations

import dataclasses
import io
import json
import math
import time
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np
import yaml

from hk_common.config import ConfigError, as_dict, build
from hk_common.files import write_atomic
from hk_common.seeding import derive_rng, derive_seed
from hk_h1.controller import save_state
from hk_h1.controllers import CONTROLLERS, controller_class
from hk_h1.homeokinetic import HomeokineticConfig
from hk_prepost.config import PrePostConfig
from hk_prepost.framework import Framework
from hk_sim.config import SimConfig
from hk_sim.world import Simulator

from .goal_controller import Decision, GoalController, H2Config
from .qlearning import load_tables, save_tables
from .schedule import Schedule

# Section (node name) -> the core configuration it holds (hk_h1: of the default controller, or of the one
# its 'controller' key names).
SECTIONS = {"hk_sim": SimConfig, "hk_pre": PrePostConfig, "hk_h1": HomeokineticConfig,
            "hk_post": PrePostConfig, "hk_h2": H2Config}
# Parameters the nodes have beyond their core configuration; the batch runner reads the ones it needs.
_COMMON = {"seed", "stepping", "use_sim_time"}
NODE_KEYS = {"hk_sim": _COMMON | {"realtime_factor", "gui", "max_steps"}, "hk_pre": _COMMON, "hk_post": _COMMON,
             "hk_h1": _COMMON | {"state_period", "controller", "h1_state_out"},
             "hk_h2": _COMMON | {"control_dt", "q_table_in", "q_table_out"}}


@dataclasses.dataclass(frozen=True)
class ExperimentConfig:
    seed: int
    sim: SimConfig
    h1: HomeokineticConfig        # or SoxConfig, DepConfig: the config of h1_controller
    prepost: PrePostConfig
    h2: H2Config
    q_table_in: str = ""
    h1_controller: str = "homeokinetic"

    @property
    def paradigm(self) -> str:
        return self.h2.paradigm

    @property
    def steps(self) -> int:
        return round(self.h2.test_defect_end / self.sim.control_dt)

    def with_changes(self, seed: int | None = None, **sections) -> "ExperimentConfig":
        """A validated copy; ``sections`` maps sim/h1/prepost/h2 to dicts of changed keys."""
        new = {name: build(type(getattr(self, name)), {**as_dict(getattr(self, name)), **changes}, name)
               for name, changes in sections.items()}
        return dataclasses.replace(self, seed=self.seed if seed is None else seed, **new)

    def to_params(self) -> dict:
        """The configuration as a complete ROS 2 parameters document (every key, defaults included, except
        empty lists: ROS cannot type them, and empty is their default)."""
        def section(values: dict) -> dict:
            return {"ros__parameters": {k: v for k, v in values.items() if v != []}}
        return {"/**": section({"seed": self.seed}),
                "/**/hk_sim": section(as_dict(self.sim)),
                "/**/hk_pre": section(as_dict(self.prepost)),
                "/**/hk_h1": section({"controller": self.h1_controller, **as_dict(self.h1)}),
                "/**/hk_post": section(as_dict(self.prepost)),
                "/**/hk_h2": section({**as_dict(self.h2), "control_dt": self.sim.control_dt,
                                      "q_table_in": self.q_table_in})}

    def dump(self, path: Path) -> None:
        write_atomic(path, yaml.safe_dump(self.to_params(), sort_keys=False))


def _section_name(key: str) -> str | None:
    """'/**/hk_sim', '/hk/hk_sim', 'hk_sim' -> 'hk_sim'; '/**' -> '' (all nodes); anything else: None."""
    if key in ("/**", "**"):
        return ""
    name = key.rstrip("/").rsplit("/", 1)[-1]
    return name if name in SECTIONS else None


def parse_params(doc, where: str) -> dict[str, dict]:
    """A parameters document as {section: {key: value}}, with the '/**' keys merged into every section."""
    if not isinstance(doc, Mapping):
        raise ConfigError(f"{where}: expected a mapping of node names to 'ros__parameters'")
    shared, sections = {}, {name: {} for name in SECTIONS}
    for key, body in doc.items():
        name = _section_name(str(key))
        if name is None:
            raise ConfigError(f"{where}: unknown node '{key}'; known: /** and {', '.join(SECTIONS)}")
        if not isinstance(body, Mapping) or set(body) != {"ros__parameters"} or \
                not isinstance(body["ros__parameters"], Mapping):
            raise ConfigError(f"{where}: '{key}' must hold exactly one 'ros__parameters' mapping")
        (shared if name == "" else sections[name]).update(_flatten(body["ros__parameters"]))
    return {name: {**shared, **values} for name, values in sections.items()}


def _flatten(params: Mapping, prefix: str = "") -> dict:
    out = {}
    for k, v in params.items():
        if isinstance(v, Mapping):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def load_experiment(path: str | Path | None = None, **overrides) -> ExperimentConfig:
    """Read a parameters file (or only defaults when ``path`` is None); ConfigError names the file and the key.

    ``overrides`` may set seed and paradigm, as the command-line flags do.
    """
    where = str(path) if path else "defaults"
    doc = {}
    if path is not None:
        try:
            doc = yaml.safe_load(Path(path).read_text()) or {}
        except OSError as err:
            raise ConfigError(f"{where}: cannot read: {err.strerror}") from None
        except yaml.YAMLError as err:
            raise ConfigError(f"{where}: malformed YAML: {err}") from None
    sections = parse_params(doc, where)
    configs, extras = {}, {}
    for name, cls in SECTIONS.items():
        values = sections[name]
        node_only = {k: values.pop(k) for k in list(values) if k in NODE_KEYS[name]}
        extras[name] = node_only
        if name == "hk_h1":
            try:
                cls = controller_class(node_only.get("controller", "homeokinetic")).Config
            except ConfigError as err:
                raise ConfigError(f"{where}: node hk_h1: {err}") from None
        configs[name] = build(cls, values, f"{where}: node {name}", strict=True)
    if configs["hk_pre"] != configs["hk_post"]:
        raise ConfigError(f"{where}: hk_pre and hk_post must share one pre/post configuration")
    seeds = {extras[n].get("seed", 0) for n in SECTIONS}
    if len(seeds) != 1:
        raise ConfigError(f"{where}: 'seed' differs between nodes ({sorted(seeds)}); set it once under /**")
    seed = overrides.get("seed", seeds.pop())
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2 ** 32:
        raise ConfigError(f"{where}: 'seed' must be an integer in [0, 2^32), got {seed!r}")
    h2 = configs["hk_h2"]
    if "paradigm" in overrides and overrides["paradigm"] is not None:
        h2 = build(H2Config, {**as_dict(h2), "paradigm": overrides["paradigm"]}, f"{where}: node hk_h2")
    dt = extras["hk_h2"].get("control_dt", configs["hk_sim"].control_dt)
    if not isinstance(dt, (int, float)) or not math.isclose(dt, configs["hk_sim"].control_dt):
        raise ConfigError(f"{where}: hk_h2 'control_dt' ({dt}) must equal the simulator's physics_dt * substeps "
                          f"({configs['hk_sim'].control_dt})")
    q_in = extras["hk_h2"].get("q_table_in", "")
    if not isinstance(q_in, str):
        raise ConfigError(f"{where}: hk_h2 'q_table_in' must be a file name")
    return ExperimentConfig(seed, configs["hk_sim"], configs["hk_h1"], configs["hk_pre"], h2, q_in,
                            extras["hk_h1"].get("controller", "homeokinetic"))


# -- the batch runner --------------------------------------------------------------------------------------------
TRACE_COLUMNS = ("step", "time", "x", "y", "yaw", "vx", "vy", "yaw_rate", "wheel_fl", "wheel_fr", "wheel_rl",
                 "wheel_rr", "cmd_fl", "cmd_fr", "cmd_rl", "cmd_rr", "b_fl", "b_fr", "b_rl", "b_rr",
                 "active_goal", "contact", "defect")


class Run:
    """The cores of one experiment, wired as the lock-step graph wires its nodes. ``step()`` advances one
    control step and returns the trace row of that step."""

    def __init__(self, cfg: ExperimentConfig):
        self.cfg = cfg
        self.sim = Simulator(cfg.sim)
        tables = load_tables(cfg.q_table_in, len(cfg.h2.goals) // 2) if cfg.q_table_in else None
        self.h2 = GoalController(cfg.h2, cfg.sim.control_dt, derive_rng(cfg.seed, "h2"), tables)
        self.framework = None
        if cfg.paradigm != "m":
            h1 = CONTROLLERS[cfg.h1_controller](4, 4, derive_rng(cfg.seed, "h1"), cfg.h1)
            self.framework = Framework(h1, cfg.prepost.make())
        self.obs = self.sim.reset(derive_seed(cfg.seed, "sim"))

    def step(self) -> list[float]:
        obs = self.obs
        decision: Decision = self.h2.step(obs.step, obs.pose, obs.wheel)
        if self.framework is None:
            command, b = decision.motors, np.ones(4)
        else:
            self.framework.prepost.request(decision.b)
            command = self.framework.step(obs.wheel)
            b = self.framework.prepost.b
        self.obs = self.sim.step(command)
        return [obs.step, obs.time, *obs.pose, *obs.velocity, *obs.wheel, *command, *b, self.h2.task.active,
                float(obs.contact), float(obs.defect)]

    def close(self) -> None:
        self.sim.close()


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


def summarize(cfg: ExperimentConfig, trace: np.ndarray, h2: GoalController, wall: float, complete: bool) -> dict:
    return {"paradigm": cfg.paradigm, "seed": cfg.seed, "complete": complete, "steps": int(len(trace)),
            "simulated_s": float(len(trace) * cfg.sim.control_dt), "wall_s": wall, "graph": "batch",
            "goals_normal": h2.reached["normal"], "goals_defect": h2.reached["defect"],
            "goals_outside_tests": h2.reached["other"], **window_stats(cfg, trace)}


def run_batch(cfg: ExperimentConfig, run_dir: Path | None = None,
              progress: Callable[[int, int, dict], None] | None = None, progress_every: int = 600) -> dict:
    """Run the whole schedule in this process; write the run directory if given; return the summary.

    Interrupted (KeyboardInterrupt), it still writes what it has, marked ``complete: false``, then re-raises.
    """
    t0 = time.perf_counter()
    run = Run(cfg)
    rows, complete = [], False
    try:
        for k in range(cfg.steps):
            rows.append(run.step())
            if progress and (k + 1) % progress_every == 0:
                progress(k + 1, cfg.steps, run.h2.status())
        complete = True
    finally:
        run.close()
        trace = np.array(rows, dtype=float).reshape(-1, len(TRACE_COLUMNS))
        summary = summarize(cfg, trace, run.h2, time.perf_counter() - t0, complete)
        if run_dir is not None:
            write_run_dir(Path(run_dir), cfg, trace, summary, run.h2.tables,
                          h1=run.framework.controller if run.framework else None)
    return summary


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
