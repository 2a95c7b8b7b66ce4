"""The processes of a graph run: a ROS domain of its own, launching the nodes with their logs, noticing one that
ends, stopping them all, and cleaning up after a hard kill. Imports no rclpy."""
from __future__ import annotations

import fcntl
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from hk_common.config import ConfigError

STOP_GRACE_S = 4.0


class GraphError(RuntimeError):
    """The graph could not start, or a node died during the run."""


LOCK_DIR = Path(tempfile.gettempdir())
LOCK_PREFIX = "hk_ros_domain_"


class DomainLock:
    """Holds a ROS domain id for this run so that two supervisors on one machine never share one; the lock file
    names the run directory, so that tools can find the running graphs (running_graphs)."""

    def __init__(self, domain_id: int | None, run_dir: Path | None = None):
        self.file = None
        candidates = [domain_id] if domain_id is not None else range(100, 200)
        for d in candidates:
            if not 0 <= d <= 232:
                raise ConfigError(f"ROS_DOMAIN_ID must be in 0..232, got {d}")
            f = open(LOCK_DIR / f"{LOCK_PREFIX}{d}.lock", "a+")      # not "w": that would empty a held one
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                f.close()
                if domain_id is not None:
                    raise GraphError(f"ROS_DOMAIN_ID {d} is in use by another supervisor") from None
                continue
            f.truncate(0)
            f.write(str(Path(run_dir).resolve()) if run_dir else "")
            f.flush()
            self.file, self.domain_id = f, d
            return
        raise GraphError("no free ROS domain id in 100..199")

    def release(self) -> None:
        if self.file:
            self.file.close()
            self.file = None


def running_graphs() -> list[tuple[int, str]]:
    """(domain id, run directory) of every graph whose supervisor runs on this machine now."""
    found = []
    for path in sorted(LOCK_DIR.glob(f"{LOCK_PREFIX}*.lock")):
        try:
            domain = int(path.stem.removeprefix(LOCK_PREFIX))
            with open(path) as f:
                try:
                    fcntl.flock(f, fcntl.LOCK_SH | fcntl.LOCK_NB)    # free: no supervisor holds it
                except OSError:
                    found.append((domain, f.read().strip()))
        except (OSError, ValueError):
            continue
    return sorted(found)


class NodeProcesses:
    """The node processes of one run, each logging to ``logs/<name>.log``, with ``python_path`` before the
    inherited PYTHONPATH."""

    def __init__(self, log_dir: Path, python_path: Path):
        self.log_dir, self.python_path = log_dir, python_path
        self.procs: dict[str, subprocess.Popen] = {}
        self.killed_hard = False

    def launch(self, name: str, cmd: list[str]) -> None:
        log = open(self.log_dir / f"{name}.log", "w")
        env = os.environ.copy()
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(self.python_path), env.get("PYTHONPATH")]))
        try:
            self.procs[name] = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                                start_new_session=True, env=env, preexec_fn=_die_with_parent)
        except OSError as err:          # an executable that is missing or not executable
            raise GraphError(f"cannot start node '{name}' ({' '.join(cmd[:1])}): {err.strerror}") from None
        finally:
            log.close()

    @property
    def pids(self) -> dict[str, int]:
        return {name: proc.pid for name, proc in self.procs.items()}

    def check(self) -> None:
        """GraphError naming the first process that has ended, with the likely cause and its log's last lines."""
        for name, proc in self.procs.items():
            code = proc.poll()
            if code is not None:
                tail = self.log_tail(name)
                raise GraphError(f"node '{name}' {exit_cause(code, tail)}; its last log lines:\n{tail}")

    def log_tail(self, name: str, lines: int = 12) -> str:
        try:
            text = (self.log_dir / f"{name}.log").read_text(errors="replace").splitlines()
        except OSError:
            return "  (no log)"
        return "\n".join("  " + line for line in text[-lines:]) or "  (empty log)"

    def stop(self) -> None:
        """SIGINT to every node (they save and exit), SIGKILL what is left after the grace time."""
        for proc in self.procs.values():
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGINT)
        deadline = time.monotonic() + STOP_GRACE_S
        for proc in self.procs.values():
            try:
                proc.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                self.killed_hard = True
        if self.killed_hard or any(p.returncode and p.returncode < 0 for p in self.procs.values()):
            clean_shared_memory()

    def rss_mb(self) -> float:
        """Resident memory of the node processes in MB."""
        import psutil
        total = 0.0
        for proc in self.procs.values():
            try:
                total += psutil.Process(proc.pid).memory_info().rss
            except psutil.Error:
                pass
        return total / 2 ** 20


def exit_cause(code: int, log_tail: str) -> str:
    """Why a node process ended before the run did, as far as its exit code and log tell."""
    if "No module named" in log_tail or "cannot import node module" in log_tail:
        return (f"could not start (exit code {code}): its module cannot be imported; modules are looked up on the "
                f"Python path and in the folder of the graph description")
    if code == 0:
        return ("exited before the run ended (exit code 0): a node must spin until it is shut down; a module whose "
                "main() returns at once, or that has neither main() nor NODE, ends like this")
    if code < 0:
        return f"died (killed by signal {-code})"
    return f"died (exit code {code})"


def _die_with_parent() -> None:
    """In the child before exec: SIGTERM it when the supervisor dies, even by SIGKILL (Linux), so no orphaned
    node lingers in a domain that the next run may reuse."""
    import ctypes
    PR_SET_PDEATHSIG = 1
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


def clean_shared_memory() -> None:
    """Fast DDS leaves shared-memory files behind a killed process; its own tool removes the stale ones."""
    tool = Path(sys.executable).with_name("fastdds")
    if tool.exists():
        subprocess.run([str(tool), "shm", "clean"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       timeout=30, check=False)
