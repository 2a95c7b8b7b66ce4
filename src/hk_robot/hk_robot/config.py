"""The robot bridge's parameters: everything it needs to know of a robot behind ROS 2's standard interfaces.
Imports no rclpy: the parameters-file loader checks a file's keys against these same declarations.

The bridge takes the simulator's place (node hk_sim), so it also reads the simulator's section for what is not the
body's (BridgeParams.SIM_KEYS): the control period (physics_dt * substeps), the arena, the defect; the `robot`
key there names the motor layout (nimm4: fl, fr, rl, rr; nimm2: l, r), which sizes every per-motor topic.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from hk_common.config import ConfigError, param
from hk_sim.config import SteppingParams

from .bridge import bridge_fault

COMMAND_INTERFACES = ("forward", "cmd_vel", "joint_state")
POSE_SOURCES = ("odometry", "pose_stamped")
QOS_PROFILES = ("reliable", "sensor_data")


@dataclass(frozen=True)
class BridgeParams(SteppingParams):
    """The bridge's own parameters (no real-time factor: a robot keeps its own pace)."""
    # What the bridge reads of the simulator's section: the rest of it (the body, its physics, the obstacles) is
    # the robot's own, and a run on a robot records only these beside the bridge's own (hk_bringup.params).
    SIM_KEYS: ClassVar[tuple[str, ...]] = ("robot", "physics_dt", "substeps", "arena_size", "defect",
                                           "defect_time", "defect_motor", "defect_strength")
    joints: tuple[str, ...] = param((), "the robot's wheel joints: one per motor in the motors' order, or with "
                                    "joint_motors any number (their order on joint_states does not matter)",
                                    read_only=True)
    joint_motors: tuple[str, ...] = param((), "per joint: the motor that drives it, for a motor over several wheels "
                                          "(a skid-steer's side, a belt): each gets the motor's rate, and the "
                                          "motor's reading is their mean (empty: one joint per motor)",
                                          read_only=True, repeats=True)
    signs: tuple[float, ...] = param((), "per joint: 1.0, or -1.0 for a joint that turns backwards when the robot "
                                     "drives forwards (empty: all 1.0)", read_only=True)
    ignored_joints: tuple[str, ...] = param((), "other joints the robot's joint_states may carry (casters, arms); "
                                            "a joint named neither here nor in joints is refused", read_only=True)
    max_wheel_rate: float = param(15.0, "the wheel rate in rad/s that a motor command of 1 means (and a wheel "
                                  "reading of 1): measure it on the robot", lo=0.0, hi=1e4, lo_open=True,
                                  read_only=True)
    joint_states_topic: str = param("/joint_states", "the robot's sensor_msgs/JointState topic", read_only=True)
    command_interface: str = param("forward", "forward: a forward_command_controller's Float64MultiArray in "
                                   "rad/s; cmd_vel: a diff_drive_controller's TwistStamped; joint_state: "
                                   "sensor_msgs/JointState velocities (topic_based_ros2_control)",
                                   choices=COMMAND_INTERFACES, read_only=True)
    command_topic: str = param("/wheel_velocity_controller/commands", "where the robot takes its commands",
                               read_only=True)
    command_joints: tuple[str, ...] = param((), "the joint order of the command (forward, joint_state): the "
                                            "controller's configured joints (empty: joints)", read_only=True)
    wheel_radius: float = param(1.0 / 6.0, "cmd_vel: the wheels' radius in m", lo=0.0, hi=10.0, lo_open=True,
                                read_only=True)
    wheel_separation: float = param(0.6, "cmd_vel: the distance between the left and right wheels in m", lo=0.0,
                                    hi=100.0, lo_open=True, read_only=True)
    pose_source: str = param("odometry", "odometry: nav_msgs/Odometry; pose_stamped: geometry_msgs/PoseStamped "
                             "(motion capture; velocities from successive poses)", choices=POSE_SOURCES,
                             read_only=True)
    pose_topic: str = param("/odom", "the topic of the robot's pose", read_only=True)
    pose_frame: str = param("odom", "the frame the pose must be in (default odom): the arena's, where the goals "
                            "lie; a pose in another frame is refused", read_only=True)
    sensor_qos: str = param("reliable", "how the robot publishes joint states and poses: reliable, or "
                            "sensor_data (best effort, keep last 5)", choices=QOS_PROFILES, read_only=True)
    watchdog_s: float = param(0.3, "zero wheel rates after this many wall-clock seconds without a motor command "
                              "(a change at run time takes effect at once)", lo=0.0, hi=60.0, lo_open=True)
    max_wheel_accel: float = param(200.0, "the wheel rates change by at most this many rad/s per s", lo=0.0,
                                   hi=1e6, lo_open=True)
    stale_s: float = param(1.0, "no joint state or pose for this many wall-clock seconds stops the robot and ends "
                           "the run", lo=0.0, hi=600.0, lo_open=True)
    start_timeout_s: float = param(30.0, "wall-clock seconds to wait at the start for the robot's first joint "
                                   "state and pose", lo=0.0, hi=3600.0, lo_open=True, read_only=True)
    estop_topic: str = param("/emergency_stop", "std_msgs/Bool: while true the wheels are held at zero",
                             read_only=True)

    def check_sim(self, sim) -> None:
        """ConfigError if the simulator's section ``sim`` (a SimConfig) asks for what the bridge cannot do: a
        defect of the robot's physics (before anything starts, as the node would refuse it)."""
        bridge_fault(sim)

    def validate(self) -> None:
        n = len(self.motors)
        if self.joint_motors:
            if len(self.joint_motors) != len(self.joints):
                raise ConfigError(f"'joint_motors' must name one motor per joint ({len(self.joints)}), got "
                                  f"{list(self.joint_motors)}")
            if n and set(self.joint_motors) != set(self.motors):
                raise ConfigError(f"'joint_motors' must name each motor ({', '.join(self.motors)}) and no other, "
                                  f"got {list(self.joint_motors)}")
        elif n and len(self.joints) != n:
            raise ConfigError(f"'joints' must name one joint per motor ({n}: {', '.join(self.motors)}), got "
                              f"{list(self.joints)}; a motor over several wheels: joint_motors")
        if self.signs and len(self.signs) != len(self.joints):
            raise ConfigError(f"'signs' must have one entry per joint ({len(self.joints)}), got {list(self.signs)}")
        if any(s not in (1.0, -1.0) for s in self.signs):
            raise ConfigError(f"'signs' must be 1.0 or -1.0 each, got {list(self.signs)}")
        if self.command_joints and sorted(self.command_joints) != sorted(self.joints):
            raise ConfigError(f"'command_joints' must name the joints {list(self.joints)} in the controller's "
                              f"order, got {list(self.command_joints)}")
        if set(self.ignored_joints) & set(self.joints):
            both = sorted(set(self.ignored_joints) & set(self.joints))
            raise ConfigError(f"'ignored_joints' names wheel joints: {both}")
        if self.command_interface == "cmd_vel" and not all(m[-1] in "lr" for m in self.motors):
            raise ConfigError("cmd_vel needs each motor's side: motor names ending in l or r")
