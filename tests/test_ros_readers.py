"""Readers nobody here wrote open what a run records: rosbags (the pure-Python rosbag2 reader) reads every topic
of every kind of run's bag, and the standard views (joint_states, odom, markers, robot_description) hold what the
simulator did, step by step."""
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from graph_helpers import ROOT, start_graph
from hk_bringup.params import load_experiment
from hk_bringup.results import columns, motor_columns, read_trace
from hk_common.topics import STANDARD_TOPICS
from hk_sim.urdf import robot_urdf
from hk_sim.world import Simulator

pytestmark = [pytest.mark.graph, pytest.mark.timeout(300)]
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)

RUNS = {   # kind of run -> run_graph.py arguments (None: the session's shared run in that mode)
    "processes": None,
    "composed": None,
    "realtime": ("--steps", "120", "--realtime", "--factor", "8"),
    "hexapod": ("--steps", "200", "--config", str(ROOT / "config" / "hexapod.yaml")),
}


def read_with_rosbags(bag: Path) -> dict[str, list]:
    """Every message of the bag, deserialized by rosbags, per topic in log-time order."""
    with Reader(bag) as reader:                          # rosbag2's own index: one serialization format, cdr
        assert {c.msgcount > 0 or c.topic == "/parameter_events" for c in reader.connections} == {True}
        assert {c.ext.serialization_format for c in reader.connections} == {"cdr"}
    messages: dict[str, list] = {}
    with AnyReader([bag], default_typestore=TYPESTORE) as reader:
        for connection, log_ns, raw in reader.messages():
            messages.setdefault(connection.topic, []).append(reader.deserialize(raw, connection.msgtype))
    return messages


def stamp(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


@pytest.mark.parametrize("kind", RUNS)
def test_rosbags_reads_every_topic_and_the_standard_views_hold_the_run(tmp_path, shared_graph_runs, kind):
    if RUNS[kind] is None:
        run_dir = shared_graph_runs[kind].dir         # (only read)
    else:
        run_dir = tmp_path
        proc = start_graph(run_dir, *RUNS[kind])
        assert proc.wait(timeout=240) == 0, proc.stderr.read()
    cfg = load_experiment(run_dir / "config.yaml")
    dt, motors = cfg.sim.control_dt, list(cfg.sim.motors)
    trace = read_trace(run_dir / "trajectory.csv")
    steps = columns(trace, "step")[:, 0].astype(int)
    messages = read_with_rosbags(run_dir / "bag")
    assert {f"/hk/{t}" for t in STANDARD_TOPICS} <= set(messages)

    # The contract's arrays: every step of the trajectory, the same doubles.
    by_step = {topic: {int(m.data[0]): m.data for m in msgs} for topic, msgs in messages.items()
               if msgs[0].__msgtype__ == "std_msgs/msg/Float64MultiArray"}
    pose = np.array([by_step["/hk/pose"][k][2:5] for k in steps])
    assert np.array_equal(pose, columns(trace, "x", "y", "yaw"))
    assert np.array_equal(np.array([by_step["/hk/motor_commands"][k][1:] for k in steps]),
                          motor_columns(trace, "cmd"))
    assert np.array_equal(np.array([by_step["/hk/wheel_velocities"][k][1:] for k in steps]),
                          motor_columns(trace, "wheel"))

    # odom: the pose, stamped with the step's simulated time, in the plane; the twist in base_link.
    odom = {round(stamp(m) / dt): m for m in messages["/hk/odom"]}
    assert set(steps) <= set(odom)
    for k, (x, y, yaw) in zip(steps, pose):
        o = odom[k]
        assert (o.header.frame_id, o.child_frame_id) == ("odom", "base_link")
        assert (o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z) == (x, y, 0.0)
        assert math.isclose(2 * math.atan2(o.pose.pose.orientation.z, o.pose.pose.orientation.w), yaw,
                            abs_tol=1e-12)
    vx, vy = columns(trace, "vx", "vy")[-1]
    last = odom[steps[-1]].twist.twist.linear
    assert math.isclose(last.x, math.cos(pose[-1, 2]) * vx + math.sin(pose[-1, 2]) * vy, abs_tol=1e-12)

    # joint_states: each motor's joint, the truth the simulator core gives for the recorded commands (a replay).
    joints = {round(stamp(m) / dt): m for m in messages["/hk/joint_states"]}
    assert set(steps) <= set(joints) and all(list(m.name) == motors for m in joints.values())
    if kind != "realtime":      # (real time holds a late command over: the commands recorded are not what ran)
        with Simulator(cfg.sim, cfg.task.goal_points) as sim:
            obs = sim.reset(_sim_seed(cfg))
            commands = motor_columns(trace, "cmd")
            for k in steps:
                assert np.array_equal(joints[k].velocity, obs.joints[1]), f"step {k}"
                assert np.array_equal(joints[k].position, obs.joints[0]), f"step {k}"
                obs = sim.step(commands[k])

    # markers: the arena's boxes and the goals, the active one as the trajectory has it, at the first step and at
    # each step where the active goal changes.
    markers = {round(stamp(m.markers[0]) / dt): m.markers for m in messages["/hk/markers"]}
    active = columns(trace, "active_goal")[:, 0].astype(int)
    assert sorted(markers) == [k for k in steps if k == steps[0] or active[k] != active[k - 1]]
    for k, drawn in markers.items():
        arena = [m for m in drawn if m.ns == "arena"]
        labels = {m.id: m.text for m in drawn if m.ns == "goal_labels"}
        assert len(arena) == len(cfg.sim.boxes) and len(labels) == len(cfg.task.goal_points)
        assert labels[active[k]].endswith("(active)") and sum(t.endswith("(active)") for t in labels.values()) == 1
        assert {round(stamp(m) / dt) for m in drawn} == {k} and {m.header.frame_id for m in drawn} == {"odom"}

    # robot_description: once, the URDF of the body the run simulated.
    (description,) = messages["/hk/robot_description"]
    assert description.data == robot_urdf(cfg.sim) == (run_dir / "robot.urdf").read_text()     # the file too
    assert {j.get("name") for j in ET.fromstring(description.data).iter("joint")} >= set(motors)


def _sim_seed(cfg) -> int:
    from hk_common.seeding import derive_seed
    return derive_seed(cfg.seed, "sim")


def test_a_bag_has_no_foreign_serialization_and_the_scene_is_a_file_of_its_own(shared_graph_runs):
    run_dir = shared_graph_runs["processes"].dir
    meta = yaml.safe_load((run_dir / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    formats = {t["topic_metadata"]["serialization_format"] for t in meta["topics_with_message_count"]}
    assert formats == {"cdr"}
    from mcap.reader import make_reader
    with open(run_dir / "scene.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    assert {c.topic for c in summary.channels.values()} == {"/hk/scene", "/hk/trace", "/hk/tf"}
    assert {c.message_encoding for c in summary.channels.values()} == {"protobuf"}
