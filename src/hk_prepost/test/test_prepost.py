"""The pre-/post-processing framework: equations (1) and (2), the l > k sharing, the b timing, invariance."""
import numpy as np
import pytest

from hk_h1.homeokinetic import Homeokinetic
from hk_prepost.framework import FactorError, Framework, PrePost, postprocess, preprocess


def test_equations_on_hand_computed_numbers():
    b = np.array([0.5, 1.0, 2.0, 4.0])
    assert preprocess([1.0, 1.0, 1.0, 1.0], b, np.arange(4)).tolist() == [2.0, 1.0, 0.5, 0.25]
    assert postprocess([0.2, -0.4, 0.5, 0.25], b).tolist() == [0.1, -0.4, 1.0, 1.0]


def test_more_sensors_than_motors_share_their_motors_b():
    pp = PrePost(2, sensor_map=[0, 1, 0, 1, 1], b=[0.5, 2.0])
    assert pp.sensors == 5
    assert pp.pre([1.0, 1.0, 3.0, 4.0, -2.0]).tolist() == [2.0, 0.5, 6.0, 2.0, -1.0]
    assert pp.post([0.4, 0.4]).tolist() == [0.2, 0.8]


def test_b_requested_during_a_step_scales_that_steps_output_not_its_input():
    pp = PrePost(2)
    pp.request([0.5, 0.25])                    # H2 decides during step t ...
    assert pp.pre([1.0, 1.0]).tolist() == [1.0, 1.0]     # ... the sensors of step t still see the old b
    assert pp.post([1.0, 1.0]).tolist() == [0.5, 0.25]   # ... the motors of step t get the new one
    assert pp.pre([1.0, 1.0]).tolist() == [2.0, 4.0]     # step t+1 divides by it
    assert pp.post([1.0, 1.0]).tolist() == [0.5, 0.25]


@pytest.mark.parametrize("bad", [[1.0, 0.0], [1.0, -0.5], [1.0, np.inf], [np.nan, 1.0], [1.0], [1, 1, 1]])
def test_bad_b_is_refused_and_the_last_valid_b_stays(bad):
    pp = PrePost(2, b=[0.5, 0.5])
    pp.request([2.0, 2.0])
    with pytest.raises(FactorError):
        pp.request(bad)
    assert pp.b.tolist() == [0.5, 0.5]
    assert pp.post([1.0, 1.0]).tolist() == [2.0, 2.0]    # the earlier valid request is still honoured
    with pytest.raises(FactorError):
        PrePost(2, b=bad)


def test_bad_sensor_map_is_refused():
    for bad in ([0], [0, 2], [0, -1], [0.5, 1.0]):
        with pytest.raises(FactorError, match="sensor map"):
            PrePost(2, sensor_map=bad)


def test_ideal_actuator_controller_sees_its_own_output_for_any_b():
    """Paper, section 3: with x^R = y^R the controller sees x^C = y^C, whatever b does."""
    rng = np.random.default_rng(4)
    fw = Framework(Homeokinetic(4, 4, np.random.default_rng(0)), PrePost(4))
    x_robot = rng.uniform(-0.5, 0.5, 4)
    previous_y_c = None
    for _ in range(300):
        fw.prepost.request(rng.uniform(0.2, 3.0, 4))
        y_robot = fw.step(x_robot)
        if previous_y_c is not None:
            assert np.allclose(fw.x_c, previous_y_c, rtol=1e-12, atol=1e-15)
        previous_y_c = fw.y_c.copy()
        x_robot = y_robot                      # the ideal actuator executes the command exactly


def test_framework_wraps_any_controller_of_the_interface():
    class Mirror:
        sensors = motors = 2

        def step(self, x):
            return -x

    fw = Framework(Mirror(), PrePost(2, b=[2.0, 4.0]))
    assert fw.step([1.0, 2.0]).tolist() == [-1.0, -2.0]  # (-x / b) * b
    with pytest.raises(FactorError, match="controller is"):
        Framework(Mirror(), PrePost(3))
