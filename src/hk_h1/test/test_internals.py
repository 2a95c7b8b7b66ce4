"""Each controller says what it shows of itself (after LpzRobots' Inspectable): its internal_names name what
internals returns, h1_state's layout follows them, and what is shown is the controller's own (nothing faked)."""
import numpy as np
import pytest

from hk_common.config import build
from hk_common.topics import topic_table
from hk_h1.controllers import CONTROLLERS

MOTORS = {"cpg": tuple(f"m{i}" for i in range(12))}
CHANGES = {"dep": {"eps_m": 0.05}}           # DEP's model M stays the identity unless it learns (eps_m > 0)


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
def test_internals_are_named_and_change_as_the_controller_runs(name):
    cls = CONTROLLERS[name]
    motors = MOTORS.get(name, ("fl", "fr", "rl", "rr"))
    controller = cls(len(motors), len(motors), np.random.default_rng(0), build(cls.Config, CHANGES.get(name)))
    names = cls.internal_names(motors)
    assert len(names) == len(set(names)) and all(isinstance(n, str) and n for n in names)
    rng = np.random.default_rng(1)
    seen = []
    for _ in range(150):                   # (the homeokinetic controller and DEP learn once their buffers fill)
        controller.step(rng.uniform(-1, 1, len(motors)))
        values = controller.internals()
        assert len(values) == len(names) and all(np.isfinite(values))
        seen.append(values)
    seen = np.array(seen)
    assert np.ptp(seen, axis=0).min() > 0, f"{name}: {np.array(names)[np.ptp(seen, axis=0) == 0]} never change"
    assert topic_table(motors, names)["h1_state"] == ("step", *names)


def test_the_default_h1_state_layout_is_the_homeokinetic_controllers():
    motors = ("fl", "fr", "rl", "rr")
    assert topic_table(motors)["h1_state"] == ("step", *CONTROLLERS["homeokinetic"].internal_names(motors))
