"""The MuJoCo robot's faults: each acts on its wheel or on the whole robot, and is undone by HEALTHY."""
import numpy as np
import pytest

from hk_mujoco.faults import HEALTHY, gains
from hk_mujoco.model import WHEELS
from hk_mujoco.robot import MujocoRobot

JOINTS = list(WHEELS)


def test_the_inversions_take_the_wheel_or_its_side():
    assert gains("invert", 1, 0.0).command == {JOINTS[1]: -1.0}
    assert set(gains("invert_side", 1, 0.0).reading) == {j for j in JOINTS if "right" in j}
    assert gains("weak_motor", 2, 0.0).force == {JOINTS[2]: 0.5}


@pytest.mark.parametrize("name, motor, strength, says", [
    ("invret", 1, 0.0, "defect must be one of invert"), ("invert", 4, 0.0, "wheel index 0..3"),
    ("invert", 1, 0.5, "it has none"), ("heavy_chassis", 1, 0.5, "1 < s < 100")])
def test_a_fault_that_does_not_fit_is_refused(name, motor, strength, says):
    with pytest.raises(ValueError, match=says):
        gains(name, motor, strength)


def test_degrade_scales_the_physics_and_healthy_restores_it():
    robot = MujocoRobot()
    m, base = robot.model, robot.base
    mass, force = float(m.body_mass[base]), m.actuator_forcerange.copy()
    robot.degrade(gains("heavy_chassis", 0, 0.0))
    assert m.body_mass[base] == pytest.approx(3 * mass)
    robot.degrade(gains("stuck_wheel", 1, 0.0))
    assert m.body_mass[base] == pytest.approx(mass)
    assert m.actuator_forcerange[robot.actuator[JOINTS[1]]][1] == pytest.approx(20 * force[0][1])
    robot.degrade(gains("floor_friction", 0, 0.0))
    assert np.allclose(m.geom_friction[robot.gripping, 0], 0.5 * robot.healthy.friction)
    robot.degrade(HEALTHY)
    assert np.array_equal(m.actuator_forcerange, force) and np.array_equal(m.geom_friction[robot.gripping, 0],
                                                                           robot.healthy.friction)


def test_a_stuck_wheel_rests_while_the_others_drive():
    robot = MujocoRobot()
    fault = gains("stuck_wheel", 1, 0.0)
    robot.degrade(fault)
    robot.command({j: 15.0 * fault.command.get(j, 1.0) for j in JOINTS})
    robot.step(400)                                                  # 2 s
    _, rate, _ = robot.joint_states()
    assert abs(rate[1]) < 0.2 and min(rate[0], rate[2], rate[3]) > 3.0

