"""The simulator core with real physics: speed, steering, walls, the defect, determinism, errors."""
import math

import numpy as np
import pytest

from hk_common.config import ConfigError, build
from hk_sim.bullet import p
from hk_sim.config import SimConfig
from hk_sim.world import CommandError, Simulator


def make(**changes):
    return Simulator(build(SimConfig, {"noise_strength": 0.0, "obstacles_on": False, **changes}))


def drive(sim, cmd, steps):
    obs = None
    for _ in range(steps):
        obs = sim.step(cmd)
    return obs


def test_full_command_drives_straight_at_rim_speed():
    with make(start_x=-12.0) as sim:
        start = sim.reset(0)
        obs = drive(sim, [1, 1, 1, 1], 20)           # 2 s to accelerate
        speed = math.hypot(*obs.velocity[:2])
        assert speed == pytest.approx(2.5, rel=0.10)
        assert np.allclose(obs.wheel, 1.0, atol=0.05)
        obs = drive(sim, [1, 1, 1, 1], 40)           # 4 s more: 10 m
        assert obs.pose[0] - start.pose[0] > 10.0
        assert abs(obs.pose[1]) < 0.2 and abs(obs.pose[2]) < math.radians(2)


@pytest.mark.parametrize("cmd, sign", [([0.5, 1, 0.5, 1], +1), ([1, 0.5, 1, 0.5], -1),
                                       ([0.3, 0.6, 0.3, 0.6], +1), ([0.6, 0.3, 0.6, 0.3], -1)])
def test_slower_side_is_the_side_it_turns_to(cmd, sign):
    with make() as sim:
        sim.reset(0)
        obs = drive(sim, cmd, 20)
        assert sign * obs.velocity[2] > 0.3          # yaw rate in rad/s, + = left (counter-clockwise)
        assert math.hypot(*obs.velocity[:2]) > 0.5   # and it still moves on


def test_contacts_slip_like_ode_viscously_and_without_stiction():
    """A sideways push far below mu N moves the robot at v = k F (ODE's force-dependent slip, k exact), where
    Coulomb friction with stiction would hold it still."""
    with make() as sim:
        sim.reset(0)
        drive(sim, [0, 0, 0, 0], 10)
        y0 = p.getBasePositionAndOrientation(sim.robot, physicsClientId=sim.client)[0][1]
        push = 6.0                                   # N sideways; 4 mu N is about 280 N
        for _ in range(200):
            p.applyExternalForce(sim.robot, -1, (0, push, 0), (0, 0, 0), p.LINK_FRAME, physicsClientId=sim.client)
            sim.body.contacts.apply()
            p.stepSimulation(physicsClientId=sim.client)
        y1 = p.getBasePositionAndOrientation(sim.robot, physicsClientId=sim.client)[0][1]
        # Four wheel contacts share the push, each sliding at k F with k = 0.01 m/s per N: 0.015 m/s for 2 s.
        assert y1 - y0 == pytest.approx(push / 4 * 0.01 * 2.0, rel=0.15)


def steady(sim, cmd, steps=300, settle=150):
    """Mean yaw rate, planar speed and wheel rates over the last steps - settle control steps."""
    obs = [sim.step(cmd) for _ in range(steps)][settle:]
    yaw = float(np.mean([o.velocity[2] for o in obs]))
    speed = float(np.mean([math.hypot(*o.velocity[:2]) for o in obs]))
    return yaw, speed, np.mean([o.wheel for o in obs], axis=0)


def test_steady_turn_matches_the_authors_body_in_ode():
    """Reference (docs/physics.md): commands (0.3, 0.6, 0.3, 0.6) on the ODE rebuild of LpzRobots' Nimm4 settle at
    wheel rates 0.300 / 0.533, yaw rate 0.674 rad/s, turning radius 1.55 m."""
    with make() as sim:
        sim.reset(0)
        yaw, speed, wheel = steady(sim, [0.3, 0.6, 0.3, 0.6])
        assert yaw == pytest.approx(0.674, rel=0.03)
        assert speed / yaw == pytest.approx(1.55, rel=0.03)
        assert (wheel[0] + wheel[2]) / 2 == pytest.approx(0.300, abs=0.01)
        assert (wheel[1] + wheel[3]) / 2 == pytest.approx(0.533, abs=0.01)


def test_straight_line_at_full_command_holds_the_motor_rate():
    """The velocity motor holds 15 rad/s on flat ground (it needs far less than 1.5 N m there): 2.5 m/s."""
    with make(start_x=-14.0) as sim:
        sim.reset(0)
        drive(sim, [1, 1, 1, 1], 10)
        yaw, speed, wheel = steady(sim, [1, 1, 1, 1], steps=60, settle=0)
        assert speed == pytest.approx(2.5, rel=0.01)
        assert np.allclose(wheel, 1.0, atol=0.005) and abs(yaw) < 0.01


