"""A composed graph: several nodes in one process on one executor (what ``run_graph.py --composed`` starts).

    python -m hk_h2.container SPEC.json

SPEC.json lists ``[{"module": "hk_sim.node", "cli_args": ["--ros-args", ...]}, ...]``; each module's ``NODE`` class
is made with its own ``cli_args`` (names, namespace, parameters file, remaps), as a component container would.
"""
from __future__ import annotations

import functools
import importlib
import json
import sys

from hk_common.ros import spin_nodes


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    with open(argv[0]) as f:
        spec = json.load(f)
    factories = [functools.partial(importlib.import_module(e["module"]).NODE, cli_args=e["cli_args"]) for e in spec]
    return spin_nodes(factories)


if __name__ == "__main__":
    raise SystemExit(main())
