"""Claiming a run directory: a run writes only into a directory that is empty or new, or that it was told to
replace, so that no file of an earlier run stays beside the new run's. Imports no rclpy."""
from __future__ import annotations

import os
import shutil
from pathlib import Path

from hk_common.config import ConfigError

# What marks a directory as a run's: --overwrite clears nothing else (a mistyped --run-dir ~ stays whole).
RUN_MARKS = ("summary.json", "config.yaml", "trajectory.csv", "graph.json", "bag", "logs")


def claim_run_dir(path: Path, overwrite: bool = False) -> None:
    """Make sure the run can write ``path``: missing (made later), empty, or, with ``overwrite``, an earlier run
    directory that is cleared here. ConfigError (exit 2: nothing started) otherwise."""
    path = Path(path)
    if path.is_symlink() or (path.exists() and not path.is_dir()):
        raise ConfigError(f"run directory {path}: not a directory")
    if not path.exists():
        parent = next((p for p in path.absolute().parents if p.exists()), None)
        if parent is None or not os.access(parent, os.W_OK | os.X_OK):
            raise ConfigError(f"run directory {path}: cannot be made here ({parent} is not writable)")
        return
    if not os.access(path, os.W_OK | os.X_OK):
        raise ConfigError(f"run directory {path}: not writable")
    entries = sorted(p.name for p in path.iterdir())
    if not entries:
        return
    if not overwrite:
        shown = ", ".join(entries[:4]) + (", ..." if len(entries) > 4 else "")
        raise ConfigError(f"run directory {path} holds another run ({shown}): choose a new one, or add "
                          f"--overwrite to replace it")
    if not any((path / mark).exists() for mark in RUN_MARKS):
        raise ConfigError(f"run directory {path} is not a run's (none of {', '.join(RUN_MARKS)}): --overwrite "
                          f"replaces only run directories")
    for entry in path.iterdir():
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()
