"""The experiment's parameters: one ROS 2 parameters file, the same one the node graph is started with
(``--params-file``), read and validated into an ExperimentConfig. Imports no rclpy.

    /**:                     {ros__parameters: {seed: 1, goals: [...], test_defect_end: 1960.0, ...}}
                                                         # every node: the seed and the task (TaskConfig)
    /**/hk_sim:              {ros__parameters: {defect_time: 1300.0, ...}}   # SimConfig with the body's
                                                                    # Params (robot: nimm4 | ...), SimNodeParams
    /**/hk_h1:               {ros__parameters: {eps: 0.1, ...}}    # HomeokineticConfig, or with
                                                                    # controller: NAME (hk_h1.controllers)
                                                                    # that one's config
    /**/hk_pre, /**/hk_post: {ros__parameters: {...}}              # PrePostConfig
    /**/hk_h2:               {ros__parameters: {paradigm: p, ...}} # H2Config, H2NodeParams

Every key is declared once, with param(): in a core's configuration or in a node's parameters class (NodeParams
and its subclasses); a key that no node reads is an error naming the file, the node and the key. Under hk_sim, the
keys of another body than the one the run simulates are let pass, as its node lets them (it does not declare
them): a run directory's config.yaml from before the bodies had parameters of their own still reads.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path

import yaml

from hk_common.config import ConfigError, as_dict, build, nearest, resolved
from hk_common.files import write_atomic
from hk_common.inputs import load_yaml_file
from hk_common.node_params import NodeParams
from hk_common.paradigms import PARADIGMS
from hk_common.task import TaskConfig
from hk_common.topics import topic_table
from hk_h1.controllers import H1NodeParams, controller_class
from hk_h1.homeokinetic import HomeokineticConfig
from hk_h2.config import H2Config, H2NodeParams
from hk_h2.policy import SHIPPED_POLICY, LinearPolicy
from hk_h2.qlearning import QTableError, load_tables
from hk_prepost.config import PrePostConfig
from hk_sim.config import SimConfig, SimNodeParams, all_sim_keys
from hk_sim.engines import check_keys as check_engine_keys
from hk_sim.engines import reads as engine_reads

# Section (node name) -> the core configuration it holds (hk_h1: of the default controller, or of the one
# its 'controller' key names), and the node's own parameters.
SECTIONS = {"hk_sim": SimConfig, "hk_pre": PrePostConfig, "hk_h1": HomeokineticConfig,
            "hk_post": PrePostConfig, "hk_h2": H2Config}
# The quick schedule (--quick): the paper's phases, each much shorter, so that a run counts goals in both tests
# within seconds: H1 alone 20 s, learning to 60 s, decay to 90 s, normal test 90-150 s, defect at 155 s, defective
# test 160-220 s.
QUICK = {"task": {"h1_only_end": 20.0, "constant_end": 60.0, "decay_end": 90.0, "test_normal_start": 90.0,
                  "test_normal_end": 150.0, "test_defect_start": 160.0, "test_defect_end": 220.0,
                  "training_goal_period": 20.0},
         "sim": {"defect_time": 155.0}}
NODE_PARAMS = {"hk_sim": SimNodeParams, "hk_pre": NodeParams, "hk_h1": H1NodeParams, "hk_post": NodeParams,
               "hk_h2": H2NodeParams}
TASK_KEYS = {f.name for f in dataclasses.fields(TaskConfig)}      # under /** only: hk_sim and hk_h2 read them
ROS_KEYS = {"use_sim_time"}                                        # what rclpy declares on every node itself
# Node parameters the configuration holds in fields of its own, that the body defines, or that a run sets itself.
HELD = {"seed", "controller", "control_dt", "q_table_in", "stepping", "motors", "learn_flag"}
ROLE_NAMES = {"BridgeParams": "the robot bridge (hk_robot)"}       # a stand-in's parameters, named for a user


@dataclasses.dataclass(frozen=True)
class ExperimentConfig:
    seed: int
    sim: SimConfig
    task: TaskConfig
    h1: HomeokineticConfig        # or SoxConfig, DepConfig: the config of h1_controller
    prepost: PrePostConfig
    h2: H2Config
    q_table_in: str = ""
    h1_controller: str = "homeokinetic"
    # Node-only parameters the file set (e.g. hk_h1's state_period), per node: the graph's nodes get them too.
    node_params: Mapping[str, Mapping] = dataclasses.field(default_factory=dict)
    # A project node in another's place (graph.ROLES: the robot bridge as hk_sim): its parameters, every one.
    stand_ins: Mapping[str, NodeParams] = dataclasses.field(default_factory=dict)

    @property
    def paradigm(self) -> str:
        return self.h2.paradigm

    @property
    def motors(self) -> tuple[str, ...]:
        """The robot's motor names, as the simulated body defines them."""
        return self.sim.motors

    @property
    def topics(self) -> dict[str, tuple[str, ...]]:
        """The topics' layouts for this run: its body's motors, its H1's internals on h1_state; the learning
        hold's topic only with a hold (hk_common.dataflow)."""
        return topic_table(self.motors, controller_class(self.h1_controller).internal_names(self.motors),
                           hold=bool(self.learning_hold))

    @property
    def learning_hold(self) -> int:
        """The framework's learning hold (hk_prepost.hold): steps H1 acts without learning after b changes; 0 in
        the paper's framework and in a paradigm without the framework."""
        return self.prepost.learning_hold if PARADIGMS[self.paradigm].framework else 0

    @property
    def steps(self) -> int:
        return round(self.task.test_defect_end / self.sim.control_dt)

    def with_changes(self, seed: int | None = None, **sections) -> "ExperimentConfig":
        """A validated copy; ``sections`` maps sim/task/h1/prepost/h2 to dicts of changed keys."""
        new = {name: build(type(getattr(self, name)), {**as_dict(getattr(self, name)), **changes}, name)
               for name, changes in sections.items()}
        out = dataclasses.replace(self, seed=self.seed if seed is None else seed, **new)
        out.check()
        return out

    def check(self) -> None:
        """ConfigError if the sections do not fit each other: the goals in the arena, the framework and H2's
        actions to the robot's motors; or if a file H2 will read (q_table_in, the policy of paradigm c) is not one
        it can read: a run fails here, before any node starts, rather than in H2's node."""
        self.task.check_inside(self.sim.arena_size / 2)
        self.prepost.make(len(self.motors))
        self.h2.check_motors(len(self.motors))
        if self.q_table_in:
            try:
                load_tables(self.q_table_in, len(self.task.goal_points))
            except QTableError as err:
                raise ConfigError(f"hk_h2 'q_table_in': {err}") from None
        if PARADIGMS[self.paradigm].policy == "learned":
            LinearPolicy.load(self.h2.policy_in or SHIPPED_POLICY)

    def to_params(self) -> dict:
        """The configuration as a complete ROS 2 parameters document (every key, defaults included, except
        empty lists: ROS cannot type them, and empty is their default)."""
        def section(values: dict) -> dict:
            return {"ros__parameters": {k: v for k, v in values.items() if v != []}}
        extra = {name: dict(self.node_params.get(name, {})) for name in SECTIONS}
        return {"/**": section({"seed": self.seed, "motors": list(self.motors), **as_dict(self.task)}),
                "/**/hk_sim": section(self._sim_section(extra["hk_sim"])),
                "/**/hk_pre": section({**as_dict(self.prepost), **extra["hk_pre"]}),
                "/**/hk_h1": section({"controller": self.h1_controller, **as_dict(self.h1),
                                      "learn_flag": bool(self.prepost.learning_hold), **extra["hk_h1"]}),
                "/**/hk_post": section({**as_dict(self.prepost), **extra["hk_post"]}),
                "/**/hk_h2": section({**as_dict(self.h2), "control_dt": self.sim.control_dt,
                                      "q_table_in": self.q_table_in, **extra["hk_h2"]})}

    def _sim_section(self, extra: dict) -> dict:
        """The simulator's section: the simulator's configuration, or with a stand-in in its place (the robot
        bridge) what that node reads of it (its class's SIM_KEYS) and every parameter of its own, as it ran."""
        stand_in = self.stand_ins.get("hk_sim")
        if stand_in is None:            # (what the engine reads: a key of another engine is refused on reading)
            return {**{k: v for k, v in as_dict(self.sim).items() if engine_reads(k, self.sim)}, **extra}
        sim, own = as_dict(self.sim), as_dict(stand_in)
        return {**{k: sim[k] for k in type(stand_in).SIM_KEYS}, **{k: v for k, v in own.items() if k not in HELD},
                **{k: v for k, v in extra.items() if k in ROS_KEYS}}

    def dump(self, path: Path) -> None:
        write_atomic(path, yaml.safe_dump(self.to_params(), sort_keys=False))


