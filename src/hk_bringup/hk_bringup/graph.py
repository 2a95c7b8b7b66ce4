"""The graph description (config/graph.yaml): which nodes run, from which module, file or executable, with which
remaps and parameters, whether it belongs to the framework around H1; and the ROS arguments each node is started
with. Imports no rclpy."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import yaml

from hk_common.config import ConfigError, nearest
from hk_common.files import write_atomic
from hk_common.inputs import load_yaml_file
from hk_robot.config import BridgeParams

from .manifest import sha256
from .node_runner import is_file_target


@dataclass
class NodeSpec:
    name: str
    module: str | None = None
    executable: str | None = None
    remap: dict = field(default_factory=dict)
    params: dict = field(default_factory=dict)
    framework: bool = False      # part of the pre-/post-processing around H1: runs only where a paradigm uses it


def load_graph(path: Path) -> tuple[str, list[NodeSpec]]:
    """Read a graph description (see config/graph.yaml); ConfigError names the file and the entry."""
    doc = load_yaml_file(path, "graph description")
    top = ("namespace", "nodes")
    if not isinstance(doc, dict):
        raise ConfigError(f"{path}: expected a mapping with keys 'namespace' and 'nodes' (a list)")
    unknown = sorted(map(str, set(doc) - set(top)))
    if unknown:
        raise ConfigError(f"{path}: unknown key(s) {', '.join(map(repr, unknown))}{nearest(unknown, top)}; a graph "
                          f"description has: {', '.join(top)}")
    if not isinstance(doc.get("nodes"), list):
        raise ConfigError(f"{path}: 'nodes' must be a list of nodes")
    ns = doc.get("namespace", "/hk")
    if not isinstance(ns, str) or not ns.startswith("/"):
        raise ConfigError(f"{path}: 'namespace' must be an absolute name such as /hk")
    nodes, known = [], list(NodeSpec.__dataclass_fields__)
    for i, entry in enumerate(doc["nodes"], 1):
        if not isinstance(entry, dict) or "name" not in entry:
            raise ConfigError(f"{path}: node {i} (counting from 1) must be a mapping with a 'name'")
        unknown = sorted(map(str, set(entry) - set(known)))
        if unknown:
            raise ConfigError(f"{path}: node {entry['name']}: unknown key(s) {', '.join(map(repr, unknown))}"
                              f"{nearest(unknown, known)}; a node has: {', '.join(known)}")
        if (entry.get("module") is None) == (entry.get("executable") is None):
            raise ConfigError(f"{path}: node {entry['name']}: give exactly one of 'module' or 'executable'")
        for key in ("remap", "params"):
            if not isinstance(entry.get(key, {}), dict):
                raise ConfigError(f"{path}: node {entry['name']}: '{key}' must be a mapping")
        if not isinstance(entry.get("framework", False), bool):
            raise ConfigError(f"{path}: node {entry['name']}: 'framework' must be true or false")
        spec = NodeSpec(**entry)
        # A .py file or an executable is found relative to the graph description's folder.
        here = Path(path).resolve().parent
        if spec.module and is_file_target(spec.module):
            spec.module = str(here / spec.module)
        if spec.executable and "/" in spec.executable:
            spec.executable = str(here / spec.executable)
        nodes.append(spec)
    names = [n.name for n in nodes]
    if len(set(names)) != len(names):
        raise ConfigError(f"{path}: node names must be unique, got {names}")
    return ns, nodes


def _param_arg(key, value) -> str:
    return f"{key}:={yaml.safe_dump(value, default_flow_style=True).strip().removesuffix('...').strip()}"


def node_args(spec: NodeSpec, namespace: str, params: Path) -> list[str]:
    """The ROS arguments that start ``spec`` as a node of the graph."""
    args = ["--ros-args", "-r", f"__node:={spec.name}", "-r", f"__ns:={namespace}", "--params-file", str(params)]
    for src, dst in spec.remap.items():
        args += ["-r", f"{src}:={dst}"]
    for key, value in spec.params.items():
        args += ["-p", _param_arg(key, value)]
    return args


STOCK_PACKAGES = ("hk_sim", "hk_h1", "hk_prepost", "hk_h2", "hk_robot", "hk_mujoco")   # the project's own nodes
# The project's nodes that take another's place, with the parameters they read in that node's section: the robot
# bridge in the simulator's (hk_robot.config).
ROLES = {"hk_robot.node": ("hk_sim", BridgeParams)}


def source_file(spec: NodeSpec, graph_dir: Path) -> str | None:
    """The file that holds node ``spec``: its .py file, its module's source or its executable (None if none is
    found)."""
    import importlib.machinery
    import importlib.util
    import shutil
    if spec.executable:
        return shutil.which(spec.executable)
    if is_file_target(spec.module):
        return spec.module
    # Found part by part, so that nothing is imported: the top level beside the graph description or wherever
    # Python finds it (an editable install's finder included), each part below it in its parent's folders.
    top, *parts = spec.module.split(".")
    found = importlib.machinery.PathFinder.find_spec(top, [str(graph_dir)]) or importlib.util.find_spec(top)
    for part in parts:
        if found is None:
            return None
        found = importlib.machinery.PathFinder.find_spec(part, found.submodule_search_locations or [])
    return found.origin if found is not None else None


def check_sources(path: Path, specs: list[NodeSpec]) -> None:
    """ConfigError (before anything starts) naming the first node whose file, module or executable is not there."""
    graph_dir = Path(path).resolve().parent
    for spec in specs:
        found = source_file(spec, graph_dir)
        if not found or not Path(found).is_file():
            what = "executable" if spec.executable else "module"
            raise ConfigError(f"{path}: node {spec.name}: {what} {spec.module or spec.executable} not found"
                              + (" (nor on PATH)" if spec.executable and "/" not in spec.executable else ""))


def declared_parameters(spec: NodeSpec, graph_dir: Path) -> dict | None:
    """The parameters a user's Python node declares as a top-level literal ``PARAMETERS = {name: default, ...}``
    (read from its source, not run), or None if it declares none so (an executable never does)."""
    import ast
    path = None if spec.executable else source_file(spec, graph_dir)
    if not path or not path.endswith(".py"):
        return None
    try:
        tree = ast.parse(Path(path).read_text())
    except (OSError, SyntaxError, ValueError):
        return None                 # (the node fails on its own, with its log)
    for stmt in tree.body:
        if isinstance(stmt, ast.Assign) and [getattr(t, "id", None) for t in stmt.targets] == ["PARAMETERS"]:
            try:
                declared = ast.literal_eval(stmt.value)
            except ValueError:
                raise ConfigError(f"{path}: PARAMETERS must be a literal mapping of names to defaults") from None
            if not isinstance(declared, dict) or not all(isinstance(k, str) for k in declared):
                raise ConfigError(f"{path}: PARAMETERS must be a mapping of parameter names to defaults")
            return declared
    return None


def users_sections(path: Path) -> dict[str, dict | type | None]:
    """The sections of graph description ``path`` that another node than the project's reads: for a user's node
    the parameters it declares (or None), for a project node in another's place (ROLES) its parameters class."""
    _, specs = load_graph(path)
    out = {s.name: declared_parameters(s, Path(path).resolve().parent) for s in specs if not is_stock(s)}
    for s in specs:
        if s.module in ROLES:
            role, params = ROLES[s.module]
            if s.name != role:
                raise ConfigError(f"{path}: node {s.name}: {s.module} takes the place of node {role}: name it so")
            out[s.name] = params
    return out


