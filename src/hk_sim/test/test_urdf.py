"""The URDF of robot_description describes the body the simulator builds: loaded into Bullet, its joints (named
after the motors) sit where the simulator's are, turn about the same axes, and its links weigh the same."""
import numpy as np
import pytest

from hk_sim.bodies import BODIES, body_class
from hk_sim.bullet import p
from hk_sim.config import SimConfig
from hk_sim.urdf import CHASSIS, robot_urdf


def joints_of(client, body) -> dict[str, dict]:
    """Bullet's view of each joint of a body loaded from a URDF: name -> its parent, child, type, frame, axis."""
    links = {-1: p.getBodyInfo(body, physicsClientId=client)[0].decode()}
    count = p.getNumJoints(body, physicsClientId=client)
    infos = [p.getJointInfo(body, j, physicsClientId=client) for j in range(count)]
    links.update({i[0]: i[12].decode() for i in infos})
    return {i[1].decode(): {"parent": links[i[16]], "child": i[12].decode(), "type": i[2], "pos": i[14],
                            "orn": i[15], "axis": i[13],
                            "mass": p.getDynamicsInfo(body, i[0], physicsClientId=client)[0]} for i in infos}


@pytest.mark.parametrize("robot", sorted(BODIES))
def test_the_urdf_has_the_simulated_bodys_joints_and_masses(tmp_path, robot):
    cfg = SimConfig(robot=robot)
    path = tmp_path / f"{robot}.urdf"
    path.write_text(robot_urdf(cfg))
    client = p.connect(p.DIRECT)
    try:
        built = body_class(robot)(client, cfg)
        loaded = p.loadURDF(str(path), physicsClientId=client)
        described = joints_of(client, loaded)
        motors = list(body_class(robot).MOTORS)
        assert set(described) == {"chassis_mount", *motors}
        assert described["chassis_mount"]["pos"] == pytest.approx((0.0, 0.0, body_class(robot).RIDE_HEIGHT))
        names = {-1: CHASSIS}
        for motor, j in zip(motors, built.joints):
            names[j] = described[motor]["child"]
        for motor, j in zip(motors, built.joints):
            info = p.getJointInfo(built.id, j, physicsClientId=client)
            urdf = described[motor]
            assert urdf["parent"] == names[info[16]], motor
            assert urdf["type"] == info[2] == p.JOINT_REVOLUTE, motor           # (continuous: revolute unlimited)
            assert np.allclose(urdf["pos"], info[14], atol=1e-9), motor
            assert np.allclose(np.abs(np.dot(urdf["orn"], info[15])), 1.0, atol=1e-9), motor   # same rotation
            assert np.allclose(urdf["axis"], info[13], atol=1e-9), motor
            assert urdf["mass"] == pytest.approx(p.getDynamicsInfo(built.id, j, physicsClientId=client)[0]), motor
        chassis_mass = p.getDynamicsInfo(loaded, 0, physicsClientId=client)[0]
        assert chassis_mass == pytest.approx(p.getDynamicsInfo(built.id, -1, physicsClientId=client)[0])
    finally:
        p.disconnect(client)


def test_the_limits_follow_the_configuration():
    text = robot_urdf(SimConfig(robot="hexapod", swing_range=0.7, servo_torque=12.0))
    assert 'lower="-0.7" upper="0.7" effort="12.0"' in text
    assert 'effort="2.5"' in robot_urdf(SimConfig(max_torque=2.5))
