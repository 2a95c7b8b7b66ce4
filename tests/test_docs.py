"""Docs that cannot drift: every list of the registries' names in the README, docs/, the scripts' help and the
packages' docstrings is marked with its registry and equals it; the README lists every topic and every file of a
run directory; scripts are called one way; the README's test count is the suite's; the docs describe what is."""
import importlib
import re
import subprocess
import sys
from pathlib import Path

import pytest

from graph_helpers import MODES

ROOT = Path(__file__).resolve().parents[1]
TEXTS = sorted([ROOT / "README.md", *ROOT.glob("docs/*.md"), *ROOT.glob("scripts/*.py"), *ROOT.glob("config/*.yaml"),
                *ROOT.glob("src/hk_*/hk_*/**/*.py")])
# A marked list: "(`package.module.REGISTRY`: a, b, c)", the names in the registry's order.
MARKED = re.compile(r"\(`(hk_\w+(?:\.\w+)+)`: ([^()]*)\)")
REGISTRIES = ("hk_common.paradigms.PARADIGMS", "hk_h1.controllers.CONTROLLERS", "hk_sim.bodies.BODIES",
              "hk_sim.defects.DEFECTS")


def registry(path: str):
    module, _, name = path.rpartition(".")
    return list(getattr(importlib.import_module(module), name))


def marked_lists():
    for path in TEXTS:
        for m in MARKED.finditer(path.read_text()):
            yield path.relative_to(ROOT), m[1], [n.strip().strip("`") for n in m[2].replace("\n", " ").split(",")]


def test_every_marked_list_is_its_registry():
    seen = set()
    for path, name, listed in marked_lists():
        assert listed == registry(name), f"{path}: the list of {name} says {listed}, the code {registry(name)}"
        seen.add(name)
    assert seen == set(REGISTRIES), f"no marked list of {set(REGISTRIES) - seen}"


def test_a_list_edited_by_hand_is_caught():
    text = "`paradigm` (`hk_common.paradigms.PARADIGMS`: p, m, h)"
    (name, listed), = [(m[1], [n.strip() for n in m[2].split(",")]) for m in MARKED.finditer(text)]
    assert listed != registry(name)


def test_the_run_graph_help_names_every_paradigm():
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_graph.py"), "--help"], capture_output=True,
                         text=True, timeout=60).stdout
    from hk_common.paradigms import PARADIGMS
    help_text = " ".join(out.split())
    for name, paradigm in PARADIGMS.items():
        assert f"{name}: {' '.join(paradigm.description.split())}" in help_text, name


def test_the_readme_lists_every_topic_with_its_layout():
    from hk_common.topics import STANDARD_TOPICS, TOPIC_NAMES, topic_table
    from hk_sim.bodies.nimm4 import Nimm4
    text = (ROOT / "README.md").read_text()
    rows = {m[1]: m[2] for m in re.finditer(r"^\| `(\w+)` \| ([^|]*) \|", text, re.M)}
    missing = [t for t in (*TOPIC_NAMES, *STANDARD_TOPICS) if t not in rows]
    assert not missing, f"the README's topic tables lack {missing}"
    layouts = topic_table(Nimm4.MOTORS, hold=True)
    for topic in TOPIC_NAMES:
        if topic != "h1_state":                    # (its layout is the controller's: the row says so)
            assert rows[topic].startswith(", ".join(layouts[topic])), (topic, rows[topic], layouts[topic])


def test_the_readmes_topic_table_says_who_publishes_and_reads_each_topic_as_the_step_declares_it():
    from hk_common import dataflow
    text = (ROOT / "README.md").read_text()
    rows = {m[1]: (m[2].strip(), m[3].strip()) for m in re.finditer(
        r"^\| `(\w+)` \|[^|]*\|[^|]*\| ([^|]*) \| ([^|]*) \|$", text, re.M)}
    for topic in dict.fromkeys(t for role in dataflow.STEP.values() for t, _ in role.publishes):
        publisher, readers = rows[topic]
        in_p, in_m = dataflow.publisher(topic, hold=True), dataflow.publisher(topic, "m")
        assert publisher == in_p + (f" (m: {in_m})" if in_m != in_p and in_m else ""), (topic, publisher)
        listed = readers.partition(" (")[0] if not readers.startswith("(") else ""
        assert sorted(r for r in listed.split(", ") if r) == sorted(dataflow.readers(topic, hold=True)), topic


def test_scripts_are_called_one_way():
    bare = re.compile(r"(?<!\.venv/bin/)(?<![\w/])python3? (scripts/|-m hk_)")
    found = [f"{p.relative_to(ROOT)}:{n}" for p in TEXTS for n, line in enumerate(p.read_text().splitlines(), 1)
             if bare.search(line)]
    assert not found, f"call scripts as .venv/bin/python (nothing needs activating): {found}"


