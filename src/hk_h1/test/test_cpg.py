"""The CPG: the SO(2) oscillator's period and amplitude from alpha and phi, the tripod mapping, and errors."""
import math

import numpy as np
import pytest

from hk_common.config import ConfigError, build
from hk_h1.cpg import Cpg, CpgConfig

SWING = dict(fl=0, fr=1, ml=2, mr=3, hl=4, hr=5)
LIFT = {leg: i + 6 for leg, i in SWING.items()}


def outputs(steps=600, seed=0, **changes):
    cpg = Cpg(12, 12, np.random.default_rng(seed), build(CpgConfig, changes))
    return np.array([cpg.step(np.zeros(12)) for _ in range(steps)])


def rising_zero_crossings(v):
    return np.flatnonzero((v[:-1] < 0) & (v[1:] >= 0))


@pytest.mark.parametrize("alpha, phi", [(1.01, 0.1 * math.pi), (1.01, 0.2 * math.pi), (1.05, 0.25 * math.pi)])
def test_period_and_amplitude_follow_from_alpha_and_phi(alpha, phi):
    y = outputs(3000, alpha=alpha, phi=phi, gain=1.0)[2000:]          # settled on its limit cycle
    o1 = y[:, SWING["fl"]]                                              # tripod A's swing: +o_1
    period = np.diff(rising_zero_crossings(o1)).mean()
    assert period == pytest.approx(2 * math.pi / phi, rel=0.02)
    # tanh's cubic term, averaged over the circle, balances the gain alpha at this radius
    assert np.abs(y[:, :2]).max() == pytest.approx(2 * math.sqrt((alpha - 1) / alpha ** 3), rel=0.03)


def test_the_tripods_move_in_antiphase_and_each_leg_lifts_while_it_swings_forward():
    y = outputs()[200:]
    tripod_a, tripod_b = ("fl", "mr", "hl"), ("fr", "ml", "hr")
    for legs, sign in ((tripod_a, 1.0), (tripod_b, -1.0)):
        for leg in legs:
            assert np.array_equal(y[:, SWING[leg]], sign * y[:, SWING["fl"]])
            assert np.array_equal(y[:, LIFT[leg]], sign * y[:, LIFT["fl"]])
    # The lift leads the swing by a quarter period: the foot is up (lift > 0) while the swing rises.
    for leg in tripod_a + tripod_b:
        rising = np.diff(y[:, SWING[leg]]) > 0
        lifted = y[:-1, LIFT[leg]] > 0
        assert np.mean(rising == lifted) > 0.9
    assert abs(y[:, SWING["fl"]]).max() == pytest.approx(4.0 * 2 * math.sqrt(0.01 / 1.01 ** 3), rel=0.03)


def test_the_seed_sets_the_phase_and_only_the_phase():
    a, b, c = (outputs(2000, seed=s)[1000:, :2] for s in (0, 0, 1))
    assert np.array_equal(a, b) and not np.allclose(a, c)
    assert np.abs(a).max() == pytest.approx(np.abs(c).max(), rel=0.01)      # the same cycle


def test_it_ignores_its_sensors_but_checks_them():
    a, b = (Cpg(12, 12, np.random.default_rng(0)) for _ in range(2))
    rng = np.random.default_rng(5)
    for _ in range(50):
        assert np.array_equal(a.step(rng.uniform(-1, 1, 12)), b.step(np.zeros(12)))
    with pytest.raises(ValueError, match="expected 12 sensor values"):
        a.step(np.zeros(4))
    assert a.step_no_learning(np.zeros(12)).shape == (12,)
    assert a.state()["o"].shape == (2,) and set(a.state()) == {"o", "W", "t"}      # nothing it does not have
    assert a.internals() == list(a.state()["o"]) and Cpg.internal_names(("m",) * 12) == ("o_0", "o_1")


def test_a_mapping_that_does_not_fit_the_motors_is_refused_by_name():
    with pytest.raises(ConfigError, match="'alpha'"):
        build(CpgConfig, {"alpha": 1.0})                # at 1 and below it does not oscillate
    with pytest.raises(ConfigError, match="'neuron' and 'sign' must have one entry per motor \\(4\\)"):
        Cpg(4, 4, np.random.default_rng(0))
    with pytest.raises(ConfigError, match="'sign' entries must be \\+1 or -1"):
        build(CpgConfig, {"neuron": [0, 1], "sign": [1.0, 0.5]})
    with pytest.raises(ConfigError, match="'initial'"):
        build(CpgConfig, {"initial": [0.0, 0.0]})
    two = Cpg(2, 2, np.random.default_rng(0), build(CpgConfig, {"neuron": [0, 1], "sign": [1.0, -1.0]}))
    assert two.step(np.zeros(2)).shape == (2,)
