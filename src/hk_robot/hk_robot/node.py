"""The robot bridge: takes the simulator's place in the graph (node hk_sim) for a robot behind ROS 2's standard
interfaces. It reads the robot's joint states (sensor_msgs/JointState) and pose (nav_msgs/Odometry or
geometry_msgs/PoseStamped), publishes the graph's x^R, pose and task (with the goal task's referee) of each control
step, and sends each motor command of the graph to the robot's command topic (a forward_command_controller's
Float64MultiArray, a diff_drive_controller's TwistStamped, or JointState velocities).

Time is the robot's: a control step every physics_dt * substeps of ROS time (the wall clock, or /clock with
use_sim_time). Nothing waits in lock-step: a step whose command comes late is counted and the robot keeps the last
one. Safety first: zero wheel rates when no command has come for ``watchdog_s`` of wall-clock time, while the
e-stop topic says true, and when the run ends or the node stops; rates and accelerations limited; joint states or
poses older than ``stale_s`` stop the robot and end the run naming the topic; a clock that jumps back ends the run.

A managed (lifecycle) node, as ROS 2 software that drives hardware is: it comes up unconfigured, and forwards the
graph's commands only while active; deactivating it commands zero and holds it. The supervisor configures and
activates it before the start and deactivates it at the end; a lifecycle manager (Nav2's, a robot's bring-up) or
`ros2 lifecycle set /hk/hk_sim activate` drives the same transitions.
"""
from __future__ import annotations

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.lifecycle import LifecycleNodeMixin, TransitionCallbackReturn
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool
from std_srvs.srv import Trigger

from hk_common.config import ConfigError
from hk_common.node import HkNode
from hk_common.spin import spin_node
from hk_common.task import GoalReferee
from hk_sim.config import SimConfig

from .bridge import BadInput, Limiter, PoseDifferencer, Wheels, bridge_fault, pose_from_odometry, with_gains
from .command import RELIABLE, CommandSender
from .config import BridgeParams

INACTIVE = "the node is not active (lifecycle)"


