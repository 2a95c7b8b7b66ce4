"""H1 in the simulator: motion from nothing, reversal at walls, invariance of H1's loop to a constant b."""
import numpy as np
import pytest

from hk_h1.homeokinetic import Homeokinetic
from hk_prepost.framework import Framework, PrePost
from hk_sim.config import SimConfig
from hk_sim.world import Simulator

STEPS = 6000  # ten simulated minutes


def run(b: float, seed: int = 1, steps: int = STEPS):
    fw = Framework(Homeokinetic(4, 4, np.random.default_rng(seed)), PrePost(4, b=[b] * 4))
    with Simulator(SimConfig()) as sim:
        obs = sim.reset(seed)
        rows = []
        for _ in range(steps):
            y_robot = fw.step(obs.wheel)
            x_c, y_c = fw.x_c.copy(), fw.y_c.copy()
            obs = sim.step(y_robot)
            heading = np.array([np.cos(obs.pose[2]), np.sin(obs.pose[2])])
            rows.append((obs.wheel.copy(), x_c, y_c, float(heading @ obs.velocity[:2]), obs.contact))
    wheel, x_c, y_c, forward, contact = (np.array(c) for c in zip(*rows))
    return wheel, x_c, y_c, forward, contact, fw.controller


@pytest.fixture(scope="module")
def unit_b():
    return run(1.0)


@pytest.fixture(scope="module")
def half_b():
    return run(0.5)


def window_means(wheel, width=50):
    speed = np.abs(wheel).mean(axis=1)
    return np.convolve(speed, np.ones(width) / width, mode="valid")


def test_robot_starts_to_move_by_itself_within_a_minute(unit_b):
    wheel, _, _, _, _, ctl = unit_b
    assert np.abs(wheel[:90]).mean() < 0.1                 # C starts near 0: hardly any motion at first
    assert window_means(wheel[:600]).max() > 0.5           # within the first minute: over half the maximum rate
    assert np.all(np.diag(ctl.C) > 1.0)                    # the loop gain grew beyond 1: self-amplified motion


def test_robot_reverses_after_driving_into_an_obstacle(unit_b):
    _, _, _, forward, contact, _ = unit_b
    hits = np.flatnonzero(contact[1:] & ~contact[:-1]) + 1
    reversals = 0
    for k in hits:
        if k < 20 or k + 50 > len(forward):
            continue
        before = forward[k - 20:k - 5].mean()
        after = forward[k + 5:k + 50]
        if abs(before) > 0.3 and np.any(np.sign(after) == -np.sign(before)) and \
                np.max(-np.sign(before) * after) > 0.3:
            reversals += 1
    assert reversals >= 1, f"{len(hits)} collisions, none followed by a reversal"


def test_half_b_halves_the_speed_but_not_h1s_sensorimotor_loop(unit_b, half_b):
    speeds = [np.abs(r[0][600:]).mean() for r in (unit_b, half_b)]
    assert speeds[1] / speeds[0] == pytest.approx(0.5, abs=0.12)

    def loop_gain(result):
        _, x_c, y_c, _, _, _ = result
        x, y = x_c[601:].ravel(), y_c[600:-1].ravel()      # x^C_t against y^C_{t-1}
        return float(x @ y / (y @ y))
    gains = [loop_gain(r) for r in (unit_b, half_b)]
    assert gains[1] == pytest.approx(gains[0], rel=0.1)
    assert np.allclose(np.diag(half_b[5].C), np.diag(unit_b[5].C), rtol=0.15)
