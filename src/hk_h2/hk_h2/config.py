"""Configuration of H2, the goal-directed controller, and of its node (defaults: the authors' experiment). The
goals and the schedule are the task's, shared with the referee: hk_common.task.TaskConfig."""
from __future__ import annotations

from dataclasses import dataclass

from hk_common.config import ConfigError, param
from hk_common.node_params import NodeParams
from hk_common.paradigms import PARADIGMS

PAPER_B_ACTIONS = (0.5, 1.0, 0.5, 1.0,   1.0, 1.0, 1.0, 1.0,   1.0, 0.5, 1.0, 0.5)
PAPER_MOTOR_ACTIONS = (0.3, 0.6, 0.3, 0.6,   0.6, 0.6, 0.6, 0.6,   0.6, 0.3, 0.6, 0.3)


@dataclass(frozen=True)
class H2Config:
    paradigm: str = param("p", "; ".join(f"{k}: {v.description}" for k, v in PARADIGMS.items()),
                          choices=tuple(PARADIGMS), read_only=True)
    tick_steps: int = param(2, "control steps per Q-learning tick", lo=1, hi=1000, read_only=True)
    state_threshold: float = param(5.0, "goal left / ahead / right boundary in degrees", lo=0.0, hi=180.0)
    reward_on_target: float = param(3.0, "+1 while the goal stays within this angle in degrees", lo=0.0)
    reward_drift: float = param(6.0, "-1 for drifting further off beyond this angle in degrees", lo=0.0)
    learning_rate: float = param(0.1, "Q-learning rate before the decay", lo=0.0, hi=1.0)
    discount: float = param(0.9, "Q-learning discount", lo=0.0, hi=1.0)
    exploration: float = param(0.9, "probability of a random action before the decay", lo=0.0, hi=1.0)
    decay_exploration: float = param(0.5, "exploration at the start of the decay", lo=0.0, hi=1.0)
    q_prior: float = param(1.0, "initial Q on the diagonal (goal left -> turn left, ...)")
    b_actions: tuple[float, ...] = param(PAPER_B_ACTIONS, "paradigm p: b vector of each action (left, straight, "
                                         "right), one factor per motor in the robot's order (Nimm4: FL, FR, RL, RR), "
                                         "or two, b_left and b_right, that every motor of that side shares",
                                         multiple_of=3, lo=0.0, lo_open=True, read_only=True)
    motor_actions: tuple[float, ...] = param(PAPER_MOTOR_ACTIONS, "paradigm m: motor commands of each action",
                                             multiple_of=3, lo=-1.0, hi=1.0, read_only=True)
    steering_min_b: float = param(0.5, "paradigm s: b of the wheels on the goal's side at full steering",
                                  lo=0.0, hi=1.0, lo_open=True)
    steering_full_angle: float = param(45.0, "paradigm s: goal angle in degrees from which steering is full",
                                       lo=0.0, hi=180.0, lo_open=True)
    motion_sensor: int = param(0, "the sensor whose sign tells forward from backward motion (the goal angle is "
                               "taken from the direction of motion; Nimm4: 0, the front left wheel); -1: the "
                               "robot only moves forward (the hexapod's CPG)", lo=-1, read_only=True)
    learning: bool = param(True, "learn; false tests the loaded (or prior) tables greedily throughout",
                           read_only=True)
    b_low: float = param(0.5, "continuous b (paradigm c, the Gymnasium environment): its lower bound", lo=0.0,
                         lo_open=True, read_only=True)
    b_high: float = param(1.0, "continuous b: its upper bound (above 1 H1 sees its sensors shrink and stalls)",
                          lo=0.0, lo_open=True, read_only=True)
    policy_in: str = param("", "paradigm c: the policy file (JSON, scripts/train_h2.py; empty: the one shipped "
                           "with hk_h2)", read_only=True)

    def validate(self) -> None:
        if self.reward_drift < self.reward_on_target:
            raise ConfigError("'reward_drift' must not be below 'reward_on_target'")
        if self.b_low >= self.b_high:
            raise ConfigError("'b_low' must be below 'b_high'")

    def check_motors(self, motors: int) -> None:
        """ConfigError unless the actions the paradigm uses fit a robot with ``motors`` motors: b per motor or
        per side, motor commands per motor."""
        if PARADIGMS[self.paradigm].h2_output == "motor_commands":
            if len(self.motor_actions) != 3 * motors:
                raise ConfigError(f"'motor_actions' must have 3 x {motors} entries (three actions, one per motor "
                                  f"of the robot), got {len(self.motor_actions)}")
        elif len(self.b_actions) not in (3 * motors, 3 * 2):
            raise ConfigError(f"'b_actions' must have 3 x {motors} entries (three actions, one per motor of the "
                              f"robot) or 3 x 2 (b_left, b_right), got {len(self.b_actions)}")
        if self.motion_sensor >= motors:
            raise ConfigError(f"'motion_sensor' = {self.motion_sensor} is no sensor of the robot (0..{motors - 1},"
                              f" or -1)")


@dataclass(frozen=True)
class H2NodeParams(NodeParams):
    """The H2 node's parameters beyond H2Config."""
    control_dt: float = param(0.1, "length of one control step in s (the simulator's physics_dt * substeps)",
                              lo=0.0, lo_open=True, read_only=True)
    q_table_in: str = param("", "Q-table file to start from (empty: the diagonal prior)", read_only=True)
    q_table_out: str = param("", "where to save the Q-tables at shutdown (empty: not saved)", read_only=True)
