"""One run seed, independent streams per component: the batch runner and every node derive theirs the same way."""
from __future__ import annotations

import numpy as np

# Stream ids are part of the reproducibility contract: changing one changes every result.
STREAMS = {"sim": 0, "h1": 1, "h2": 2}


def derive_seed(seed: int, component: str) -> int:
    """A 32-bit seed for ``component`` (a key of STREAMS) from the run's seed."""
    return int(np.random.SeedSequence([seed, STREAMS[component]]).generate_state(1)[0])


def derive_rng(seed: int, component: str) -> np.random.Generator:
    return np.random.default_rng(derive_seed(seed, component))
