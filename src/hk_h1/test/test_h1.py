"""The homeokinetic controller: gradient, one hand-computed update, parameters, and errors."""
import numpy as np
import pytest

from hk_common.config import ConfigError, build
from hk_h1.homeokinetic import Homeokinetic, HomeokineticConfig, time_loop_error, time_loop_gradient


def controller(n=1, seed=0, **changes):
    return Homeokinetic(n, n, np.random.default_rng(seed), build(HomeokineticConfig, changes))


@pytest.mark.parametrize("seed", range(5))
def test_exact_gradient_matches_central_differences(seed):
    rng = np.random.default_rng(seed)
    n = 3
    A = np.eye(n) + 0.3 * rng.normal(size=(n, n))
    C = np.eye(n) * 1.1 + 0.3 * rng.normal(size=(n, n))
    h = 0.2 * rng.normal(size=n)
    x_t, x_d, y_d = rng.uniform(-1, 1, (3, n))
    E, _, grad_c, grad_h = time_loop_gradient(A, C, h, x_t, x_d, y_d)
    assert E == pytest.approx(time_loop_error(A, C, h, x_t, x_d, y_d))
    step = 1e-6
    for i in range(n):
        dh = np.zeros(n)
        dh[i] = step
        num = (time_loop_error(A, C, h + dh, x_t, x_d, y_d) - time_loop_error(A, C, h - dh, x_t, x_d, y_d)) / (2 * step)
        assert grad_h[i] == pytest.approx(num, rel=1e-5, abs=1e-8)
        for j in range(n):
            dC = np.zeros((n, n))
            dC[i, j] = step
            num = (time_loop_error(A, C + dC, h, x_t, x_d, y_d)
                   - time_loop_error(A, C - dC, h, x_t, x_d, y_d)) / (2 * step)
            assert grad_c[i, j] == pytest.approx(num, rel=1e-5, abs=1e-8)


def one_update(**changes):
    """A=0.5, C=0.8, x_{t-1}=0.3, x_t=0.25, eps 0.1: the 1-D example worked out by hand."""
    ctl = controller(buffersize=1, **changes)
    ctl.A[:] = 0.5
    ctl.C[:] = 0.8
    y1 = ctl.step([0.3])                       # t = 1: acts only
    y2 = ctl.step([0.25])                      # t = 2: acts with the old C, then learns
    return ctl, y1, y2


def test_one_update_against_hand_computed_1d_example():
    # y_d = tanh(0.24) = 0.2354957; xi = 0.25 - 0.5 y_d = 0.1322521; L = A g' C = 0.3778...
    # E = (xi / L)^2 = 0.1225302; dC = 2 eps E (1/C - 2 tanh(z) x_d) = 0.0271699; dA = eps xi y_d = 0.0031145
    ctl, y1, y2 = one_update()
    assert y1[0] == pytest.approx(0.23549574953849794)
    assert y2[0] == pytest.approx(np.tanh(0.8 * 0.25))
    assert ctl.E == pytest.approx(0.122530164553253)
    assert ctl.xi[0] == pytest.approx(0.13225212523075103)
    assert ctl.C[0, 0] == pytest.approx(0.8 + 0.027169901185207995)
    assert ctl.A[0, 0] == pytest.approx(0.5 + 0.003114481335927501)
    assert ctl.h[0] == 0.0                     # bias rule "no"


def test_finite_difference_rule_is_close_to_the_exact_one():
    exact, _, _ = one_update()
    fd, _, _ = one_update(gradient="finite_difference")
    assert fd.C[0, 0] != exact.C[0, 0]         # forward differences with delta 0.01 are not exact ...
    assert fd.C[0, 0] - 0.8 == pytest.approx(exact.C[0, 0] - 0.8, rel=0.05)   # ... but close


def test_update_is_clipped():
    ctl = controller(buffersize=1)
    c0, a0 = ctl.C[0, 0], ctl.A[0, 0]
    ctl.step([0.5])
    ctl.step([0.4])                            # C, A < 0.01: E and the raw update of C are huge
    assert ctl.C[0, 0] - c0 == pytest.approx(0.1)
    assert 0 < ctl.A[0, 0] - a0 < 0.1          # the small model update passes unclipped


def test_channels_stay_diagonal_and_coupled_does_not():
    rng = np.random.default_rng(1)
    x = rng.uniform(-1, 1, (50, 4))
    for coupled in (False, True):
        ctl = controller(4, coupled=coupled, buffersize=2)
        for row in x:
            ctl.step(row)
        off = ctl.C - np.diag(np.diag(ctl.C))
        assert np.any(off != 0) == coupled
        assert np.any(ctl.A - np.diag(np.diag(ctl.A)) != 0) == coupled


