"""H2: the goal-directed controller. Imports no rclpy.

Every control step it follows the goal task (reach -> next goal, counting per test phase). Every ``tick_steps``
steps after the H1-only phase it runs one Q-learning tick (docs/experiment.md, H2): all goals' tables learn from
the shared last action, the active goal's table picks the next one. What an action does depends on the paradigm:

    p  the action is a vector b for the pre-/post-processing of H1 (the paper's framework)
    m  the action is a fixed motor primitive sent to the wheels directly (no H1)
    h  no action: b stays 1 (pure homeokinesis); the goal task still counts
    s  no learning: a steering rule sets b from the angle to the active goal, slowing the wheels on the goal's
       side (down to steering_min_b at steering_full_angle and beyond), to show that any method can drive b
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hk_common.config import ConfigError, param, updated
from hk_common.paper import PAPER_GOALS
from hk_common.topics import LEFT_WHEELS, RIGHT_WHEELS, WHEELS

from .qlearning import QTable
from .schedule import SCHEDULE_KEYS, Schedule, check_schedule
from .task import GoalReferee, angle_reward, angle_state, goal_in_robot_frame, motion_angle

PAPER_B_ACTIONS = (0.5, 1.0, 0.5, 1.0,   1.0, 1.0, 1.0, 1.0,   1.0, 0.5, 1.0, 0.5)
PAPER_MOTOR_ACTIONS = (0.3, 0.6, 0.3, 0.6,   0.6, 0.6, 0.6, 0.6,   0.6, 0.3, 0.6, 0.3)
PARADIGMS = ("p", "m", "h", "s")


@dataclass(frozen=True)
class H2Config:
    paradigm: str = param("p", "p: Q-learning over b; m: Q-learning over motor primitives; h: no H2 (b = 1); "
                          "s: a steering rule sets b from the goal angle", choices=PARADIGMS)
    goals: tuple[float, ...] = param(PAPER_GOALS, "goal positions x0, y0, x1, y1, ... in m", multiple_of=2)
    reach_radius: float = param(1.8, "a goal is reached within this planar distance in m", lo=0.0, lo_open=True)
    training_goal_period: float = param(50.0, "during training the goal also advances after this many s",
                                        lo=0.0, lo_open=True)
    tick_steps: int = param(2, "control steps per Q-learning tick", lo=1, hi=1000)
    state_threshold: float = param(5.0, "goal left / ahead / right boundary in degrees", lo=0.0, hi=180.0)
    reward_on_target: float = param(3.0, "+1 while the goal stays within this angle in degrees", lo=0.0)
    reward_drift: float = param(6.0, "-1 for drifting further off beyond this angle in degrees", lo=0.0)
    learning_rate: float = param(0.1, "Q-learning rate before the decay", lo=0.0, hi=1.0)
    discount: float = param(0.9, "Q-learning discount", lo=0.0, hi=1.0)
    exploration: float = param(0.9, "probability of a random action before the decay", lo=0.0, hi=1.0)
    decay_exploration: float = param(0.5, "exploration at the start of the decay", lo=0.0, hi=1.0)
    q_prior: float = param(1.0, "initial Q on the diagonal (goal left -> turn left, ...)")
    b_actions: tuple[float, ...] = param(PAPER_B_ACTIONS, "paradigm p: b vector of each action (left, straight, "
                                         "right), wheels FL, FR, RL, RR", length=12, lo=0.0, lo_open=True)
    motor_actions: tuple[float, ...] = param(PAPER_MOTOR_ACTIONS, "paradigm m: wheel commands of each action",
                                             length=12, lo=-1.0, hi=1.0)
    steering_min_b: float = param(0.5, "paradigm s: b of the wheels on the goal's side at full steering",
                                  lo=0.0, hi=1.0, lo_open=True)
    steering_full_angle: float = param(45.0, "paradigm s: goal angle in degrees from which steering is full",
                                       lo=0.0, hi=180.0, lo_open=True)
    learning: bool = param(True, "learn; false tests the loaded (or prior) tables greedily throughout")
    # The schedule of the run (docs/experiment.md, Timing), in s of simulated time.
    h1_only_end: float = param(60.0, "end of the H1-only phase in s", lo=0.0)
    constant_end: float = param(360.0, "end of learning at the constant rate in s", lo=0.0)
    decay_end: float = param(660.0, "end of the linear decay in s; frozen and greedy after it", lo=0.0)
    test_normal_start: float = param(660.0, "start of the normal test in s", lo=0.0)
    test_normal_end: float = param(1260.0, "end of the normal test in s", lo=0.0)
    test_defect_start: float = param(1360.0, "start of the defective test in s", lo=0.0)
    test_defect_end: float = param(1960.0, "end of the defective test, and of the run, in s", lo=0.0)

    def validate(self) -> None:
        if self.reward_drift < self.reward_on_target:
            raise ConfigError("'reward_drift' must not be below 'reward_on_target'")
        check_schedule(self)


@dataclass
class Decision:
    """What H2 asks for at one control step: b for the framework (p, h) or wheel commands (m)."""
    b: np.ndarray | None
    motors: np.ndarray | None
    tick: bool


class GoalController:
    """H2 for ``goals`` in serial order, stepped once per control step with the robot's pose and wheel sensors."""

    def __init__(self, cfg: H2Config, dt: float, rng: np.random.Generator, tables: list[QTable] | None = None):
        self.cfg, self.dt, self.rng = cfg, dt, rng
        self.schedule = Schedule(cfg, dt)
        self.referee = GoalReferee(cfg, dt)
        self.task, self.reached = self.referee.task, self.referee.reached
        n = len(self.task.goals)
        if tables is not None and len(tables) != n:
            raise ConfigError(f"{len(tables)} Q-tables given for {n} goals")
        self.tables = tables or [QTable(prior=cfg.q_prior) for _ in range(n)]
        self.b_actions = np.reshape(cfg.b_actions, (3, len(WHEELS)))
        self.motor_actions = np.reshape(cfg.motor_actions, (3, len(WHEELS)))
        self.alpha = np.zeros(n)
        self.old_alpha = np.zeros(n)
        self.old_state: np.ndarray | None = None
        self.action: int | None = None
        self.state = 1
        self.reward = 0.0
        self.rate, self.explore = 0.0, 0.0
        self.last_step = -1
        self.b_rule = np.ones(len(WHEELS))

    def set_params(self, changes) -> None:
        """Run-time changes of rates and thresholds; the goals, actions, paradigm and schedule are fixed."""
        fixed = {"paradigm", "goals", "b_actions", "motor_actions", "tick_steps", *SCHEDULE_KEYS} & set(changes)
        if fixed:
            raise ConfigError(f"H2: {', '.join(sorted(fixed))} can only be set at start")
        self.cfg = updated(self.cfg, changes, "H2")
        self.referee.configure(self.cfg)

    # -- one control step ----------------------------------------------------------------------------------------
    def step(self, step: int, pose, wheel) -> Decision:
        if step <= self.last_step:
            raise ValueError(f"H2: control step {step} after step {self.last_step}: steps must increase")
        self.last_step = step
        self.referee.follow(step, pose)
        cfg, sched = self.cfg, self.schedule
        tick = cfg.paradigm != "h" and step >= sched.start and (step - sched.start) % cfg.tick_steps == 0
        if tick:
            self._tick(step, pose, wheel[0])
        if cfg.paradigm == "m":
            motors = np.zeros(len(WHEELS)) if self.action is None else self.motor_actions[self.action]
            return Decision(None, motors.copy(), tick)
        if cfg.paradigm == "s":
            return Decision(self.b_rule.copy(), None, tick)
        b = np.ones(len(WHEELS)) if self.action is None else self.b_actions[self.action]
        return Decision(b.copy(), None, tick)

    def _tick(self, step: int, pose, wheel0: float) -> None:
        cfg = self.cfg
        if cfg.learning and cfg.paradigm != "s":
            self.rate, self.explore = self.schedule.rates(step, cfg.learning_rate, cfg.exploration,
                                                          cfg.decay_exploration)
        else:
            self.rate, self.explore = 0.0, 0.0
        for i, goal in enumerate(self.task.goals):
            self.alpha[i] = motion_angle(*goal_in_robot_frame(pose, goal), wheel0)
        states = np.array([angle_state(a, cfg.state_threshold) for a in self.alpha])
        rewards = [angle_reward(a, o, cfg.reward_on_target, cfg.reward_drift)
                   for a, o in zip(self.alpha, self.old_alpha)]
        active = self.task.active
        self.state, self.reward = int(states[active]), rewards[active]
        self.old_alpha = self.alpha.copy()
        if cfg.paradigm == "s":
            self.b_rule = steering_b(self.alpha[active], cfg.steering_min_b, cfg.steering_full_angle)
            return
        if self.old_state is not None:
            for table, s_old, s, r in zip(self.tables, self.old_state, states, rewards):
                table.update(s_old, self.action, r, s, self.rate, cfg.discount)
        self.action = self.tables[active].select(self.state, self.explore, self.rng)
        self.old_state = states

    def status(self) -> dict:
        return {"step": self.last_step, "active_goal": self.task.active, "reached_normal": self.reached["normal"],
                "reached_defect": self.reached["defect"], "reached_other": self.reached["other"],
                "state": self.state, "action": -1 if self.action is None else self.action, "reward": self.reward,
                "phase": self.schedule.phase(max(self.last_step, 0)), "learning_rate": self.rate,
                "exploration": self.explore, "distance": self.referee.distance}


def steering_b(alpha: float, min_b: float, full_angle: float) -> np.ndarray:
    """b of the steering rule: the wheels on the goal's side (alpha < 0: left) slowed in proportion to |alpha|."""
    b = np.ones(len(WHEELS))
    b[LEFT_WHEELS if alpha < 0 else RIGHT_WHEELS] = 1.0 - (1.0 - min_b) * min(1.0, abs(alpha) / full_angle)
    return b
