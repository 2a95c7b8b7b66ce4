"""The processes of a graph run: a ROS domain of its own, launching the nodes with their logs, noticing one that
ends, stopping them all, and cleaning up after a hard kill. Imports no rclpy."""
from __future__ import annotations

import fcntl
import os
import signal
import stat
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from hk_common.config import ConfigError

STOP_GRACE_S = 4.0


class GraphError(RuntimeError):
    """The graph could not start, or a node died during the run."""


# Domain locks live in a directory of this user's alone (mode 0700): no other user can plant a link or a FIFO
# there. Its lock files are opened without following a link and without blocking, and one that is not a regular
# file of this user's is skipped, never read or written.
LOCK_DIR = Path(tempfile.gettempdir()) / f"hk_ros_domains-{os.getuid()}"
LOCK_PREFIX = "hk_ros_domain_"
DOMAINS = range(100, 200)       # the domains a run takes when none is given
MAX_DOMAIN_ID = 232             # the largest whose ports Fast DDS can compute
_OPEN_FLAGS = os.O_NOFOLLOW | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)


def lock_dir() -> Path:
    """LOCK_DIR, made if missing; GraphError if it is not a directory of this user's that only this user can use
    (a link, another user's directory, or one that others may write to)."""
    try:
        LOCK_DIR.mkdir(mode=0o700, exist_ok=True)
        info = os.lstat(LOCK_DIR)
    except OSError as err:
        raise GraphError(f"cannot use the domain lock directory {LOCK_DIR}: {err.strerror}") from None
    if not stat.S_ISDIR(info.st_mode) or info.st_uid != os.getuid() or info.st_mode & 0o077:
        raise GraphError(f"the domain lock directory {LOCK_DIR} must be a directory of this user's with mode 0700 "
                         f"(remove it to have it made anew)")
    return LOCK_DIR


def _open_lock(path: Path, flags: int):
    """The lock file at ``path`` as a binary file object, or None if it is no regular file of this user's (a link,
    a FIFO, a directory: skipped) or cannot be opened."""
    try:
        fd = os.open(path, flags | _OPEN_FLAGS, 0o600)
    except OSError:
        return None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode) or info.st_uid != os.getuid():
        os.close(fd)
        return None
    return os.fdopen(fd, "r+b" if flags & os.O_RDWR else "rb")


class DomainLock:
    """Holds a ROS domain id for this run so that two supervisors on one machine never share one; the lock file
    names the run directory, so that tools can find the running graphs (running_graphs)."""

    def __init__(self, domain_id: int | None, run_dir: Path | None = None):
        self.file = None
        if domain_id is not None and not 0 <= domain_id <= MAX_DOMAIN_ID:
            raise ConfigError(f"ROS_DOMAIN_ID must be in 0..{MAX_DOMAIN_ID}, got {domain_id}")
        where = lock_dir()
        for d in [domain_id] if domain_id is not None else DOMAINS:
            path = where / f"{LOCK_PREFIX}{d}.lock"
            f = _open_lock(path, os.O_RDWR | os.O_CREAT)     # no O_TRUNC: that would empty a held one
            if f is None:
                if domain_id is not None:
                    raise GraphError(f"ROS_DOMAIN_ID {d}: its lock {path} is not a regular file of this user's")
                continue
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                f.close()
                if domain_id is not None:
                    raise GraphError(f"ROS_DOMAIN_ID {d} is in use by another supervisor") from None
                continue
            f.truncate(0)
            f.write(str(Path(run_dir).resolve()).encode() if run_dir else b"")
            f.flush()
            self.file, self.domain_id = f, d
            return
        raise GraphError(f"no free ROS domain id in {DOMAINS.start}..{DOMAINS.stop - 1}")

    def release(self) -> None:
        if self.file:
            self.file.close()
            self.file = None


def running_graphs() -> list[tuple[int, str]]:
    """(domain id, run directory) of every graph whose supervisor runs on this machine now."""
    found = []
    if not LOCK_DIR.is_dir() or LOCK_DIR.is_symlink():
        return found
    for path in sorted(LOCK_DIR.glob(f"{LOCK_PREFIX}*.lock")):
        try:
            domain = int(path.stem.removeprefix(LOCK_PREFIX))
        except ValueError:
            continue
        f = _open_lock(path, os.O_RDONLY)
        if f is None:
            continue
        with f:
            try:
                fcntl.flock(f, fcntl.LOCK_SH | fcntl.LOCK_NB)    # free: no supervisor holds it
            except OSError:
                found.append((domain, f.read(4096).decode(errors="replace").strip()))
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
                                                start_new_session=True, env=env, preexec_fn=die_with_parent)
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

    def stop(self, first: str | None = None) -> None:
        """SIGINT to every node (they save and exit), SIGKILL what is left after the grace time; node ``first``
        (a robot's bridge, which stops the wheels) before the others, which a robot's own driver may be."""
        deadline = time.monotonic() + STOP_GRACE_S
        if first in self.procs and self.procs[first].poll() is None:
            os.killpg(self.procs[first].pid, signal.SIGINT)
            try:
                self.procs[first].wait(timeout=STOP_GRACE_S / 2)
            except subprocess.TimeoutExpired:
                pass
        for proc in self.procs.values():
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGINT)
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
        return summed(self.procs.values(), lambda p: p.memory_info().rss) / 2 ** 20

    def cpu_s(self) -> dict[str, float]:
        """The CPU time (user and system) each node process (or the container) has used so far, in s."""
        return {name: summed([proc], process_cpu_s) for name, proc in self.procs.items()}


def process_cpu_s(process) -> float:
    """A psutil.Process's CPU time so far (user and system), in s."""
    times = process.cpu_times()
    return times.user + times.system


def summed(procs, of) -> float:
    """The sum of ``of(psutil.Process)`` over the processes ``procs`` (Popen) that are still there."""
    import psutil
    total = 0.0
    for proc in procs:
        try:
            total += of(psutil.Process(proc.pid))
        except psutil.Error:
            pass
    return total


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


def die_with_parent() -> None:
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


def fastdds_shm_files() -> set[str]:
    """Fast DDS's files in /dev/shm: its transport's segments and ports, data-sharing's pools, their locks."""
    return {f for f in os.listdir("/dev/shm") if "fastrtps" in f or "fast_datasharing" in f}


def shm_files_in_use() -> set[str]:
    """The files in /dev/shm that a live process maps or holds open (a participant holds its lock files open)."""
    used = set()
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            used.update(line.split("/dev/shm/", 1)[1].strip().removesuffix(" (deleted)")
                        for line in (proc / "maps").read_text().splitlines() if "/dev/shm/" in line)
            for fd in (proc / "fd").iterdir():
                target = os.readlink(fd)
                if target.startswith("/dev/shm/"):
                    used.add(target[len("/dev/shm/"):])
        except OSError:                 # (a process that ended meanwhile, or one not ours to read)
            continue
    return used


def leftover_shm_files(before: set[str]) -> set[str]:
    """Fast DDS's files in /dev/shm new since ``before`` that no live process uses: what a participant that did
    not end cleanly leaves. Files of other graphs running meanwhile are in use, so they do not count, nor do a
    port's segment and mutex: Fast DDS keeps those for the next participant on the port, whoever opened it."""
    new = {f for f in fastdds_shm_files() - before if "fastrtps_port" not in f}
    return new - shm_files_in_use() if new else set()