def test_init_and_learning_delay_follow_the_reference():
    ctl = controller(4, seed=3)
    assert np.all((np.diag(ctl.C) >= 0) & (np.diag(ctl.C) < 0.01))
    c0 = ctl.C.copy()
    rng = np.random.default_rng(0)
    for _ in range(100):
        ctl.step(rng.uniform(-0.1, 0.1, 4))
    assert np.array_equal(ctl.C, c0)           # no learning while t <= buffersize
    ctl.step(rng.uniform(-0.1, 0.1, 4))
    assert not np.array_equal(ctl.C, c0)


def test_same_seed_same_controller():
    a, b = controller(4, seed=9), controller(4, seed=9)
    assert np.array_equal(a.C, b.C) and np.array_equal(a.A, b.A)
    assert not np.array_equal(a.C, controller(4, seed=10).C)


def test_step_no_learning_changes_nothing_learned():
    ctl = controller(1, buffersize=1)
    for x in (0.1, 0.2, 0.3):
        ctl.step_no_learning([x])
    assert ctl.E == 0.0 and ctl.C[0, 0] < 0.01


def test_bias_rules():
    def learn_h(rule, sign):
        ctl = controller(buffersize=1, bias_rule=rule, update_clip=10.0)   # no clipping here
        ctl.A[:], ctl.C[:] = 0.5, 0.8
        ctl.step([0.3 * sign])
        ctl.step([0.25 * sign])
        return ctl.h[0]
    assert learn_h("org", 1) != 0.0
    assert learn_h("nonsymmetric", 1) == pytest.approx(learn_h("org", 1))        # y > 0: the same rate
    assert learn_h("nonsymmetric", -1) == pytest.approx(10 * learn_h("org", -1))  # y < 0: ten times eps


def test_parameters_by_name_are_validated_and_kept_on_error():
    ctl = controller(4)
    ctl.set_params({"eps": 0.05})
    assert ctl.params()["eps"] == 0.05
    for bad in ({"eps": -1.0}, {"eps": "fast"}, {"epsilon": 0.1}, {"coupled": True}, {"bias_rule": "maybe"}):
        with pytest.raises(ConfigError):
            ctl.set_params(bad)
        assert ctl.params()["eps"] == 0.05 and ctl.params()["coupled"] is False


def test_bad_construction_and_input():
    with pytest.raises(ConfigError, match="as many sensors as motors"):
        Homeokinetic(4, 2, np.random.default_rng(0))
    with pytest.raises(ConfigError, match="positive integers"):
        Homeokinetic(0, 0, np.random.default_rng(0))
    with pytest.raises(TypeError, match="Generator"):
        Homeokinetic(2, 2, 42)
    with pytest.raises(ConfigError, match="eps"):
        build(HomeokineticConfig, {"eps": -0.1})
    ctl = controller(2)
    with pytest.raises(ValueError, match="2 sensor values"):
        ctl.step([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="finite"):
        ctl.step([np.nan, 0.0])


def test_diagonal_shortcut_equals_the_general_solution():
    rng = np.random.default_rng(7)
    A, C = np.diag(rng.uniform(0.5, 1.5, 4)), np.diag(rng.uniform(0.5, 1.5, 4))
    h, (x_t, x_d, y_d) = np.zeros(4), rng.uniform(-1, 1, (3, 4))
    general = time_loop_gradient(A, C, h, x_t, x_d, y_d, diagonal=False)
    fast = time_loop_gradient(A, C, h, x_t, x_d, y_d, diagonal=True)
    assert fast[0] == pytest.approx(general[0], rel=1e-12)
    assert np.allclose(fast[2], general[2], rtol=1e-12, atol=1e-15)


def test_finite_differences_stay_within_each_independent_channel():
    """A huge error on one wheel must not shift the other wheels' updates, not even by round-off (the authors run
    four separate controllers)."""
    def updates(x0):
        ctl = controller(4, seed=2, buffersize=1, gradient="finite_difference")
        ctl.A[:] = np.diag([0.5, 0.4, 0.6, 0.3])
        ctl.C[:] = np.diag([0.8, 0.7, 0.9, 0.6])
        ctl.step([0.3, 0.3, -0.2, 0.1])
        c = ctl.C.copy()
        ctl.step([x0, 0.25, -0.25, 0.15])
        return ctl.C - c
    calm, stuck = updates(0.25), updates(40.0)        # wheel 0 calm, or with a huge prediction error
    assert np.array_equal(np.diag(calm)[1:], np.diag(stuck)[1:])
    assert np.diag(calm)[0] != np.diag(stuck)[0]
