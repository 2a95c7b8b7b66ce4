"""H2: the goal-directed controller. Imports no rclpy.

Every control step it is told the active goal (by the task's referee, hk_common.task). Every ``tick_steps``
steps after the H1-only phase it runs one Q-learning tick (docs/experiment.md, H2): all goals' tables learn from
the shared last action, the active goal's table picks the next one. What an action is depends on the paradigm
(hk_common.paradigms): a vector b for the pre-/post-processing of H1 (p), a motor primitive sent to the wheels
directly (m), none (h: b stays 1), b from a steering rule that slows the wheels on the goal's side, down to
steering_min_b at steering_full_angle and beyond (s: any method can drive b), or b from a learned continuous
policy of the goal angle, the distance and the wheel sensors (c: hk_h2.policy).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hk_common.config import ConfigError, specs, updated
from hk_common.paradigms import PARADIGMS
from hk_common.schedule import Schedule
from hk_common.task import TaskConfig
from hk_common.topics import sides

from .config import H2Config
from .policy import SHIPPED_POLICY, LinearPolicy, observation
from .qlearning import QTable
from .task import angle_reward, angle_state, goal_in_robot_frame, motion_angle, motion_direction

FIXED = {s.name for s in specs(H2Config) if s.read_only}

@dataclass
class Decision:
    """What H2 asks for at one control step: b for the framework (p, h) or wheel commands (m)."""
    b: np.ndarray | None
    motors: np.ndarray | None
    tick: bool


class GoalController:
    """H2 for the task's goals and a robot with the named ``motors``, stepped once per control step with the
    robot's pose, its wheel sensors and the active goal."""

    def __init__(self, cfg: H2Config, task: TaskConfig, motors, dt: float, rng: np.random.Generator,
                 tables: list[QTable] | None = None):
        cfg.check_motors(len(motors))
        self.cfg, self.dt, self.rng, self.motors = cfg, dt, rng, tuple(motors)
        self.kind = PARADIGMS[cfg.paradigm]
        self.schedule = Schedule(task, dt)
        self.goals = np.reshape(task.goals, (-1, 2))
        self.active = 0
        n = len(self.goals)
        if tables is not None and len(tables) != n:
            raise ConfigError(f"{len(tables)} Q-tables given for {n} goals")
        self.tables = tables or [QTable(prior=cfg.q_prior) for _ in range(n)]
        self.b_actions = action_b(cfg.b_actions, self.motors)
        self.motor_actions = np.reshape(cfg.motor_actions, (3, -1))
        self.alpha = np.zeros(n)
        self.old_alpha = np.zeros(n)
        self.old_state: np.ndarray | None = None
        self.action: int | None = None
        self.state = 1
        self.reward = 0.0
        self.rate, self.explore = 0.0, 0.0
        self.last_step = -1
        self.b_held = np.ones(len(motors))          # s, c: the b chosen on the last tick
        self.policy = None
        if self.kind.policy == "learned":
            self.policy = LinearPolicy.load(cfg.policy_in or SHIPPED_POLICY)

    def set_params(self, changes) -> None:
        """Run-time changes of rates and thresholds; the actions, the paradigm and the tick are fixed."""
        fixed = FIXED & set(changes)
        if fixed:
            raise ConfigError(f"H2: {', '.join(sorted(fixed))} can only be set at start")
        self.cfg = updated(self.cfg, changes, "H2")

    # -- one control step ----------------------------------------------------------------------------------------
    def step(self, step: int, pose, wheel, active_goal: int) -> Decision:
        if step <= self.last_step:
            raise ValueError(f"H2: control step {step} after step {self.last_step}: steps must increase")
        if not 0 <= active_goal < len(self.goals) or active_goal != int(active_goal):
            raise ValueError(f"H2: active goal {active_goal} of step {step} is not one of the "
                             f"{len(self.goals)} goals")
        self.last_step, self.active = step, int(active_goal)
        cfg, sched = self.cfg, self.schedule
        tick = self.kind.policy != "none" and step >= sched.start and (step - sched.start) % cfg.tick_steps == 0
        if tick:
            self._tick(step, pose, wheel)
        if self.kind.h2_output == "motor_commands":
            motors = np.zeros(len(self.motors)) if self.action is None else self.motor_actions[self.action]
            return Decision(None, motors.copy(), tick)
        if self.kind.policy in ("steering_rule", "learned"):
            return Decision(self.b_held.copy(), None, tick)
        b = np.ones(len(self.motors)) if self.action is None else self.b_actions[self.action]
        return Decision(b.copy(), None, tick)

    def _tick(self, step: int, pose, wheel) -> None:
        cfg = self.cfg
        if self.policy is not None:
            obs = observation(pose, wheel, self.goals[self.active], cfg.motion_sensor)
            self.b_held = side_b(self.policy.act(obs), self.motors)
            return
        direction = motion_direction(wheel, cfg.motion_sensor)
        if cfg.learning and self.kind.policy == "q_learning":
            self.rate, self.explore = self.schedule.rates(step, cfg.learning_rate, cfg.exploration,
                                                          cfg.decay_exploration)
        else:
            self.rate, self.explore = 0.0, 0.0
        for i, goal in enumerate(self.goals):
            self.alpha[i] = motion_angle(*goal_in_robot_frame(pose, goal), direction)
        states = np.array([angle_state(a, cfg.state_threshold) for a in self.alpha])
        rewards = [angle_reward(a, o, cfg.reward_on_target, cfg.reward_drift)
                   for a, o in zip(self.alpha, self.old_alpha)]
        active = self.active
        self.state, self.reward = int(states[active]), rewards[active]
        self.old_alpha = self.alpha.copy()
        if self.kind.policy == "steering_rule":
            self.b_held = steering_b(self.alpha[active], cfg.steering_min_b, cfg.steering_full_angle, self.motors)
            return
        if self.old_state is not None:
            for table, s_old, s, r in zip(self.tables, self.old_state, states, rewards):
                table.update(s_old, self.action, r, s, self.rate, cfg.discount)
        self.action = self.tables[active].select(self.state, self.explore, self.rng)
        self.old_state = states

    def status(self) -> dict:
        """What H2 reports of itself each step: the entries of the h2_status topic, by name."""
        return {"step": self.last_step, "state": self.state, "action": -1 if self.action is None else self.action,
                "reward": self.reward, "phase": self.schedule.phase(max(self.last_step, 0)),
                "learning_rate": self.rate, "exploration": self.explore}


def steering_b(alpha: float, min_b: float, full_angle: float, motors) -> np.ndarray:
    """b of the steering rule: the motors on the goal's side (alpha < 0: left) slowed in proportion to |alpha|."""
    slowed = 1.0 - (1.0 - min_b) * min(1.0, abs(alpha) / full_angle)
    return side_b((slowed, 1.0) if alpha < 0 else (1.0, slowed), motors)


def action_b(b_actions, motors) -> np.ndarray:
    """The b per motor of each of the three actions, given per motor or per side (b_left, b_right)."""
    per_action = np.reshape(b_actions, (3, -1))
    if per_action.shape[1] == len(motors):
        return per_action
    return np.array([side_b(sides_b, motors) for sides_b in per_action])


def side_b(b_sides, motors) -> np.ndarray:
    """b per motor from (b_left, b_right) for the named ``motors`` (hk_common.topics.sides)."""
    b = np.ones(len(motors))
    left, right = sides(motors)
    b[left], b[right] = b_sides[0], b_sides[1]
    return b
