"""The packages import one way only: hk_common under hk_sim, hk_h1, hk_prepost and hk_h2, hk_view and hk_robot over
hk_sim, hk_mujoco over none (a robot that knows nothing of the project, whose model the simulator's MuJoCo engine
builds too), and hk_bringup over them all; and the paper's trajectories keep their sha256 (a change of any number
shows here)."""
import ast
import hashlib
from pathlib import Path

import numpy as np
import pytest

from hk_bringup.batch import Run
from hk_bringup.params import load_experiment
from hk_bringup.results import trace_columns

ROOT = Path(__file__).resolve().parents[1]
ALLOWED = {"hk_common": set(), "hk_sim": {"hk_common", "hk_mujoco"}, "hk_h1": {"hk_common"},
           "hk_prepost": {"hk_common"}, "hk_h2": {"hk_common"}, "hk_view": {"hk_common", "hk_sim"},
           "hk_robot": {"hk_common", "hk_sim"}, "hk_mujoco": set(),
           "hk_bringup": {"hk_common", "hk_sim", "hk_h1", "hk_prepost", "hk_h2", "hk_view", "hk_robot"}}


def imported_packages(package: str) -> dict[str, set[str]]:
    """Each project package that ``package``'s modules import, with the modules that import it."""
    found: dict[str, set[str]] = {}
    for path in (ROOT / "src" / package / package).glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module] if isinstance(node, ast.ImportFrom) and node.module and node.level == 0 else []
            for name in names:
                top = name.split(".")[0]
                if top.startswith("hk_") and top != package:
                    found.setdefault(top, set()).add(path.name)
    return found


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_imports_run_one_way(package):
    imported = imported_packages(package)
    wrong = {p: sorted(files) for p, files in imported.items() if p not in ALLOWED[package]}
    assert not wrong, f"{package} must not import {wrong}"
    manifest = (ROOT / "src" / package / "package.xml").read_text()
    undeclared = [p for p in imported if f"<exec_depend>{p}</exec_depend>" not in manifest]
    assert not undeclared, f"{package}/package.xml does not declare {undeclared}"


# sha256 of the full trajectories (19600 x 23 doubles) of config/paper.yaml, seeds 1-3. They held from the
# redesign (commit 9131809) until the contact model kept one point per wheel (Bullet's contact breaking threshold
# 1 mm, CHANGELOG.md), which changes the last bits of every step from the first; set anew then, deliberately.
BEFORE = {1: "311bbd4084046727de0cbf81d05eb7996953ef055c6403fffad4c3e2fe9333fd",
          2: "d2592cc088839bdd0fee6322d64f10d528e99fbcd34eb8e7c6881f7e206ab297",
          3: "ac62caeec32168e77b3c86f1f464c0d9d659f67c26febbea9a93f0b7c620d5ab"}
COLUMNS_BEFORE = ("step", "time", "x", "y", "yaw", "vx", "vy", "yaw_rate",
                  *(f"{block}_{w}" for block in ("wheel", "cmd", "b") for w in ("fl", "fr", "rl", "rr")),
                  "active_goal", "contact", "defect")


@pytest.mark.timeout(900)      # (the first to ask for full_runs waits for all six: about 1.5 min on 2 idle cores)
@pytest.mark.parametrize("seed", sorted(BEFORE))
def test_the_paper_trajectories_keep_their_sha256(seed, full_runs):
    rows = full_runs["paper.yaml", seed].trace
    assert rows.shape == (19600, 23)
    # (The columns were reordered after that commit, with the per-motor blocks last: compare in the old order.)
    new = trace_columns(load_experiment(ROOT / "config" / "paper.yaml").motors)
    rows = np.ascontiguousarray(rows[:, [new.index(name) for name in COLUMNS_BEFORE]])
    assert hashlib.sha256(rows.tobytes()).hexdigest() == BEFORE[seed]


# sha256 of the hexapod's first 3000 steps (47 columns) of config/hexapod.yaml, seed 1: taken before the bodies
# moved into hk_sim/bodies/ (one module each, their own parameters), which kept every bit.
HEXAPOD_BEFORE = "d4754038bfcdc1fc456f598366942a92b7de027ffc06d64d1c14b3c235368049"


@pytest.mark.timeout(300)
def test_the_hexapod_trajectory_keeps_its_sha256():
    run = Run(load_experiment(ROOT / "config" / "hexapod.yaml", seed=1))
    rows = np.array([run.step() for _ in range(3000)], dtype=float)
    run.close()
    assert rows.shape == (3000, 47)
    assert hashlib.sha256(rows.tobytes()).hexdigest() == HEXAPOD_BEFORE
