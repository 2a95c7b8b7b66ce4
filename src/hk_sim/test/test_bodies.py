"""The bodies keep the Body protocol; a body is one module with its own parameters, and only a world that is
built loads pybullet; the Nimm2 (the third body) drives and steers like a wheeled robot should."""
import math
import pickle
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from hk_common.config import ConfigError, build
from hk_sim.bodies import BODIES, Body, Part, _checked, body_class
from hk_sim.config import SimConfig, sim_config_class
from hk_sim.world import Simulator


@pytest.mark.parametrize("robot", sorted(BODIES))
def test_every_body_keeps_the_protocol(robot):
    cls = body_class(robot)
    with Simulator(SimConfig(robot=robot, noise_strength=0.0)) as sim:
        sim.reset(0)
        assert isinstance(sim.body, Body)
        assert len(sim.body.read()) == len(cls.MOTORS) == len(sim.body.sense(sim.body.read()))
    assert all(isinstance(part, Part) for part in cls.parts()) and cls.TOP > 0 and cls.LENGTH > 0


def test_a_class_that_breaks_the_protocol_is_refused():
    class Half:
        MOTORS = ("a", "b")

        def actuate(self, commands):
            pass
    with pytest.raises(TypeError, match="lacks Params, RIDE_HEIGHT"):
        _checked("half", Half)
    with pytest.raises(TypeError, match="distinct names"):
        _checked("twice", type("Twice", (body_class("nimm2"),), {"MOTORS": ("l", "l")}))


def test_each_body_has_its_own_parameters_in_the_simulators_section():
    hexapod, nimm4 = sim_config_class("hexapod"), sim_config_class("nimm4")
    assert issubclass(hexapod, SimConfig) and hasattr(hexapod(), "servo_torque")
    assert not hasattr(nimm4(), "servo_torque") and nimm4().wheel_speed == 15.0
    assert type(SimConfig(robot="hexapod", servo_torque=12.0)) is hexapod
    with pytest.raises(ConfigError, match="unknown key.*'servo_torque'"):
        build(SimConfig, {"robot": "nimm4", "servo_torque": 12.0})
    with pytest.raises(ConfigError, match="'robot' = 'spider' is not one of"):
        build(SimConfig, {"robot": "spider"})
    cfg = SimConfig(robot="nimm2", wheel_speed=10.0)
    assert pickle.loads(pickle.dumps(cfg)) == cfg            # dask sends configurations to its workers


def test_loading_a_parameters_file_and_starting_the_viewer_import_no_pybullet():
    code = textwrap.dedent("""
        import sys
        from hk_bringup.params import load_experiment
        for name in ("paper", "hexapod", "nimm2", "obstacles"):
            cfg = load_experiment(f"config/{name}.yaml")
        import rclpy
        from hk_view.node import ViewerNode
        from hk_view.scene import robot_parts
        rclpy.init()
        node = ViewerNode(cli_args=["--ros-args", "-p", "motors:=['l', 'r']", "-p", "robot:=nimm2"])
        assert len(robot_parts("nimm2")["cylinders"]) == 2
        node.destroy_node()
        rclpy.shutdown()
        print("pybullet" in sys.modules)
        """)
    from pathlib import Path
    root = Path(__file__).resolve().parents[3]
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "False"


def drive(sim, cmd, steps):
    obs = sim.reset(0)
    for _ in range(steps):
        obs = sim.step(cmd)
    return obs


def test_the_nimm2_rolls_straight_and_turns_on_the_spot():
    with Simulator(SimConfig(robot="nimm2", noise_strength=0.0)) as sim:
        ahead = drive(sim, [0.5, 0.5], 50)              # 5 s
        assert ahead.pose[0] > 3.0 and abs(ahead.pose[1]) < 0.3 and abs(ahead.pose[2]) < 0.1
        assert ahead.wheel == pytest.approx([0.5, 0.5], abs=0.05)
        back = drive(sim, [-0.5, -0.5], 50)
        assert back.pose[0] < -3.0
        left = drive(sim, [-0.5, 0.5], 20)               # the right wheel forward: it turns left, in place
        assert left.velocity[2] > 1.0 and math.hypot(*left.pose[:2]) < 0.3
        defect = drive(sim, [0.5, 0.5], 1)
    with Simulator(SimConfig(robot="nimm2", noise_strength=0.0, defect_time=0.0)) as sim:
        spun = drive(sim, [0.5, 0.5], 20)                # the right wheel inverted: the same command spins it
        assert spun.defect and spun.velocity[2] < -1.0 and np.sign(spun.wheel[1]) == 1.0
    assert not defect.defect


def test_the_docs_list_every_registered_body():
    from pathlib import Path
    text = (Path(__file__).resolve().parents[3] / "docs" / "bodies.md").read_text()
    table = text[text.index("| name |"):].split("\n\n")[0].splitlines()[2:]
    listed = {row.split("|")[1].strip().strip("`"): row.split("|")[2] for row in table}
    assert set(listed) == set(BODIES), "docs/bodies.md's table differs from hk_sim.bodies.BODIES"
    for name, module in listed.items():
        assert f"bodies/{BODIES[name].rsplit('.', 1)[-1]}.py" in module, name
