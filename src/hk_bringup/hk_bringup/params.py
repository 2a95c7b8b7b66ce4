"""The experiment's parameters: one ROS 2 parameters file, the same one the node graph is started with
(``--params-file``), read and validated into an ExperimentConfig. Imports no rclpy.

    /**:                     {ros__parameters: {seed: 1}}          # every node
    /**/hk_sim:              {ros__parameters: {defect_time: 1300.0, ...}}   # SimConfig
    /**/hk_h1:               {ros__parameters: {eps: 0.1, ...}}    # HomeokineticConfig, or with
                                                                    # controller: sox | dep that one's config
    /**/hk_pre, /**/hk_post: {ros__parameters: {...}}              # PrePostConfig
    /**/hk_h2:               {ros__parameters: {paradigm: p, ...}} # H2Config
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path

import yaml

from hk_common.config import ConfigError, as_dict, build
from hk_common.files import write_atomic
from hk_h1.controllers import controller_class
from hk_h1.homeokinetic import HomeokineticConfig
from hk_h2.goal_controller import H2Config
from hk_prepost.config import PrePostConfig
from hk_sim.config import SimConfig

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
    # Node-only parameters the file set (e.g. hk_h1's state_period), per node: the graph's nodes get them too.
    node_params: Mapping[str, Mapping] = dataclasses.field(default_factory=dict)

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
        extra = {name: dict(self.node_params.get(name, {})) for name in SECTIONS}
        return {"/**": section({"seed": self.seed}),
                "/**/hk_sim": section({**as_dict(self.sim), **extra["hk_sim"]}),
                "/**/hk_pre": section({**as_dict(self.prepost), **extra["hk_pre"]}),
                "/**/hk_h1": section({"controller": self.h1_controller, **as_dict(self.h1), **extra["hk_h1"]}),
                "/**/hk_post": section({**as_dict(self.prepost), **extra["hk_post"]}),
                "/**/hk_h2": section({**as_dict(self.h2), "control_dt": self.sim.control_dt,
                                      "q_table_in": self.q_table_in, **extra["hk_h2"]})}

    def dump(self, path: Path) -> None:
        write_atomic(path, yaml.safe_dump(self.to_params(), sort_keys=False))


def _section_name(key: str) -> str | None:
    """'/**/hk_sim', '/hk/hk_sim', 'hk_sim' -> 'hk_sim'; '/**' -> '' (all nodes); anything else: None."""
    if key in ("/**", "**"):
        return ""
    name = key.rstrip("/").rsplit("/", 1)[-1]
    return name if name in SECTIONS else None


def parse_params(doc, where: str) -> dict[str, dict]:
    """A parameters document as {section: {key: value}}. A '/**' key goes to every section that knows it (as a
    ROS node ignores wildcard parameters it does not declare); one that no section knows is an error."""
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
    known = {name: _known_keys(name, sections[name]) for name in SECTIONS}
    for key in shared:
        if not any(key in keys for keys in known.values()):
            raise ConfigError(f"{where}: /**: unknown key '{key}': no node has it")
    return {name: {**{k: v for k, v in shared.items() if k in known[name]}, **values}
            for name, values in sections.items()}


def _known_keys(name: str, values: Mapping) -> set[str]:
    """The keys section ``name`` takes: its core configuration's (for hk_h1, of the controller it names) and its
    node-only ones."""
    cls = SECTIONS[name]
    if name == "hk_h1":
        try:
            cls = controller_class(values.get("controller", "homeokinetic")).Config
        except ConfigError:
            pass                                    # load_experiment names the bad controller
    return {f.name for f in dataclasses.fields(cls)} | NODE_KEYS[name]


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
    if configs["hk_sim"].goals != configs["hk_h2"].goals:
        raise ConfigError(f"{where}: 'goals' differ between hk_sim (the arena's markers) and hk_h2 (the task): set "
                          f"them once, under /**")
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
    # What the config holds already, or what a run sets itself, is not carried as a node-only parameter.
    handled = {"seed", "controller", "control_dt", "q_table_in", "use_sim_time", "stepping"}
    node_params = {n: {k: v for k, v in extras[n].items() if k not in handled} for n in SECTIONS}
    return ExperimentConfig(seed, configs["hk_sim"], configs["hk_h1"], configs["hk_pre"], h2, q_in,
                            extras["hk_h1"].get("controller", "homeokinetic"),
                            {n: values for n, values in node_params.items() if values})