def test_a_robot_driving_into_a_wall_at_an_angle_yields_and_slides_along_it():
    with make(start_x=14.0, start_yaw=math.radians(40)) as sim:
        sim.reset(0)
        obs = drive(sim, [0.6, 0.6, 0.6, 0.6], 20)
        assert obs.contact
        obs = drive(sim, [0.6, 0.6, 0.6, 0.6], 55)
        assert obs.contact and obs.pose[0] < sim.cfg.arena_size / 2
        # It turns until its front wheel meets the wall beside its nose (about 16 degrees off the wall's normal),
        # then keeps sliding along the wall under the push instead of sticking.
        assert math.radians(40) - obs.pose[2] > math.radians(15)
        slide = obs.pose[1]
        obs = drive(sim, [0.6, 0.6, 0.6, 0.6], 50)
        assert obs.pose[1] - slide > 0.05


def test_wall_stops_the_robot_without_tunnelling_or_flipping():
    with make(start_x=10.0) as sim:
        sim.reset(0)
        obs = drive(sim, [1, 1, 1, 1], 60)
        inner = sim.cfg.arena_size / 2
        assert obs.contact
        assert obs.pose[0] < inner                   # still inside the inner wall face
        assert math.hypot(*obs.velocity[:2]) < 0.3
        _, orn = p.getBasePositionAndOrientation(sim.robot, physicsClientId=sim.client)
        roll, pitch, _ = p.getEulerFromQuaternion(orn)
        assert abs(roll) < 0.5 and abs(pitch) < 0.5


def test_obstacle_box_blocks_the_way():
    with make(obstacles_on=True) as sim:
        sim.reset(0)                                 # facing +x, the box at (10, 0) ahead
        obs = drive(sim, [1, 1, 1, 1], 60)
        assert obs.contact and obs.pose[0] < 10.0 - 1.5


def test_defect_inverts_motor_and_encoder_from_its_time_on():
    with make(start_x=-12.0, defect_time=3.0) as sim:
        sim.reset(0)
        before = drive(sim, [0.0] * 4, 30)           # stand still until the defect sets in
        assert not before.defect
        after = sim.step([0.6] * 4)
        assert after.defect
        true_rate = p.getJointState(sim.robot, 1, physicsClientId=sim.client)[1] / sim.cfg.wheel_speed
        assert after.wheel[1] == pytest.approx(-true_rate)   # the encoder is mounted the wrong way round too
        assert after.wheel[0] == pytest.approx(p.getJointState(sim.robot, 0, physicsClientId=sim.client)[1] / 15)
        after = drive(sim, [0.6] * 4, 40)
        assert abs(after.pose[2]) > math.radians(15)  # equal commands no longer drive straight
    with make(start_x=-12.0, defect_time=30.0) as sim:
        sim.reset(0)
        drive(sim, [0.0] * 4, 29)
        healthy = drive(sim, [0.6] * 4, 41)
        assert not healthy.defect and abs(healthy.pose[2]) < math.radians(2)


def test_same_seed_same_trajectory_and_other_seed_other_noise():
    def run(seed):
        with Simulator(SimConfig()) as sim:
            sim.reset(seed)
            rows = []
            for k in range(80):
                o = sim.step([math.sin(0.1 * k), 0.8, -0.3, 0.5])
                rows.append(np.concatenate([o.wheel, o.pose, o.velocity]))
            return np.array(rows)
    a, b, c = run(7), run(7), run(8)
    assert np.array_equal(a, b)
    assert not np.array_equal(a[:, :4], c[:, :4])


def test_noise_strength_zero_gives_exact_wheel_rates():
    with make() as sim:
        sim.reset(3)
        obs = drive(sim, [0, 0, 0, 0], 5)
        assert np.all(np.abs(obs.wheel) < 1e-4)     # only the settling of the contacts remains
        assert not np.any(sim.noise.value)


def test_noise_has_the_reference_spread():
    with Simulator(build(SimConfig, {"obstacles_on": False})) as sim:
        sim.reset(5)
        w = np.array([sim.step([0, 0, 0, 0]).wheel for _ in range(1500)])[200:]
        assert np.std(w) == pytest.approx(0.05 / math.sqrt(3 * 1.9), rel=0.25)


def test_commands_are_clipped_and_bad_ones_rejected():
    with make(start_x=-12.0) as sim:
        sim.reset(0)
        obs = drive(sim, [5, 5, 5, 5], 20)
        assert math.hypot(*obs.velocity[:2]) == pytest.approx(2.5, rel=0.1)
        with pytest.raises(CommandError, match="finite"):
            sim.step([0, float("nan"), 0, 0])
        with pytest.raises(CommandError, match="4 motor commands"):
            sim.step([0, 0, 0])


@pytest.mark.parametrize("changes, match", [
    ({"wheel_sped": 3.0}, "unknown key.*wheel_sped"),
    ({"physics_dt": -0.01}, "physics_dt"),
    ({"substeps": 2.5}, "substeps.*integer"),
    ({"start_x": 17.0}, "start_x.*outside the arena"),
    ({"obstacles_on": "yes"}, "obstacles_on"),
    ({"noise_strength": float("inf")}, "noise_strength.*finite"),
    ({"surface_slip": 0.0}, "surface_slip"),
])
def test_bad_config_names_the_key(changes, match):
    with pytest.raises(ConfigError, match=match):
        build(SimConfig, changes)
