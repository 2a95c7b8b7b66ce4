"""The framework as a Gymnasium environment: an agent of any kind in H2's place, steering the self-organizing body
through b. Imports no rclpy.

    import gymnasium as gym, hk_bringup.env
    env = gym.make("hk/GoalEnv-v0", window="defect", action="sides")

One step is one H2 decision: ``tick_steps`` control steps (0.2 s, as the paper's H2 ticks), in which the
simulator, the pre-/post-processing and H1 run exactly as in the batch runner (hk_bringup.batch.Run) with the
agent's b in place of H2's. It lives beside the batch runner, not in hk_h2: it wires every core, and hk_h2
depends on hk_common alone.

- observation: hk_h2.policy.observation: the paper's goal angle / 180, the distance to the active goal in m, the
  wheel sensors x^R; the same as the graph's learned H2 (paradigm c) sees.
- action: ``sides`` (b_left, b_right), ``wheels`` (one b per motor), both Boxes in [b_low, b_high] of the H2
  configuration; or ``discrete``, the paper's three actions (H2's b_actions). An action outside its space, of the
  wrong shape or not finite raises ValueError (nothing is clipped silently).
- reward: ``paper``, the paper's reward of the active goal's angle (hk_h2.task.angle_reward), or ``progress``, the
  metres gained towards the goal that was active when the decision was taken.
- episode (``window``): ``normal`` or ``defect``, one of the paper's test windows (600 s by default) after the
  H1-only minute, with the defect (when chosen) in force from the window's start; or ``run``, the configuration's
  whole schedule from the end of the H1-only minute, with its learning, tests and defect time as they are. Reset
  runs the H1-only minute with b = 1. Goals are counted by the task's referee (hk_common.task), as in the graph:
  ``info["reached"]``.
- ``reset(seed=s)`` makes the run of configuration seed s: the same seed gives the same episode.
"""
from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from hk_h2.goal_controller import action_b, side_b
from hk_h2.policy import observation
from hk_h2.task import angle_reward, goal_in_robot_frame, motion_angle, motion_direction

from .batch import Run
from .params import ExperimentConfig, load_experiment

ACTIONS = ("sides", "wheels", "discrete")
REWARDS = ("paper", "progress")
WINDOWS = ("normal", "defect", "run")


def episode_config(cfg: ExperimentConfig, window: str, seed: int) -> ExperimentConfig:
    """The configuration of one episode: for a test window, the H1-only minute and then that window at once
    (the defect, if chosen, from its start); for ``run``, the configuration itself. Always the framework (p)."""
    t = cfg.task
    if window == "run":
        return cfg.with_changes(seed=seed, h2={"paradigm": "p"})
    start, length = t.h1_only_end, t.test_normal_end - t.test_normal_start
    end = start + length
    normal = (start, end) if window == "normal" else (start, start)
    task = {"constant_end": start, "decay_end": start, "test_normal_start": normal[0],
            "test_normal_end": normal[1], "test_defect_start": normal[1],
            "test_defect_end": end}
    return cfg.with_changes(seed=seed, task=task, h2={"paradigm": "p"},
                            sim={"defect_time": start if window == "defect" else -1.0})


