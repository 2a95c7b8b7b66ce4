"""The hexapod body: its motors and joint-angle sensors, the servos, the defect of one swing joint, errors."""
import numpy as np
import pytest

from hk_common.config import ConfigError, build
from hk_sim.bodies.hexapod import JOINT_INDICES, JOINT_NAMES
from hk_sim.bullet import p
from hk_sim.config import SimConfig
from hk_sim.world import CommandError, Simulator


def make(**changes):
    return Simulator(build(SimConfig, {"robot": "hexapod", "noise_strength": 0.0, **changes}))


def hold(sim, cmd, steps):
    obs = None
    for _ in range(steps):
        obs = sim.step(cmd)
    return obs


def joint_angles(sim):
    return np.array([st[0] for st in p.getJointStates(sim.robot, list(JOINT_INDICES), physicsClientId=sim.client)])


def test_twelve_servos_stand_and_sense_their_angles():
    with make() as sim:
        assert sim.motors == JOINT_NAMES and len(JOINT_NAMES) == 12
        with pytest.raises(RuntimeError, match="reset"):
            sim.step([0.0] * 12)
        sim.reset(0)
        obs = hold(sim, [0.0] * 12, 20)
        assert obs.wheel.shape == (12,) and np.abs(obs.wheel).max() < 0.05
        assert 0.25 < p.getBasePositionAndOrientation(sim.robot, physicsClientId=sim.client)[0][2] < 0.4  # standing
        cmd = np.array([0.6, -0.6, 0.3, -0.3, 0.0, 0.8] + [0.5] * 6)      # every foot up, the swings apart
        obs = hold(sim, cmd, 10)
        assert obs.wheel == pytest.approx(cmd, abs=0.05)                  # each servo reached its target
        ranges = np.array([sim.cfg.swing_range] * 6 + [sim.cfg.lift_range] * 6)
        assert joint_angles(sim) == pytest.approx(cmd * ranges, abs=0.05 * 0.5)


def test_the_defect_inverts_one_swing_joint_command_and_sensor():
    with make(defect_time=0.0) as sim:
        sim.reset(0)
        cmd = [0.0, 0.6] + [0.0] * 10                                     # motor 1: the front right swing
        obs = hold(sim, cmd, 10)
        assert obs.defect
        assert joint_angles(sim)[1] == pytest.approx(-0.6 * sim.cfg.swing_range, abs=0.02)   # moved the other way
        assert obs.wheel[1] == pytest.approx(0.6, abs=0.03)              # and sensed inverted: as commanded
        assert np.abs(joint_angles(sim)[[0, 2, 3, 4, 5]]).max() < 0.02   # no other joint moved


def test_the_same_seed_gives_the_same_walk():
    cmd = [[0.5 * np.sin(0.3 * k)] * 6 + [0.5 * np.cos(0.3 * k)] * 6 for k in range(40)]
    runs = []
    for _ in range(2):
        with make(noise_strength=0.05) as sim:
            sim.reset(7)
            runs.append(np.array([np.r_[o.wheel, o.pose] for o in map(sim.step, cmd)]))
    assert np.array_equal(*runs)


def test_bad_commands_and_names_are_refused_naming_the_key():
    with make() as sim:
        sim.reset(0)
        with pytest.raises(CommandError, match="expected 12 motor commands \\(swing_fl, swing_fr"):
            sim.step([0.0] * 4)
    with pytest.raises(ConfigError, match="'robot' = 'spider' is not one of nimm4, hexapod"):
        build(SimConfig, {"robot": "spider"})
    with pytest.raises(ConfigError, match="'defect_motor' = 12 is no motor of the hexapod"):
        build(SimConfig, {"robot": "hexapod", "defect_motor": 12})
    with pytest.raises(ConfigError, match="'defect_motor' = 4 is no motor of the nimm4"):
        build(SimConfig, {"defect_motor": 4})
