"""ROS 2 bridge of the simulator: subscribes y^R, steps the world, publishes x^R, the pose and /clock, and the
goal task's referee (hk_common.task) on the task topic: the active goal and the goals reached, from the pose.
Beside them, the same steps in ROS's standard types (joint_states, odom, markers, robot_description: hk_sim.views).

Lock-step (default): nothing moves until ``~/start`` is called; then step k's observation is published and the
world steps only when the motor command of step k has arrived. Real-time: a timer steps the world at
realtime_factor times wall-clock rate with the latest command; a command that is late is counted as a miss and the
previous one is held.
"""
from __future__ import annotations

from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger

from hk_common import intra
from hk_common.cdr import encode_clock
from hk_common.config import ConfigError
from hk_common.node import LOCKSTEP_QOS, HkNode
from hk_common.seeding import derive_seed
from hk_common.spin import spin_node
from hk_common.task import GoalReferee

from .config import SimConfig, SimNodeParams, all_sim_keys
from .engines import simulator
from .views import StandardViews
from .world import CommandError

RUNTIME_KEYS = {"defect_time"}


class SimNode(HkNode):
    def __init__(self, **kwargs):
        fixed = sorted(all_sim_keys() - RUNTIME_KEYS)
        super().__init__("hk_sim", SimConfig, SimNodeParams, task=True, fixed=fixed, **kwargs)
        try:
            self.task.check_inside(self.config.arena_size / 2)
            if self.params.motors != self.config.motors:
                raise ConfigError(f"'motors' must name the {self.config.robot}'s motors "
                                  f"{list(self.config.motors)}, got {list(self.params.motors)}")
        except ConfigError as err:
            raise SystemExit(f"{self.get_fully_qualified_name()}: bad parameters: {err}") from None
        self.sim = simulator(self.config, self.task.goal_points, gui=self.params.gui)
        self.referee = GoalReferee(self.task, self.config.control_dt)
        self.pub_wheels = self.publisher("wheel_velocities")
        self.pub_pose = self.publisher("pose")
        self.pub_task = self.publisher("task")
        # Simulated time, as CDR bytes (no message object a step); reliable and keep-all like every topic of the
        # graph, so that the recording holds every step's clock.
        self.pub_clock = intra.raw_publish(self.create_publisher(Clock, "/clock", LOCKSTEP_QOS))
        self.views = StandardViews(self, self.config, self.task) if self.params.standard_views else None
        self.subscribe("motor_commands", self.on_command)
        self.create_service(Trigger, "~/start", self.on_start)
        self.obs = None
        self.stage, self.defect = None, False          # what the log last said of the run
        self.latest = None          # real time: (step, command) of the newest command
        self.misses = 0
        self.timer = None

    def on_config(self, new_config, changes) -> None:
        self.sim.cfg = new_config

    def on_task(self, new_task, changes) -> None:
        self.referee.configure(new_task)
        if self.views is not None:
            self.views.configure(new_task)

    def on_params(self, new_params, changes) -> None:
        if self.timer is not None:          # real time, running: step at the new rate from now on
            self.timer.cancel()
            self.destroy_timer(self.timer)
            self.timer = self.create_timer(self.config.control_dt / new_params.realtime_factor, self.on_tick)
            self.get_logger().info(f"realtime_factor {new_params.realtime_factor:g}: a control step every "
                                   f"{self.config.control_dt / new_params.realtime_factor:.4g} s of wall-clock time")

    def on_start(self, request, response):
        if self.obs is not None:
            response.success, response.message = False, "already running"
            return response
        self.obs = self.sim.reset(derive_seed(self.params.seed, "sim"))
        self.publish_observation()
        if self.params.stepping == "realtime":
            self.timer = self.create_timer(self.config.control_dt / self.params.realtime_factor, self.on_tick)
        self.get_logger().info(f"started ({self.params.stepping}, seed {self.params.seed})")
        response.success, response.message = True, f"started, seed {self.params.seed}"
        return response

    def publish_observation(self) -> None:
        o = self.obs
        self.pub_wheels.send(o.step, o.wheel)
        self.pub_pose.send(o.step, o.pose_values())
        self.referee.follow(o.step, o.pose)
        self.pub_task.send(o.step, self.referee.values())
        stage = self.referee.schedule.stage(o.step)
        if stage != self.stage or o.defect != self.defect:
            self.stage, self.defect = stage, o.defect
            self.get_logger().info(f"t = {o.time:.1f} s (step {o.step}): {stage}"
                                   + (", the defect in force" if o.defect else "")
                                   + f"; goals reached so far: {self.referee.reached}")
        self.pub_clock(encode_clock(o.time))
        if self.views is not None:                      # after the loop's messages: off the step's path
            self.views.publish(o, self.referee.active)

    def finished(self) -> bool:
        return 0 < self.params.max_steps <= self.obs.step

    def advance(self, command) -> None:
        try:
            self.obs = self.sim.step(command)
        except CommandError as err:
            self.reject(str(err))
            return
        # The observation after the last step feeds no step of the run: published, it would make what the other
        # nodes learn and save depend on whether it reaches them before the stop.
        if not self.finished():
            self.publish_observation()

    def on_command(self, step: int, command) -> None:
        if self.obs is None:
            self.reject(f"motor command for step {step} before start")
            return
        if self.params.stepping == "realtime":
            self.latest = (step, command)
            return
        if step != self.obs.step:
            self.reject(f"motor command for step {step} while at step {self.obs.step} (duplicate, late or foreign)")
            return
        if not self.finished():
            self.advance(command)

    def status_values(self) -> dict[str, str]:
        return {"late_commands": str(self.misses)} if self.params.stepping == "realtime" else {}

    def on_tick(self) -> None:
        if self.finished():
            self.timer.cancel()
            self.report_now()           # (the run's final count of late commands)
            return
        if self.latest is None or self.latest[0] != self.obs.step:
            self.misses += 1      # no command for this step yet: hold the last one
        command = self.latest[1] if self.latest is not None else [0.0] * len(self.config.motors)
        self.advance(command)

    def close(self) -> None:
        if self.params.stepping == "realtime":
            self.get_logger().info(f"late commands held over: {self.misses}")
        if self.obs is not None:
            self.get_logger().info(f"at step {self.obs.step} (t = {self.obs.time:.1f} s); goals reached: "
                                   f"{self.referee.reached}")
        self.sim.close()
        super().close()


NODE = SimNode  # what a composed graph (hk_bringup.container) instantiates


def main(args=None) -> int:
    return spin_node(SimNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
