"""The project's benchmarks, one module each, registered in the order bench.py runs them (a later one may read an
earlier one's figures: the controller's step is set beside the simulator's)."""
from . import (  # noqa: F401  (importing a module registers its benchmarks)
    cli,
    contact,
    engines,
    env,
    features,
    graph,
    hexapod,
    robot,
    simulator,
    sweep,
    video,
    viewer,
)
from .common import BENCHES, RESULTS

__all__ = ["BENCHES", "RESULTS"]