def load_run_config(config: Path):
    """A run directory's parameters file, read as its graph (graph.yaml beside it, if there is one) reads it: a
    swapped node's or the robot bridge's keys are theirs."""
    from .params import load_experiment
    graph = Path(config).parent / "graph.yaml"
    return load_experiment(config, swapped=users_sections(graph) if graph.exists() else None)


def steers_a_robot(path: Path) -> bool:
    """Whether graph description ``path`` runs the robot bridge in the simulator's place."""
    return any(s.module in ROLES for s in load_graph(path)[1])


def is_stock(spec: NodeSpec) -> bool:
    """Whether ``spec`` is one of the project's own nodes."""
    return bool(spec.module and not is_file_target(spec.module) and spec.module.partition(".")[0] in STOCK_PACKAGES)


def provenance(spec: NodeSpec, graph_dir: Path) -> dict:
    """What runs as node ``spec``: its module or executable, the file that holds it and that file's sha256, and
    whether it is the project's own node (stock) or a user's (swapped)."""
    path = source_file(spec, graph_dir)
    digest = sha256(Path(path)) if path and Path(path).is_file() else None
    return {"name": spec.name, "module" if spec.module else "executable": spec.module or spec.executable,
            "file": path, "sha256": digest, "stock": is_stock(spec)}


KEPT_NODES = "nodes"      # a run directory's copies of the users' nodes: nodes/<node>/<file>


def keep_user_modules(specs: list[NodeSpec], graph_dir: Path, run_dir: Path) -> None:
    """Copy the file of every user's single-file Python node (a .py file, or a top-level module) into the run
    directory and run it from there, so that the run (and a rerun of it) runs what it recorded, whatever becomes
    of the original. (A module of a package and an executable stay where they are: their sha256 is recorded and
    checked by a rerun.)"""
    import shutil
    for spec in specs:
        if spec.executable or is_stock(spec) or (not is_file_target(spec.module) and "." in spec.module):
            continue
        path = source_file(spec, graph_dir)
        if not path or not Path(path).is_file() or Path(path).name == "__init__.py":
            continue
        kept = run_dir / KEPT_NODES / spec.name / Path(path).name
        kept.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(path, kept)
        spec.module = str(kept.resolve())


def dump_graph(path: Path, namespace: str, nodes: list[NodeSpec]) -> None:
    """The graph description as it ran, for --rerun: file targets inside the run directory relative to it (so the
    directory can move), others with their absolute paths."""
    here = Path(path).resolve().parent
    entries = []
    for n in nodes:
        target = n.module or n.executable
        if (n.executable and "/" in target) or (n.module and is_file_target(target)):
            target = str(Path(target).relative_to(here)) if Path(target).is_relative_to(here) else target
        entry = {"name": n.name, **({"module": target} if n.module else {"executable": target})}
        entry.update({k: v for k, v in (("remap", n.remap), ("params", n.params)) if v})
        if n.framework:
            entry["framework"] = True
        entries.append(entry)
    write_atomic(path, yaml.safe_dump({"namespace": namespace, "nodes": entries}, sort_keys=False))
