"""The robot bridge against a robot of the test's own (plain rclpy, standard messages only), in one process: what it
publishes to the graph and sends to the robot, and the safety a real robot needs: the watchdog, the e-stop, stale
inputs, a clock that jumps back, bad input that never reaches H1, the stop at the end; a motor over several
wheels; the lifecycle of a managed node."""
import math
import os
import time

import pytest
import rclpy
from nav_msgs.msg import Odometry
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64MultiArray
from std_srvs.srv import Trigger

from hk_bringup.processes import DomainLock
from hk_robot.node import RELIABLE, RobotBridge

JOINTS = ["fl_joint", "fr_joint", "rl_joint", "rr_joint"]
ON_THE_WIRE = ["rr_joint", "fl_joint", "rl_joint", "fr_joint"]     # the robot's joint_states order, not the motors'
CONTROLLER = ["fl_joint", "rl_joint", "fr_joint", "rr_joint"]      # its command controller's order
WATCHDOG_S, STALE_S = 0.3, 0.6


class FakeRobot(Node):
    """Publishes joint states (wheel rates 1, 2, 3, 4 rad/s for fl, fr, rl, rr) and odometry at 50 Hz of wall time,
    and /clock when told to; keeps every command it gets with its arrival time."""

    def __init__(self, context):
        super().__init__("fake_robot", context=context)
        self.joints = self.create_publisher(JointState, "/joint_states", RELIABLE)
        self.odom = self.create_publisher(Odometry, "/odom", RELIABLE)
        self.clock = self.create_publisher(Clock, "/clock", RELIABLE)
        self.estop = self.create_publisher(Bool, "/emergency_stop", RELIABLE)
        self.commands: list[tuple[float, list[float]]] = []
        self.create_subscription(Float64MultiArray, "/wheel_velocity_controller/commands",
                                 lambda m: self.commands.append((time.monotonic(), list(m.data))), RELIABLE)
        self.rates = {"fl_joint": 1.0, "fr_joint": 2.0, "rl_joint": 3.0, "rr_joint": 4.0}
        self.sending, self.sim_time = True, None
        self.create_timer(0.02, self.send)

    def send(self):
        if self.sim_time is not None:
            self.sim_time += 0.02
            self.clock.publish(Clock(clock=rclpy.time.Time(seconds=self.sim_time).to_msg()))
        if not self.sending:
            return
        self.joints.publish(JointState(name=ON_THE_WIRE, velocity=[self.rates[j] for j in ON_THE_WIRE]))
        odom = Odometry(child_frame_id="base_link")
        odom.header.frame_id = "odom"
        odom.pose.pose.position.x, odom.pose.pose.orientation.w = 1.5, 1.0
        self.odom.publish(odom)


class Chain(Node):
    """The graph's side: answers each step's x^R with a motor command of 0.5 on every motor (or ``command``), while
    ``answer``."""

    def __init__(self, context):
        super().__init__("chain", context=context)
        self.x, self.answer, self.command = {}, True, None
        self.out = self.create_publisher(Float64MultiArray, "motor_commands", RELIABLE)
        self.create_subscription(Float64MultiArray, "wheel_velocities", self.on_x, RELIABLE)

    def on_x(self, msg):
        self.x[int(msg.data[0])] = list(msg.data[1:])
        if self.answer:
            command = self.command or [0.5] * (len(msg.data) - 1)
            self.out.publish(Float64MultiArray(data=[msg.data[0], *command]))


@pytest.fixture
def world(tmp_path):
    lock = DomainLock(None, tmp_path)
    os.environ["ROS_DOMAIN_ID"] = str(lock.domain_id)
    context = Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    made = []

    def bridge(**overrides):
        values = {"motors": ["fl", "fr", "rl", "rr"], "stepping": "realtime", "joints": JOINTS,
                  "command_joints": CONTROLLER, "watchdog_s": WATCHDOG_S, "stale_s": STALE_S,
                  "max_wheel_rate": 10.0, **overrides}
        node = RobotBridge(context=context, parameter_overrides=[Parameter(k, value=v) for k, v in values.items()])
        executor.add_node(node)
        made.append(node)
        return node

    robot, chain = FakeRobot(context), Chain(context)
    for node in (robot, chain):
        executor.add_node(node)
        made.append(node)

    def spin(seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)
    yield bridge, robot, chain, spin
    for node in made:
        if node.handle:                          # (a test may have destroyed its bridge)
            node.destroy_node()
    rclpy.try_shutdown(context=context)
    lock.release()


