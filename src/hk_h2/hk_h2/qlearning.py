"""Tabular one-step Q-learning with a greedy policy and uniform exploration (docs/experiment.md, H2), and the
Q-table file.

File format (JSON, never pickle): ``{"format": "hk_h2.qtables", "version": 1, "states": [...], "actions": [...],
"tables": [{"goal": 0, "q": [[...]], "visits": [[...]]}, ...]}``. One table per goal; ``q`` is states x actions of
finite numbers, ``visits`` the same shape of non-negative integers. A file that breaks any of this is refused whole.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from hk_common.config import ConfigError
from hk_common.files import write_atomic
from hk_common.inputs import load_json_file

FORMAT = "hk_h2.qtables"
VERSION = 1
STATE_NAMES = ("goal_left", "goal_ahead", "goal_right")
ACTION_NAMES = ("turn_left", "straight", "turn_right")


class QTableError(ValueError):
    """A Q-table file is malformed, of the wrong shape or holds non-finite values."""


class QTable:
    """Q(s, a) with a visit count; starts at zero with ``prior`` on the diagonal (goal left -> turn left, ...)."""

    def __init__(self, states: int = 3, actions: int = 3, prior: float = 1.0):
        self.q = np.zeros((states, actions))
        self.q[np.arange(min(states, actions)), np.arange(min(states, actions))] = prior
        self.visits = np.zeros((states, actions), dtype=np.int64)

    def greedy(self, s: int) -> int:
        return int(np.argmax(self.q[s]))   # ties -> lowest index

    def select(self, s: int, exploration: float, rng: np.random.Generator) -> int:
        """Greedy action, replaced with probability ``exploration`` by a uniformly drawn one (maybe the same)."""
        a = self.greedy(s)
        if rng.random() < exploration:
            a = int(rng.integers(self.q.shape[1]))
        return a

    def update(self, s: int, a: int, r: float, s_next: int, rate: float, discount: float) -> None:
        self.q[s, a] += rate * (r + discount * self.q[s_next].max() - self.q[s, a])
        self.visits[s, a] += 1


def save_tables(path: str | Path, tables: list[QTable]) -> None:
    """Write atomically: a reader never sees half a file."""
    doc = {"format": FORMAT, "version": VERSION, "states": list(STATE_NAMES), "actions": list(ACTION_NAMES),
           "tables": [{"goal": i, "q": t.q.tolist(), "visits": t.visits.tolist()} for i, t in enumerate(tables)]}
    write_atomic(Path(path), json.dumps(doc, indent=1))


def load_tables(path: str | Path, goals: int, states: int = 3, actions: int = 3) -> list[QTable]:
    """Read and validate a Q-table file for ``goals`` goals; QTableError names what is wrong."""
    path = Path(path)
    try:
        doc = load_json_file(path, "Q-table file")
    except ConfigError as err:
        raise QTableError(str(err)) from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or doc.get("version") != VERSION:
        raise QTableError(f"{path}: not a {FORMAT} version {VERSION} file")
    entries = doc.get("tables")
    if not isinstance(entries, list) or len(entries) != goals:
        raise QTableError(f"{path}: expected {goals} tables, found "
                          f"{len(entries) if isinstance(entries, list) else 'none'}")
    tables = []
    for i, entry in enumerate(entries):
        if not isinstance(entry, dict) or entry.get("goal") != i:
            raise QTableError(f"{path}: table {i} is missing or out of order")
        q = _matrix(path, i, "q", entry.get("q"), states, actions, float)
        visits = _matrix(path, i, "visits", entry.get("visits"), states, actions, int)
        if np.any(visits < 0):
            raise QTableError(f"{path}: table {i}: visits must not be negative")
        table = QTable(states, actions)
        table.q, table.visits = q, visits
        tables.append(table)
    return tables


def _matrix(path, i, name, rows, states, actions, kind):
    ok_types = (int,) if kind is int else (int, float)
    if (not isinstance(rows, list) or len(rows) != states
            or any(not isinstance(r, list) or len(r) != actions for r in rows)):
        raise QTableError(f"{path}: table {i}: '{name}' must be {states} x {actions}")
    flat = [v for r in rows for v in r]
    if any(isinstance(v, bool) or not isinstance(v, ok_types) for v in flat):
        raise QTableError(f"{path}: table {i}: '{name}' must hold {'integers' if kind is int else 'numbers'}")
    if kind is float and not all(math.isfinite(v) for v in flat):
        raise QTableError(f"{path}: table {i}: '{name}' holds a non-finite value")
    return np.array(rows, dtype=np.int64 if kind is int else float)