def test_the_docs_describe_what_is_and_leave_history_to_the_changelog():
    narrated = re.compile(r"previous version|first version|earlier versions?|this session|how it came to|"
                          r"used to be|before this change", re.I)
    found = [f"{p.relative_to(ROOT)}:{n}: {line.strip()}" for p in [ROOT / "README.md", *ROOT.glob("docs/*.md")]
             for n, line in enumerate(p.read_text().splitlines(), 1) if narrated.search(line)]
    assert not found, found


@pytest.mark.parametrize("mode", MODES)
def test_the_readme_names_every_file_of_a_run_directory(shared_graph_runs, mode):
    text = (ROOT / "README.md").read_text()
    paragraph = text[text.index("A run directory (new or empty"):].split("\n\n")[0]
    named = {m.rstrip("/").replace("*", "") for m in re.findall(r"`([\w.*/]+)`", paragraph)}
    for entry in shared_graph_runs[mode].dir.iterdir():
        stem = entry.name if not entry.name.startswith("hk_run_") else "hk_run_.xml"
        assert stem in named, f"README's run directory paragraph does not name {entry.name}"


def test_the_readme_gives_the_suites_test_count(request):
    from suite import COLLECTED
    collected = request.config.stash[COLLECTED]           # this session's own collection, before any -m or -k
    on_disk = {*ROOT.glob("tests/**/test_*.py"), *ROOT.glob("src/*/test/test_*.py")}
    if {item.path for item in collected} != on_disk:
        pytest.skip("the README's count is checked when the session collects the whole suite (make test, "
                    "make test-fast)")
    claimed = int(re.search(r"runs the whole test suite \((\d+) tests", (ROOT / "README.md").read_text())[1])
    assert claimed == len(collected), f"the README says {claimed} tests, the suite has {len(collected)}"


def test_the_gymnasium_env_documents_itself_as_gymnasiums_envs_do():
    import numpy as np

    from hk_bringup.env import GoalEnv
    doc = GoalEnv.__doc__
    for section in ("## Description", "## Action Space", "## Observation Space", "## Rewards", "## Starting State",
                    "## Episode End", "## Info"):
        assert section in doc, section
    env = GoalEnv(window="defect")
    try:
        _, info = env.reset(seed=1)
        assert not info["defect"]                        # as the docstring says: after reset not yet ...
        _, _, _, _, after = env.step(np.array([1.0, 1.0]))
        assert after["defect"]                           # ... and from the first step
        info_doc = doc[doc.index("## Info"):]
        documented = set(re.findall(r"``(\w+)``", info_doc)) - {"normal", "defect", "other"} | {"defect"}
        assert documented == set(after), (documented, set(after))
        assert set(after["reached"]) == {"normal", "defect", "other"}
    finally:
        env.close()


def test_the_readmes_parameter_table_names_only_keys_that_exist():
    import dataclasses

    from hk_bringup.params import NODE_PARAMS, SECTIONS
    from hk_common.node_params import NodeParams
    from hk_common.task import TaskConfig
    from hk_h1.controllers import CONTROLLERS
    from hk_sim.config import all_sim_keys

    def fields(cls):
        return {f.name for f in dataclasses.fields(cls)}
    known = {name: fields(SECTIONS[name]) | fields(NODE_PARAMS[name]) for name in SECTIONS}
    known["hk_sim"] |= all_sim_keys()
    known["hk_h1"] |= {k for c in CONTROLLERS.values() for k in fields(c.Config)}
    known["/**"] = fields(NodeParams) | fields(TaskConfig)
    text = (ROOT / "README.md").read_text()
    table = text[text.index("| node (section) | configuration | main keys |"):].split("\n\n")[0].splitlines()[2:]
    checked = 0
    for row in table:
        cells = row.strip("| ").split(" | ")
        sections, keys = re.findall(r"`([\w/*]+)`", cells[0]), cells[-1]
        for item in re.split(r", |; ", keys):
            named = re.search(r"`(\w+)`", item)
            if named and not any(named[1] in known[s] for s in sections):
                pytest.fail(f"README's parameter table: {sections} has no key {named[1]!r} ({item!r})")
            checked += bool(named)
    assert checked > 30


def test_every_module_the_docs_name_exists():
    ref = re.compile(r"\b(hk_(?:common|sim|h1|h2|prepost|bringup|view)(?:\.[A-Za-z_]\w*)+)")

    def resolves(name: str) -> bool:
        parts = name.split(".")
        for i in range(len(parts), 0, -1):
            try:
                obj = importlib.import_module(".".join(parts[:i]))
            except ImportError:
                continue
            try:
                for attr in parts[i:]:
                    obj = getattr(obj, attr)
            except AttributeError:
                return False
            return True
        return False
    missing = sorted({f"{p.relative_to(ROOT)}: {m[1]}" for p in [ROOT / "README.md", *ROOT.glob("docs/*.md")]
                      for m in ref.finditer(p.read_text()) if not resolves(m[1])})
    assert not missing, missing
