"""A composed graph: several nodes in one process on one executor (what ``run_graph.py --composed`` starts).

    python -m hk_bringup.container SPEC.json

SPEC.json lists ``[{"module": "hk_sim.node", "cli_args": ["--ros-args", ...]}, ...]``; each module (or .py file)
offers ``NODE``, a Node class or factory that is made with its own ``cli_args`` (names, namespace, parameters
file, remaps), as a component container would.
"""
from __future__ import annotations

import functools
import json
import sys

from hk_common.spin import spin_nodes

from .node_runner import TargetError, load_target


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    with open(argv[0]) as f:
        spec = json.load(f)
    factories = []
    for entry in spec:
        try:
            module = load_target(entry["module"])
        except TargetError as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
        if not callable(getattr(module, "NODE", None)):
            print(f"error: {entry['module']} has no NODE: a composed graph makes each node from its module's NODE "
                  f"(a Node class taking Node's keyword arguments); main() alone runs only as a process",
                  file=sys.stderr)
            return 2
        factories.append(functools.partial(module.NODE, cli_args=entry["cli_args"]))
    return spin_nodes(factories)


if __name__ == "__main__":
    raise SystemExit(main())