def _section_name(key: str) -> str | None:
    """'/**/hk_sim', '/hk/hk_sim', 'hk_sim' -> 'hk_sim'; '/**' -> '' (all nodes); anything else: None."""
    if key in ("/**", "**"):
        return ""
    name = key.rstrip("/").rsplit("/", 1)[-1]
    return name if name in SECTIONS else None


def parse_params(doc, where: str) -> tuple[dict, dict[str, dict]]:
    """A parameters document as (task keys, {section: {key: value}}). A '/**' key goes to every section that
    knows it (as a ROS node ignores wildcard parameters it does not declare); one that no section knows is an
    error, and so is a task key under one node: the task is set once, for all."""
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
        values = _flatten(body["ros__parameters"])
        if name and TASK_KEYS & set(values):
            raise ConfigError(f"{where}: {key}: {', '.join(sorted(TASK_KEYS & set(values)))} belong to the goal "
                              f"task that hk_sim's referee and hk_h2 share: set them once, under /**")
        (shared if name == "" else sections[name]).update(values)
    known = {name: _known_keys(name, sections[name]) for name in SECTIONS}
    for key in set(shared) - TASK_KEYS:
        if not any(key in keys for keys in known.values()):
            raise ConfigError(f"{where}: /**: unknown key '{key}': no node has it")
    every_node = {f.name for f in dataclasses.fields(NodeParams)}     # (a bad one named as /**'s, not a node's)
    build(NodeParams, {k: v for k, v in shared.items() if k in every_node}, f"{where}: /**", strict=True)
    task = {k: v for k, v in shared.items() if k in TASK_KEYS}
    return task, {name: {**{k: v for k, v in shared.items() if k in known[name]}, **values}
                  for name, values in sections.items()}


