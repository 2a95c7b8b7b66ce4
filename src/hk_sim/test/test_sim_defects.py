"""The family of defects (hk_sim.defects): each acts where it happens on a robot, from defect_time on, and the
wrong ones are refused with a line naming the key."""
import dataclasses
import math

import numpy as np
import pytest

from hk_common.config import ConfigError, build
from hk_sim.bullet import p
from hk_sim.config import SimConfig
from hk_sim.defects import DEFECTS, fault
from hk_sim.world import Simulator

NIMM4 = ("fl", "fr", "rl", "rr")


def make(**changes):
    return Simulator(build(SimConfig, {"start_x": -12.0, "noise_strength": 0.0, **changes}))


def drive(sim, cmd, steps):
    obs = None
    for _ in range(steps):
        obs = sim.step(cmd)
    return obs


def true_rates(obs):
    return np.array(obs.joints[1]) / 15.0          # each wheel's rate before the defect and the noise


def test_every_defect_resolves_for_the_nimm4_and_the_paper_one_is_the_inversion():
    assert {name: fault(name, 1, 0.0, NIMM4).command_gain for name in DEFECTS} == {
        "invert": (1, -1, 1, 1), "invert_side": (1, -1, 1, -1), "stuck_wheel": (1, 0, 1, 1),
        "weak_motor": (1, 0.5, 1, 1), "encoder_scaled": (1,) * 4, "encoder_stuck": (1,) * 4,
        "floor_friction": (1,) * 4, "heavy_chassis": (1,) * 4, "sensor_noise": (1,) * 4}
    assert fault("invert", 1, 0.0, NIMM4).reading_gain == (1, -1, 1, 1)
    assert fault("invert_side", 0, 0.0, NIMM4).reading_gain == (-1, 1, -1, 1)       # the left side
    assert fault("weak_motor", 2, 0.25, NIMM4).torque_gain == (1, 1, 0.25, 1)
    assert fault("heavy_chassis", 1, 0.0, NIMM4).mass_gain == 3.0
    assert fault("sensor_noise", 1, 0.0, NIMM4).noise_gain == 5.0


@pytest.mark.parametrize("changes, says", [
    ({"defect": "invret"}, "'defect' = 'invret' is not one of invert, invert_side"),
    ({"defect": "weak_motor", "defect_strength": 1.5}, "'defect_strength' = 1.5 is out of range for defect "
                                                        "'weak_motor' (0 < strength < 1)"),
    ({"defect": "heavy_chassis", "defect_strength": 0.5}, "out of range for defect 'heavy_chassis'"),
    ({"defect": "invert", "defect_strength": 0.5}, "defect 'invert' has no strength"),
    ({"defect": "stuck_wheel", "defect_motor": 4}, "'defect_motor' = 4 is no motor of the nimm4"),
    ({"robot": "hexapod", "defect": "floor_friction"}, "changes the body's floor, which the hexapod does not model"),
    ({"robot": "hexapod", "defect": "stuck_wheel"}, "changes the body's brake"),
])
def test_a_wrong_defect_is_refused_with_a_line_naming_the_key(changes, says):
    with pytest.raises(ConfigError) as err:
        build(SimConfig, changes)
    assert says in str(err.value) and "\n" not in str(err.value)


def test_a_stuck_wheel_stays_at_rest_while_the_others_drive():
    with make(defect="stuck_wheel", defect_time=0.0) as sim:
        sim.reset(0)
        obs = drive(sim, [1.0] * 4, 30)
        assert abs(obs.wheel[1]) < 0.01 and np.all(obs.wheel[[0, 2, 3]] > 0.1)      # (dragging it along)
        assert abs(obs.pose[2]) > math.radians(10)                 # the braked wheel turns the robot


def test_a_weak_motor_drives_its_wheel_at_its_fraction():
    def alone(**changes):                       # the wheel driving alone against the other three, which hold
        with make(**changes) as sim:
            sim.reset(0)
            return drive(sim, [0.0, 1.0, 0.0, 0.0], 30).wheel[1], sim.body.contacts.max_torques
    (weak, torques), (healthy, _) = alone(defect="weak_motor", defect_time=0.0), alone()
    assert torques == [1.5, 0.75, 1.5, 1.5] and weak == pytest.approx(0.5 * healthy, rel=0.05)


@pytest.mark.parametrize("defect, gain", [("encoder_scaled", 0.5), ("encoder_stuck", 0.0)])
def test_a_faulty_encoder_misreads_its_wheel_and_leaves_the_motor_alone(defect, gain):
    with make(defect=defect, defect_time=0.0) as sim:
        sim.reset(0)
        obs = drive(sim, [0.6] * 4, 30)
        truth = true_rates(obs)
        assert obs.wheel[1] == pytest.approx(gain * truth[1]) and obs.wheel[0] == pytest.approx(truth[0])
        assert abs(obs.pose[2]) < math.radians(2)                  # the body still drives straight


def test_the_body_changes_from_the_defects_time_and_back_when_it_is_moved():
    with make(defect="heavy_chassis", defect_time=1.0) as sim:
        sim.reset(0)
        mass = lambda: p.getDynamicsInfo(sim.robot, -1, physicsClientId=sim.client)[0]     # noqa: E731
        drive(sim, [0.0] * 4, 10)
        assert mass() == 8.0
        sim.step([0.0] * 4)
        assert mass() == 24.0
        sim.cfg = dataclasses.replace(sim.cfg, defect_time=-1.0)          # as the node takes a changed defect_time
        sim.step([0.0] * 4)
        assert mass() == 8.0
    with make(defect="floor_friction", defect_time=0.0) as sim:
        sim.reset(0)
        sim.step([0.0] * 4)
        assert sim.body.contacts.floor_mu == pytest.approx(0.5 * sim.body.contacts.wheel.mu)


def test_stronger_sensor_noise_is_the_same_noise_times_its_strength():
    def readings(**changes):
        with Simulator(build(SimConfig, {"start_x": -12.0, "defect_time": 0.0, **changes})) as sim:
            sim.reset(3)
            obs = [sim.step([0.0] * 4) for _ in range(20)]
        return np.array([o.wheel - true_rates(o) for o in obs])
    healthy, noisy = readings(defect="encoder_scaled", defect_strength=0.999999), readings(defect="sensor_noise")
    assert np.allclose(noisy, 5.0 * healthy, atol=1e-6)