def start(bridge, spin, seconds=0.6):
    spin(0.3)                                   # matched, the robot's first messages in
    assert bridge.trigger_configure() == TransitionCallbackReturn.SUCCESS       # as the supervisor does it
    assert bridge.trigger_activate() == TransitionCallbackReturn.SUCCESS
    assert bridge.on_start(Trigger.Request(), Trigger.Response()).success
    spin(seconds)


def test_the_bridge_maps_joints_by_name_and_commands_in_the_controllers_order(world):
    bridge, robot, chain, spin = world
    node = bridge()
    start(node, spin, 1.0)
    assert len(chain.x) >= 5
    assert chain.x[2] == [0.1, 0.2, 0.3, 0.4]            # rad/s over max_wheel_rate, in the motors' order
    sent = [c for _, c in robot.commands if any(c)]
    # 0.5 x 10 rad/s on every wheel, reached within the acceleration limit, in the controller's order
    assert sent and sent[-1] == [5.0, 5.0, 5.0, 5.0]
    node.close()                                          # as at the end of a run: the node goes
    node.destroy_node()
    spin(0.2)
    assert robot.commands[-1][1] == [0.0, 0.0, 0.0, 0.0]     # the node stops: so do the wheels


def test_the_watchdog_stops_the_wheels_when_commands_stop(world):
    bridge, robot, chain, spin = world
    node = bridge()
    start(node, spin)
    chain.answer = False
    stopped = time.monotonic()
    spin(WATCHDOG_S + 0.4)
    zero = next(t for t, c in robot.commands if t > stopped and c == [0.0] * 4)
    assert zero - stopped <= WATCHDOG_S + node.config.control_dt + 0.15     # (a scheduling margin)
    assert "watchdog" in node.stopped_for
    chain.answer = True
    spin(0.5)
    assert robot.commands[-1][1] != [0.0] * 4                               # commands again: wheels again


def test_the_emergency_stop_holds_the_wheels_at_zero_while_it_is_true(world):
    bridge, robot, chain, spin = world
    node = bridge()
    start(node, spin)
    robot.estop.publish(Bool(data=True))
    pressed = time.monotonic()
    spin(0.6)
    after = [(t, c) for t, c in robot.commands if t > pressed]
    first = next(i for i, (_, c) in enumerate(after) if c == [0.0] * 4)    # (a command already on its way may
    assert after[first][0] - pressed < 0.2                                  # come first)
    assert len(after) - first >= 1 and all(c == [0.0] * 4 for _, c in after[first:])
    robot.estop.publish(Bool(data=False))
    spin(0.5)
    assert robot.commands[-1][1] != [0.0] * 4


def test_a_robot_that_falls_silent_is_stopped_and_ends_the_run_naming_the_topic(world):
    bridge, robot, chain, spin = world
    node = bridge()
    start(node, spin)
    robot.sending = False
    with pytest.raises(SystemExit, match="nothing on /joint_states for"):
        spin(STALE_S + 1.0)
    assert robot.commands[-1][1] == [0.0] * 4 or node.stopped_for == "/joint_states stale"


def test_bad_joint_states_are_refused_counted_and_never_reach_h1(world):
    bridge, robot, chain, spin = world
    node = bridge()
    start(node, spin, 0.3)
    for bad in (JointState(name=ON_THE_WIRE, velocity=[math.nan] * 4), JointState(name=JOINTS[:3], velocity=[0.0] * 3),
                JointState(name=[*JOINTS, "arm"], velocity=[0.0] * 5)):
        robot.joints.publish(bad)
    spin(0.4)
    assert node.rejected >= 3 and "/joint_states" in node.last_rejection
    assert all(x == [0.1, 0.2, 0.3, 0.4] for x in chain.x.values())


def test_a_clock_that_jumps_back_ends_the_run(world):
    bridge, robot, chain, spin = world
    robot.sim_time = 100.0
    node = bridge(use_sim_time=True)
    start(node, spin, 0.6)
    assert len(chain.x) >= 2
    robot.sim_time = 5.0                                    # a simulator reset
    with pytest.raises(SystemExit, match="the clock jumped back"):
        spin(1.0)


def test_the_bridge_forwards_an_encoder_defect_and_follows_its_motor_changed_at_run_time(world):
    bridge, robot, chain, spin = world
    node = bridge(defect="encoder_scaled", defect_time=0.0)
    start(node, spin, 0.6)
    assert chain.x[2] == pytest.approx([0.1, 0.1, 0.3, 0.4])             # motor 1's encoder reads half
    assert node.set_parameters([Parameter("defect_motor", value=2)])[0].successful
    assert not node.set_parameters([Parameter("defect", value="invert")])[0].successful    # chosen at the start
    spin(0.4)
    assert chain.x[max(chain.x)] == pytest.approx([0.1, 0.2, 0.15, 0.4])    # now motor 2's
    node.close()