def _core_class(name: str, values: Mapping, where: str = "config"):
    """Section ``name``'s core configuration class (for hk_h1, of the controller its values name; for hk_sim, with
    the parameters of the body its values name)."""
    if name == "hk_h1":
        return controller_class(values.get("controller", "homeokinetic")).Config
    return resolved(SECTIONS[name], values, f"{where}: node {name}", strict=True)


def _known_keys(name: str, values: Mapping) -> set[str]:
    """The keys section ``name`` takes: its core configuration's and its node's own."""
    try:
        cls = _core_class(name, values)
    except ConfigError:
        cls = SECTIONS[name]                        # load_experiment names the bad controller
    keys = {f.name for f in dataclasses.fields(cls)} | {f.name for f in dataclasses.fields(NODE_PARAMS[name])} \
        | ROS_KEYS
    return keys | all_sim_keys() if name == "hk_sim" else keys


def check_declared(values: Mapping, declared: Mapping | None, where: str) -> dict:
    """A user's node's own ``values``, checked against the parameters it ``declared`` (name -> default: a value
    must have its default's type; an int does for a float) if it declared them; ConfigError naming the key."""
    if declared is None:
        return dict(values)
    unknown = sorted(set(values) - set(declared))
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(map(repr, unknown))}{nearest(unknown, declared)}; "
                          f"it declares: {', '.join(declared) or 'none'}")
    for key, value in values.items():
        default = declared[key]
        numeric = isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool)
        if not (type(value) is type(default) or numeric):
            raise ConfigError(f"{where}: '{key}' = {value!r} must be a {type(default).__name__}, as its default "
                              f"{default!r} is")
    return {k: float(v) if isinstance(declared[k], float) else v for k, v in values.items()}


