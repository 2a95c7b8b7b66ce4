"""A run directory's manifest (manifest.json): the sha256 and size of every file the run wrote, the project's
version and the versions of the libraries that decide its numbers, written last, so that whoever receives a run
directory can check that it is what ran. Imports no rclpy."""
from __future__ import annotations

import hashlib
import json
import platform
import subprocess
from importlib import metadata
from pathlib import Path

from hk_common.files import write_atomic

MANIFEST = "manifest.json"
FORMAT = 1
# Libraries whose version changes a trajectory's numbers (each under the first distribution name installed).
NUMERIC_LIBRARIES = {"numpy": ("numpy",), "pybullet": ("pybullet",), "mujoco": ("mujoco",),
                     "rclpy": ("ros-jazzy-rclpy", "rclpy")}
PROJECT_ROOT = Path(__file__).resolve().parents[3]      # (the repository, when installed from a checkout)


class ManifestError(ValueError):
    """A run directory whose files are not what its manifest says (or that has none); the message names the first
    file that differs."""


def sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def run_files(run_dir: Path, leave_out: tuple[str, ...]) -> list[str]:
    """Every regular file under ``run_dir`` (relative, sorted) but those named in ``leave_out``."""
    return sorted(str(p.relative_to(run_dir)) for p in run_dir.rglob("*")
                  if p.is_file() and not p.is_symlink() and str(p.relative_to(run_dir)) not in leave_out)


def project_version() -> dict:
    """The commit the project ran from and whether its tracked files had been changed, or, outside a checkout,
    its package's version."""
    try:
        def git(*args):
            return subprocess.run(["git", "-C", str(PROJECT_ROOT), *args], capture_output=True, text=True,
                                  timeout=10, check=True).stdout.strip()
        commit = git("rev-parse", "HEAD")
        modified = bool(git("status", "--porcelain", "--untracked-files=no"))
        return {"commit": commit, "modified": modified}
    except (OSError, subprocess.SubprocessError):
        return {"package_version": metadata.version("hk_bringup")}


def library_versions() -> dict:
    """The versions of NUMERIC_LIBRARIES, with Python's."""
    out = {"python": platform.python_version()}
    for name, distributions in NUMERIC_LIBRARIES.items():
        for dist in distributions:
            try:
                out[name] = metadata.version(dist)
                break
            except metadata.PackageNotFoundError:
                continue
    return out


def write_manifest(run_dir: Path, leave_out: tuple[str, ...] = ()) -> dict:
    """manifest.json for every file now in ``run_dir`` but ``leave_out`` (a lock, say); atomically."""
    run_dir = Path(run_dir)
    files = {name: {"sha256": sha256(run_dir / name), "bytes": (run_dir / name).stat().st_size}
             for name in run_files(run_dir, (MANIFEST, *leave_out))}
    doc = {"format": FORMAT, "project": project_version(), "libraries": library_versions(),
           "files": files}
    write_atomic(run_dir / MANIFEST, json.dumps(doc, indent=1))
    return doc


def read_manifest(run_dir: Path) -> dict:
    path = Path(run_dir) / MANIFEST
    if not path.is_file():
        raise ManifestError(f"{run_dir}: no {MANIFEST} (a run that did not finish, or from before manifests)")
    try:
        doc = json.loads(path.read_text())
        if doc.get("format") != FORMAT or not isinstance(doc.get("files"), dict):
            raise ValueError(f"format {doc.get('format')!r}")
    except (ValueError, AttributeError, UnicodeDecodeError) as err:
        raise ManifestError(f"{path}: not a manifest of this project ({err})") from None
    return doc


def check_manifest(run_dir: Path, leave_out: tuple[str, ...] = ()) -> tuple[dict, list[str]]:
    """The manifest of ``run_dir`` and the files added since (a CSV export, say: they change nothing that runs)
    if every file it lists is there as it was written; ManifestError naming the first that is not."""
    run_dir = Path(run_dir)
    doc = read_manifest(run_dir)
    listed = doc["files"]
    present = set(run_files(run_dir, (MANIFEST, *leave_out)))
    for name in sorted(listed):
        path = run_dir / name
        if name not in present:
            raise ManifestError(f"{path}: in the run's manifest but missing")
        entry = listed[name]
        if not isinstance(entry, dict) or path.stat().st_size != entry.get("bytes") or \
                sha256(path) != entry.get("sha256"):
            raise ManifestError(f"{path}: changed since the run wrote it (its sha256 is not the manifest's)")
    return doc, sorted(present - set(listed))