def test_the_bridge_refuses_a_defect_of_the_robots_physics_before_it_starts(world):
    bridge, robot, chain, spin = world
    with pytest.raises(SystemExit, match="'defect' = 'heavy_chassis' is not in what the bridge forwards"):
        bridge(defect="heavy_chassis")


def test_a_motor_over_several_wheels_drives_each_at_its_rate_and_reads_their_mean(world):
    bridge, robot, chain, spin = world
    node = bridge(motors=["l", "r"], joint_motors=["l", "r", "l", "r"])       # fl, fr, rl, rr: a skid-steer
    chain.command = [0.2, 0.6]
    start(node, spin, 1.0)
    assert chain.x[2] == pytest.approx([(0.1 + 0.3) / 2, (0.2 + 0.4) / 2])     # each side's mean, over 10 rad/s
    # each side's wheels at its motor's rate, in the controller's order (fl, rl, fr, rr)
    assert robot.commands[-1][1] == pytest.approx([2.0, 2.0, 6.0, 6.0])
    node.close()


def test_a_managed_bridge_forwards_commands_only_while_active(world):
    from lifecycle_msgs.msg import Transition
    from lifecycle_msgs.srv import ChangeState, GetState
    bridge, robot, chain, spin = world
    node = bridge()
    spin(0.3)
    assert node.on_start(Trigger.Request(), Trigger.Response()).success       # started, but unconfigured
    spin(0.6)
    assert len(chain.x) >= 3 and not [c for _, c in robot.commands if any(c)]    # steps run, the wheels do not
    # The standard lifecycle services, as `ros2 lifecycle set` and a lifecycle manager call them.
    change = chain.create_client(ChangeState, "/hk_sim/change_state")
    state = chain.create_client(GetState, "/hk_sim/get_state")

    def call(client, request):
        future = client.call_async(request)
        end = time.monotonic() + 5
        while not future.done() and time.monotonic() < end:
            spin(0.02)
        return future.result()
    for transition in (Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_ACTIVATE):
        assert call(change, ChangeState.Request(transition=Transition(id=transition))).success
    assert call(state, GetState.Request()).current_state.label == "active"
    spin(0.6)
    assert robot.commands[-1][1] == [5.0] * 4
    assert call(change, ChangeState.Request(transition=Transition(id=Transition.TRANSITION_DEACTIVATE))).success
    held = time.monotonic()
    spin(0.6)                                                   # the chain still commands 0.5: held at zero
    after = [c for t, c in robot.commands if t > held]
    assert robot.commands[-1][1] == [0.0] * 4 and all(c == [0.0] * 4 for c in after)
    assert "deactivated" in node.stopped_for
    assert call(change, ChangeState.Request(transition=Transition(id=Transition.TRANSITION_ACTIVATE))).success
    spin(0.6)
    assert robot.commands[-1][1] == [5.0] * 4                  # activated again: it resumes
    node.close()


def test_the_watchdog_follows_watchdog_s_changed_at_run_time(world):
    bridge, robot, chain, spin = world
    node = bridge()
    start(node, spin)
    assert node.set_parameters([Parameter("watchdog_s", value=1.5)])[0].successful
    chain.answer = False
    spin(WATCHDOG_S + 0.5)                                     # past the old 0.3 s: still driving
    assert robot.commands[-1][1] == [5.0] * 4 and not node.stopped_for
    spin(1.2)
    assert robot.commands[-1][1] == [0.0] * 4 and "watchdog_s 1.5" in node.stopped_for
    assert node.set_parameters([Parameter("watchdog_s", value=0.06)])[0].successful
    assert node.watchdog_timer.timer_period_ns == 20_000_000   # it looks three times a watchdog period
    node.close()


def test_poses_that_all_come_in_the_wrong_frame_are_named_as_the_reason_the_run_cannot_start(world):
    bridge, robot, chain, spin = world
    node = bridge(pose_frame="map", start_timeout_s=0.4)         # the fake robot's odometry is in 'odom'
    spin(0.3)
    assert node.on_start(Trigger.Request(), Trigger.Response()).success
    with pytest.raises(SystemExit) as err:
        spin(1.0)
    said = str(err.value)
    assert "/odom: " in said and "message(s) came and were refused (the last: a pose in frame 'odom', not 'map')" \
        in said and "is it up" not in said and "/joint_states" not in said
