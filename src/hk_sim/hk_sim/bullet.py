"""pybullet, imported on first use and without the build-time banner its C extension prints on import.

``bullet.p`` is the pybullet module. It is imported when it is first asked for (PEP 562's module __getattr__):
the bodies and the configuration can be imported, and a parameters file read or a viewer started, without
loading the physics engine; only building a world loads it. The banner goes to standard error through C's stdio:
while pybullet is imported, standard error points at /dev/null, and C's buffers are flushed before it is restored
(a failing import still raises, after that).
"""
from __future__ import annotations

import ctypes
import os
import sys


def _import_quietly():
    sys.stderr.flush()
    saved, null = os.dup(2), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 2)
        import pybullet
        ctypes.CDLL(None).fflush(None)
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(null)
    return pybullet


def __getattr__(name: str):
    if name != "p":
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    module = globals()["p"] = _import_quietly()       # from now on a plain attribute
    return module
