"""The ros2msg definition of a ROS 2 message type with everything it uses, as rosbag2's MCAP files and Foxglove's
ros2msg schemas carry it: the type's interface file, then each type it depends on after a separator line
``MSG: package/Type``. Read from the interface files the message packages install (``share/<package>/msg/``,
under this Python's prefix, as the PyPI wheels put them, or under AMENT_PREFIX_PATH in a ROS install). Imports
no rclpy."""
from __future__ import annotations

import os
import re
import sys
from functools import cache
from pathlib import Path

PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32",
              "int64", "uint64", "string", "wstring"}
SEPARATOR = "=" * 80


def _prefixes() -> list[Path]:
    return [Path(sys.prefix)] + [Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]


def _interface_file(package: str, name: str) -> str:
    for prefix in _prefixes():
        path = prefix / "share" / package / "msg" / f"{name}.msg"
        if path.is_file():
            return path.read_text()
    raise LookupError(f"no interface file for {package}/msg/{name} under {', '.join(map(str, _prefixes()))}")


def _used_types(package: str, text: str) -> list[str]:
    """The message types (package/Type) the fields of an interface file use, in order."""
    used = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line or "=" in line:
            continue                                     # blank, comment, or a constant (of a primitive type)
        base = re.sub(r"(\[.*\]|<=\d+)$", "", line.split()[0])
        if base in PRIMITIVES:
            continue
        used.append(base if "/" in base else f"{package}/{base}")
    return used


@cache
def definition(type_name: str) -> str:
    """The full definition of ``type_name`` (``package/msg/Type``); LookupError if an interface file is missing."""
    package, _, name = type_name.partition("/msg/")
    text = _interface_file(package, name)
    parts, seen = [text], {f"{package}/{name}"}

    def add(pkg: str, body: str) -> None:
        for used in _used_types(pkg, body):
            if used not in seen:
                seen.add(used)
                dep_pkg, dep_name = used.split("/")
                dep = _interface_file(dep_pkg, dep_name)
                parts.append(f"{SEPARATOR}\nMSG: {used}\n{dep}")
                add(dep_pkg, dep)
    add(package, text)
    return "\n".join(part.rstrip("\n") for part in parts) + "\n"


def message_class(type_name: str):
    """The Python class of a ROS message type 'package/msg/Name' (imports the package's generated module)."""
    import importlib
    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)
