"""Runs one node of a graph description in a process of its own (what the supervisor starts for a `module:`).

    .venv/bin/python -m hk_bringup.node_runner TARGET --ros-args ...

TARGET is a dotted module name or the path of a .py file. The module's ``main()`` is called, with the ROS
arguments in sys.argv where ``rclpy.init()`` reads them; a module without main() but with ``NODE`` (a Node class
or factory) is spun the way the project's own nodes are.
"""
from __future__ import annotations

import importlib
import importlib.util
import sys
from pathlib import Path
from types import ModuleType


class TargetError(ImportError):
    """A graph entry's module or file cannot be loaded, or offers nothing to run."""


def is_file_target(target: str) -> bool:
    return target.endswith(".py") or "/" in target


def load_target(target: str) -> ModuleType:
    """The module a graph entry names: a .py file by its path, or a module from the Python path."""
    if is_file_target(target):
        path = Path(target)
        if not path.is_file():
            raise TargetError(f"node file {target} does not exist")
        spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[path.stem] = module
        spec.loader.exec_module(module)
        return module
    try:
        return importlib.import_module(target)
    except ModuleNotFoundError as err:
        raise TargetError(f"cannot import node module {target!r} ({err}); modules are looked up on the Python "
                          f"path and in the folder of the graph description") from None


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    target = argv[0]
    sys.argv = [target, *argv[1:]]
    try:
        module = load_target(target)
    except TargetError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if callable(getattr(module, "main", None)):
        return module.main() or 0
    if callable(getattr(module, "NODE", None)):
        from hk_common.spin import spin_node
        return spin_node(module.NODE)
    print(f"error: {target} has neither main() nor NODE: nothing to run", file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main())