def _flatten(params: Mapping, prefix: str = "") -> dict:
    out = {}
    for k, v in params.items():
        if isinstance(v, Mapping):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def load_experiment(path: str | Path | None = None, swapped: Mapping[str, Mapping | None] | None = None,
                    **overrides) -> ExperimentConfig:
    """Read a parameters file (or only defaults when ``path`` is None); ConfigError names the file and the key.

    ``swapped``: the sections of users' nodes (graph.declared_parameters): there a key the project's node does not
    have is the user's node's own, checked against the parameters it declares (name -> default) if it declares
    them, and passed to it; and of the project's nodes in another's place (graph.ROLES): there the node's own
    parameters class takes the place of that node's. ``overrides`` may set seed and paradigm, as the command-line
    flags do.
    """
    swapped = swapped or {}
    where = str(path) if path else "defaults"
    doc = {}
    if path is not None:
        doc = load_yaml_file(path) or {}
    task_values, sections = parse_params(doc, where)
    for name, values in sections.items():       # a key of another node's, set under this one: say whose it is
        if name in swapped:
            continue
        for key in set(values) - _known_keys(name, values):
            owners = [n for n in SECTIONS if n != name and key in _known_keys(n, sections[n])]
            if owners:
                raise ConfigError(f"{where}: node {name}: '{key}' is not its key but {' and '.join(owners)}'s: "
                                  f"set it there (or under /**)")
    task = build(TaskConfig, task_values, f"{where}: /** (the task)", strict=True)
    configs, params, given, node_params = {}, {}, {}, {}
    for name in SECTIONS:
        values = sections[name]
        role = swapped.get(name) if isinstance(swapped.get(name), type) else None   # a project node in its place
        node_class = role or NODE_PARAMS[name]
        own = {f.name for f in dataclasses.fields(node_class)}
        node_only = given[name] = {k: values.pop(k) for k in list(values) if k in own}
        ros = {k: values.pop(k) for k in ROS_KEYS & set(values)}      # rclpy's own: passed on, as given
        if role:                    # a key of neither the node nor the section it reads: named, with the nearest
            unknown = sorted(set(values) - all_sim_keys())
            if unknown:
                who = ROLE_NAMES.get(role.__name__, role.__name__)
                raise ConfigError(f"{where}: node {name}: unknown key(s) {', '.join(map(repr, unknown))}"
                                  f"{nearest(unknown, own | all_sim_keys())}; {who} has: {', '.join(own)}")
        if not role:                # (a role's are checked below, with the body's motors)
            params[name] = build(node_class, node_only, f"{where}: node {name}", strict=True)
        node_params[name] = {k: v for k, v in {**node_only, **ros}.items() if k not in HELD}
        cls = _core_class(name, {**node_only, **values}, where)
        if name in swapped and not role:
            stock = {f.name for f in dataclasses.fields(cls)}
            users = {k: values.pop(k) for k in list(values) if k not in stock}
            node_params[name].update(check_declared(users, swapped[name], f"{where}: node {name} (a user's node)"))
        if name == "hk_sim":              # another body's keys: let pass, as the node does (a key of none: not)
            fields, any_body = {f.name for f in dataclasses.fields(cls)}, all_sim_keys()
            values = {k: v for k, v in values.items() if k in fields or k not in any_body}
        configs[name] = build(cls, values, f"{where}: node {name}", strict=True)
        if name == "hk_sim" and not role:
            try:
                check_engine_keys(values, configs[name])
            except ConfigError as err:
                raise ConfigError(f"{where}: node {name}: {err}") from None
    for name, role in swapped.items():
        if isinstance(role, type):          # (its motors are the body's: what the run will give it)
            params[name] = build(role, {**given[name], "motors": configs["hk_sim"].motors}, f"{where}: node {name}",
                                 strict=True)
            try:
                params[name].check_sim(configs["hk_sim"])       # (what it reads of the simulator's section)
            except ConfigError as err:
                raise ConfigError(f"{where}: node {name}: {err}") from None
    if configs["hk_pre"] != configs["hk_post"]:
        differ = [k for k, v in as_dict(configs["hk_pre"]).items() if as_dict(configs["hk_post"])[k] != v]
        raise ConfigError(f"{where}: hk_pre and hk_post must share one pre/post configuration: "
                          f"they differ in {', '.join(differ)} (set it once, under /**)")
    seeds = {params[n].seed for n in SECTIONS}
    if len(seeds) != 1:
        raise ConfigError(f"{where}: 'seed' differs between nodes ({sorted(seeds)}); set it once under /**")
    seed = overrides.get("seed", seeds.pop())
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2 ** 32:
        named = "the seed given (--seed)" if "seed" in overrides else f"{where}: 'seed'"
        raise ConfigError(f"{named} must be an integer in [0, 2^32), got {seed!r}")
    h2 = configs["hk_h2"]
    if overrides.get("paradigm") is not None:
        chosen = overrides["paradigm"]
        h2 = build(H2Config, {**as_dict(h2), "paradigm": chosen, **dict(PARADIGMS[chosen].h2_settings)},
                   f"{where}: node hk_h2")
    if "control_dt" in given["hk_h2"] and not math.isclose(params["hk_h2"].control_dt,
                                                           configs["hk_sim"].control_dt):
        raise ConfigError(f"{where}: hk_h2 'control_dt' ({params['hk_h2'].control_dt}) must equal the simulator's "
                          f"physics_dt * substeps ({configs['hk_sim'].control_dt})")
    cfg = ExperimentConfig(seed, configs["hk_sim"], task, configs["hk_h1"], configs["hk_pre"], h2,
                           params["hk_h2"].q_table_in, params["hk_h1"].controller,
                           {n: values for n, values in node_params.items() if values},
                           {n: params[n] for n, role in swapped.items() if isinstance(role, type)})
    if "learn_flag" in given["hk_h1"] and params["hk_h1"].learn_flag != bool(cfg.prepost.learning_hold):
        raise ConfigError(f"{where}: hk_h1 'learn_flag' must say whether the framework has a learning hold "
                          f"(hk_pre's learning_hold: {cfg.prepost.learning_hold}); leave it out, the run sets it")
    given_motors = {params[n].motors for n in SECTIONS if "motors" in given[n]}
    if given_motors - {cfg.motors}:
        raise ConfigError(f"{where}: 'motors' {sorted(map(list, given_motors))} differs from the body's "
                          f"{list(cfg.motors)}; leave it out, the run sets it")
    try:
        cfg.check()
    except ConfigError as err:
        raise ConfigError(f"{where}: {err}") from None
    return cfg