class GoalEnv(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self, config: ExperimentConfig | str | Path | None = None, action: str = "sides",
                 reward: str = "paper", window: str = "normal"):
        for name, value, choices in (("action", action, ACTIONS), ("reward", reward, REWARDS),
                                     ("window", window, WINDOWS)):
            if value not in choices:
                raise ValueError(f"GoalEnv: {name} must be one of {choices}, got {value!r}")
        if not isinstance(config, ExperimentConfig):          # a parameters file, or the defaults: the paper's
            config = load_experiment(config)
        self.cfg, self.action_kind, self.reward_kind, self.window = config, action, reward, window
        self.motors = config.motors
        h2 = config.h2
        self.tick = h2.tick_steps
        self.b_actions = action_b(h2.b_actions, self.motors)
        n = {"sides": 2, "wheels": len(self.motors)}.get(action)
        self.action_space = (spaces.Discrete(3) if action == "discrete" else
                             spaces.Box(h2.b_low, h2.b_high, shape=(n,), dtype=np.float64))
        wheels = len(self.motors)
        self.observation_space = spaces.Box(
            low=np.array([-1.0, 0.0] + [-np.inf] * wheels), high=np.array([1.0, np.inf] + [np.inf] * wheels),
            dtype=np.float64)
        self.run: Run | None = None
        self.goals = np.reshape(config.task.goals, (-1, 2))
        self.end = 0
        self.old_alpha = np.zeros(len(self.goals))

    # -- gymnasium ---------------------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        episode_seed = seed if seed is not None else int(self.np_random.integers(2 ** 31 - 1))
        self.close()
        cfg = episode_config(self.cfg, self.window, episode_seed)
        self.run = Run(cfg)
        start = self.run.h2.schedule.start
        ones = np.ones(len(self.motors))
        while self.run.obs.step < start:                 # the H1-only minute: b = 1
            self.run.step(ones)
        self.end = cfg.steps
        self.old_alpha = self._alphas()
        return self._observation(), self._info()

    def step(self, action):
        if self.run is None:
            raise RuntimeError("GoalEnv: call reset() before step()")
        if self.run.obs.step >= self.end:
            raise RuntimeError("GoalEnv: the episode is over; call reset()")
        b = self.b_of(action)
        goal = self.goals[self.run.referee.active]
        before = self._distance(goal)
        for _ in range(self.tick):
            self.run.step(b)
        alphas = self._alphas()
        active = self.run.referee.active
        if self.reward_kind == "paper":
            h2 = self.cfg.h2
            reward = angle_reward(alphas[active], self.old_alpha[active], h2.reward_on_target, h2.reward_drift)
        else:
            reward = before - self._distance(goal)
        self.old_alpha = alphas
        truncated = self.run.obs.step >= self.end
        return self._observation(), float(reward), False, truncated, self._info()

    def close(self) -> None:
        if self.run is not None:
            self.run.close()
            self.run = None

    # -- helpers -----------------------------------------------------------------------------------------------
    def b_of(self, action) -> np.ndarray:
        """b per motor for an action of this env's space; ValueError for one outside it."""
        if self.action_kind == "discrete":
            if not (np.ndim(action) == 0 and float(action) == int(action) and 0 <= int(action) < 3):
                raise ValueError(f"GoalEnv: a discrete action is 0, 1 or 2 (left, straight, right), got {action!r}")
            return self.b_actions[int(action)].copy()
        a = np.asarray(action, dtype=float)
        space = self.action_space
        if a.shape != space.shape:
            raise ValueError(f"GoalEnv: the action must have shape {space.shape} ({self.action_kind}), "
                             f"got {a.shape}")
        if not np.all(np.isfinite(a)) or np.any(a < space.low) or np.any(a > space.high):
            raise ValueError(f"GoalEnv: b must lie in [{space.low[0]:g}, {space.high[0]:g}], got {a.tolist()}")
        return side_b(a, self.motors) if self.action_kind == "sides" else a.copy()

    def _observation(self) -> np.ndarray:
        obs = self.run.obs
        return observation(obs.pose, obs.wheel, self.goals[self.run.referee.active], self.cfg.h2.motion_sensor)

    def _alphas(self) -> np.ndarray:
        obs = self.run.obs
        direction = motion_direction(obs.wheel, self.cfg.h2.motion_sensor)
        return np.array([motion_angle(*goal_in_robot_frame(obs.pose, g), direction) for g in self.goals])

    def _distance(self, goal) -> float:
        x, y, _ = self.run.obs.pose
        return float(np.hypot(goal[0] - x, goal[1] - y))

    def _info(self) -> dict:
        obs = self.run.obs
        return {"step": obs.step, "pose": tuple(obs.pose), "wheel": tuple(obs.wheel),
                "active_goal": self.run.referee.active, "reached": dict(self.run.referee.reached),
                "defect": obs.defect}


gym.register("hk/GoalEnv-v0", entry_point=GoalEnv)
