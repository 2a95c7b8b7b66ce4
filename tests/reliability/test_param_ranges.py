"""Every numeric parameter's declared range is safe for the code it feeds: a short run at each end of every range
neither raises nor produces a non-finite value (a value the code cannot use must be outside the range)."""
import math

import pytest

from hk_bringup.batch import Run
from hk_bringup.params import load_experiment
from hk_common.config import ConfigError, specs

BASE = load_experiment(None)
CASES = []
for attr in ("task", "sim", "h1", "prepost", "h2"):             # the experiment's sections
    for spec in specs(type(getattr(BASE, attr))):
        if spec.kind in (int, float):
            for end in (spec.lo, spec.hi):
                if end is not None:
                    value = end + (1e-9 if spec.lo_open and end == spec.lo else 0)
                    CASES.append((attr, spec.name, spec.kind(value)))


@pytest.mark.timeout(300)
def test_a_short_run_survives_every_parameter_at_the_ends_of_its_range():
    unsafe = []
    for attr, name, value in CASES:
        try:
            cfg = BASE.with_changes(**{attr: {name: value}})
        except ConfigError:
            continue                    # (it does not fit the others' defaults: refused, which is safe)
        try:
            run = Run(cfg)
            rows = [run.step() for _ in range(3)]
            run.close()
        except ConfigError:
            continue
        except Exception as err:        # noqa: BLE001 - any other failure is what this test looks for
            unsafe.append(f"{attr}.{name} = {value}: {type(err).__name__}: {err}")
            continue
        if not all(math.isfinite(v) for row in rows for v in row):
            unsafe.append(f"{attr}.{name} = {value}: a non-finite value")
    assert len(CASES) > 40 and not unsafe, unsafe