class RobotBridge(LifecycleNodeMixin, HkNode):
    def __init__(self, **kwargs):
        HkNode.__init__(self, "hk_sim", SimConfig, BridgeParams, task=True, fixed=("physics_dt", "substeps"),
                        **kwargs)
        LifecycleNodeMixin.__init__(self)
        p = self.params
        try:
            if p.stepping != "realtime":
                raise ConfigError("a robot keeps its own time: run the graph with 'stepping: realtime'")
            self.task.check_inside(self.config.arena_size / 2)
            self.fault = bridge_fault(self.config)
        except ConfigError as err:
            raise SystemExit(f"{self.get_fully_qualified_name()}: bad parameters: {err}") from None
        self.wheels = Wheels.of(p)
        self.limiter = Limiter(len(p.joints), p.max_wheel_rate, p.max_wheel_accel)
        self.referee = GoalReferee(self.task, self.config.control_dt)
        self.pub_wheels, self.pub_pose, self.pub_task = (self.publisher(t) for t in ("wheel_velocities", "pose",
                                                                                      "task"))
        self.subscribe("motor_commands", self.on_command)
        sensor_qos = qos_profile_sensor_data if p.sensor_qos == "sensor_data" else RELIABLE
        self.create_subscription(JointState, p.joint_states_topic, self.on_joint_states, sensor_qos)
        if p.pose_source == "odometry":
            self.create_subscription(Odometry, p.pose_topic, self.on_odometry, sensor_qos)
        else:
            self.differ = PoseDifferencer()
            self.create_subscription(PoseStamped, p.pose_topic, self.on_pose_stamped, sensor_qos)
        self.create_subscription(Bool, p.estop_topic, self.on_estop, RELIABLE)
        self.out = CommandSender(self, p)
        self.create_service(Trigger, "~/start", self.on_start)
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.reading = self.pose = None          # the newest of each, with the ROS time it came
        self.reading_at = self.pose_at = None
        self.estop = False
        self.started_at = self.step = self.last_tick = None
        self.command_step, self.command_wall = -1, None
        self.sent_wall = None
        self.late = 0
        self.refused: dict[str, tuple[int, str]] = {}     # topic -> (messages refused, the last reason)
        self.active = False
        self.stopped_for = INACTIVE             # why the wheels are held at zero ("" while they are not)
        self.timer = None
        self.watchdog_timer = self.create_timer(self.watchdog_period(p.watchdog_s), self.watchdog, clock=self.wall)

    @staticmethod
    def watchdog_period(watchdog_s: float) -> float:
        return min(watchdog_s / 3, 0.05)

    # -- the lifecycle ----------------------------------------------------------------------------------------
    def on_configure(self, state) -> TransitionCallbackReturn:
        return TransitionCallbackReturn.SUCCESS         # (everything is made with the node: the graph waits for it)

    def on_activate(self, state) -> TransitionCallbackReturn:
        self.active = True
        if not self.estop:
            self.stopped_for = ""
        self.get_logger().info("active: the graph's commands go to the robot")
        return super().on_activate(state)

    def on_deactivate(self, state) -> TransitionCallbackReturn:
        self.active = False
        self.send_zero("deactivated (lifecycle)")
        return super().on_deactivate(state)

    def on_cleanup(self, state) -> TransitionCallbackReturn:
        self.send_zero(INACTIVE)
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state) -> TransitionCallbackReturn:
        self.active = False
        self.send_zero("shut down (lifecycle)")
        return TransitionCallbackReturn.SUCCESS

    def on_params(self, new_params, changes) -> None:
        if "watchdog_s" in changes:         # the watchdog looks as often as its new period needs
            self.destroy_timer(self.watchdog_timer)
            self.watchdog_timer = self.create_timer(self.watchdog_period(changes["watchdog_s"]), self.watchdog,
                                                    clock=self.wall)

    # -- the robot's side -----------------------------------------------------------------------------------
    def ros_now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def wall_now(self) -> float:
        return self.wall.now().nanoseconds * 1e-9

    def refuse(self, topic: str, err: BadInput) -> None:
        count, _ = self.refused.get(topic, (0, ""))
        self.refused[topic] = (count + 1, str(err))
        self.reject(f"{topic}: {err}")

    def on_joint_states(self, msg: JointState) -> None:
        try:
            self.reading = self.wheels.reading(list(msg.name), list(msg.velocity))
        except BadInput as err:
            self.refuse(self.params.joint_states_topic, err)
            return
        self.reading_at = self.wall_now()

    def check_frame(self, frame: str) -> None:
        if frame != self.params.pose_frame:
            raise BadInput(f"a pose in frame {frame!r}, not {self.params.pose_frame!r}")

    def on_odometry(self, msg: Odometry) -> None:
        pose, twist_ = msg.pose.pose, msg.twist.twist
        try:
            self.check_frame(msg.header.frame_id)
            o = pose.orientation
            self.pose = pose_from_odometry((pose.position.x, pose.position.y), (o.x, o.y, o.z, o.w),
                                           (twist_.linear.x, twist_.linear.y), (0.0, 0.0, twist_.angular.z))
        except BadInput as err:
            self.refuse(self.params.pose_topic, err)
            return
        self.pose_at = self.wall_now()

    def on_pose_stamped(self, msg: PoseStamped) -> None:
        p, o = msg.pose.position, msg.pose.orientation
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        try:
            self.check_frame(msg.header.frame_id)
            self.pose = self.differ(stamp, (p.x, p.y), (o.x, o.y, o.z, o.w))
        except BadInput as err:
            self.refuse(self.params.pose_topic, err)
            return
        self.pose_at = self.wall_now()

    def on_estop(self, msg: Bool) -> None:
        if msg.data and not self.estop:
            self.get_logger().warning(f"emergency stop on {self.params.estop_topic}: wheels held at zero")
        elif self.estop and not msg.data:
            self.get_logger().info(f"emergency stop released on {self.params.estop_topic}")
        self.estop = bool(msg.data)
        if self.estop:
            self.send_zero("the emergency stop")

    def send_zero(self, why: str) -> None:
        if self.stopped_for != why:
            self.get_logger().warning(f"wheels stopped: {why}")
        self.stopped_for = why
        self.limiter.stop()
        self.out.zero()

    # -- the graph's side -----------------------------------------------------------------------------------
    def on_start(self, request, response):
        if self.timer is not None:
            response.success, response.message = False, "already running"
            return response
        self.started_at = self.wall_now()
        self.timer = self.create_timer(self.config.control_dt, self.on_tick)
        clock = "/clock" if self.get_parameter("use_sim_time").value else "the wall clock"
        self.get_logger().info(f"started: a control step every {self.config.control_dt:g} s of ROS time ({clock})")
        if not self.active:
            self.get_logger().warning(f"started while {INACTIVE}: the wheels stay at zero until it is activated")
        response.success, response.message = True, f"started, seed {self.params.seed}"
        return response

    def on_config(self, new_config, changes) -> None:
        self.fault = bridge_fault(new_config)      # (ConfigError refuses a defect the bridge cannot forward)

    def defect(self, step: int) -> bool:
        t = self.config.defect_time
        return t >= 0 and step * self.config.control_dt >= t

    def on_tick(self) -> None:
        now = self.ros_now()
        if self.last_tick is not None and now < self.last_tick:
            self.send_zero("the clock jumped back")
            raise SystemExit(f"{self.get_fully_qualified_name()}: the clock jumped back from {self.last_tick:.3f} s "
                             f"to {now:.3f} s (a simulator reset?): the run ends")
        self.last_tick = now
        if self.reading is None or self.pose is None:
            waited = self.wall_now() - self.started_at
            if waited > self.params.start_timeout_s:
                raise SystemExit(self.nothing_usable())
            return                                   # step 0 waits for the robot's first reading and pose
        if self.step is None:
            self.step = 0
        else:
            if self.command_step != self.step:
                self.late += 1                       # the robot keeps the last command (until the watchdog acts)
            self.step += 1
        if 0 < self.params.max_steps <= self.step:
            self.timer.cancel()
            self.send_zero("the run is over")
            self.report_now()
            return
        k, on = self.step, self.defect(self.step)
        x = with_gains(self.reading, self.fault.reading_gain, on)
        self.pub_wheels.send(k, x)
        values = [k * self.config.control_dt, *self.pose.values(), 0.0, float(on)]   # (contact: not known)
        self.pub_pose.send(k, values)
        self.referee.follow(k, self.pose.values()[:3])
        self.pub_task.send(k, self.referee.values())

    def nothing_usable(self) -> str:
        """Why the run cannot start: for each topic with no usable message, what came on it."""
        missing = [t for t, v in ((self.params.joint_states_topic, self.reading), (self.params.pose_topic, self.pose))
                   if v is None]
        said = [f"{t}: {self.refused[t][0]} message(s) came and were refused (the last: {self.refused[t][1]})"
                if t in self.refused else f"{t}: nothing came" for t in missing]
        return (f"{self.get_fully_qualified_name()}: nothing usable from the robot within "
                f"{self.params.start_timeout_s:g} s: {'; '.join(said)}"
                + ("" if any(t in self.refused for t in missing) else ": is it up, on this ROS_DOMAIN_ID?"))

    def on_command(self, step: int, command) -> None:
        if self.step is None or step < self.command_step:
            self.reject(f"motor command for step {step} " + ("before the first step" if self.step is None else
                                                            f"after that of step {self.command_step}"))
            return
        self.command_step = step
        self.command_wall = self.wall_now()
        if self.estop or not self.active or (0 < self.params.max_steps <= self.step):
            return
        rates = self.wheels.rates(with_gains(command, self.fault.command_gain, self.defect(step)))
        dt = self.command_wall - self.sent_wall if self.sent_wall is not None else self.config.control_dt
        self.sent_wall = self.command_wall
        self.stopped_for = ""
        self.out.send(self.limiter(rates, dt))

    def watchdog(self) -> None:
        """On the wall clock, which runs on when the robot's clock or the graph stops: stale inputs end the run,
        a missing command stops the wheels."""
        now = self.wall_now()
        if self.step is not None and not (0 < self.params.max_steps <= self.step):
            inputs = ((self.params.joint_states_topic, self.reading_at), (self.params.pose_topic, self.pose_at))
            for topic, at in inputs:
                if now - at > self.params.stale_s:
                    self.send_zero(f"{topic} stale")
                    raise SystemExit(f"{self.get_fully_qualified_name()}: nothing on {topic} for {now - at:.2f} s "
                                     f"(stale_s {self.params.stale_s:g}): the robot is stopped and the run ends")
        if self.command_wall is None or self.stopped_for:
            return
        if now - self.command_wall > self.params.watchdog_s:
            self.send_zero(f"no motor command for {now - self.command_wall:.2f} s (watchdog_s "
                           f"{self.params.watchdog_s:g})")

    def status_values(self) -> dict[str, str]:
        return {"late_commands": str(self.late), "wheels_stopped": self.stopped_for,
                "lifecycle": "active" if self.active else "inactive"}

    def on_task(self, new_task, changes) -> None:
        self.referee.configure(new_task)

    def close(self) -> None:
        self.send_zero("the node stops")
        self.out.wait_acked(0.5)                # (the robot must get it before the node goes)
        self.get_logger().info(f"late commands held over: {self.late}")
        if self.step is not None:
            self.get_logger().info(f"at step {self.step}; goals reached: {self.referee.reached}")
        super().close()


NODE = RobotBridge


def main(args=None) -> int:
    return spin_node(RobotBridge, args)


if __name__ == "__main__":
    raise SystemExit(main())
