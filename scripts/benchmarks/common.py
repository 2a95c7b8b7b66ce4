"""What the benchmarks share: the registry, timing, the command sequence, spreads, old sources from git."""
from __future__ import annotations

import os
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
BENCHES: dict = {}
RESULTS: dict = {}        # the figures so far (a benchmark may read an earlier one's)


def bench(fn):
    BENCHES[fn.__name__] = fn
    return fn


def timed(fn, repeats: int) -> float:
    """Median wall time in seconds of ``fn()`` over ``repeats`` calls."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def commands(steps: int) -> np.ndarray:
    k = np.arange(steps)[:, None]
    return np.tanh(np.sin(0.05 * k + np.arange(4))).tolist()


def sources_at(rev: str, into: Path) -> str:
    """The project's packages as they were at git revision ``rev``, unpacked under ``into``: the PYTHONPATH that
    puts them in place of the installed ones, or "" when git cannot give them."""
    import tarfile
    try:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "src"], capture_output=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return ""
    with tarfile.open(fileobj=__import__("io").BytesIO(archive.stdout)) as tar:
        tar.extractall(into, filter="data")
    return os.pathsep.join(str(p) for p in sorted((into / "src").glob("hk_*")))


def spread(values: list[float]) -> str:
    """median [min, max] of a figure's rounds."""
    return f"{statistics.median(values):,.3f} [{min(values):,.3f}, {max(values):,.3f}]"
