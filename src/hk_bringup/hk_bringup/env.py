"""The framework as a Gymnasium environment: an agent of any kind in H2's place, steering the self-organizing body
through b. Imports no rclpy. It lives beside the batch runner, not in hk_h2: it wires every core, and hk_h2
depends on hk_common alone.

    import gymnasium as gym, hk_bringup.env
    env = gym.make("hk/GoalEnv-v0", window="defect", action="sides")

The specification is GoalEnv's docstring.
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
    """## Description

    The paper's robot (or the body the configuration names) in the square arena with its four goals in serial
    order. H1 drives the body through the pre-/post-processing framework exactly as in the batch runner
    (hk_bringup.batch.Run); the agent takes H2's place and sets b. One step is one H2 decision: ``tick_steps``
    control steps of the H2 configuration (0.2 s, as the paper's H2 ticks).

    ## Arguments

    ``config`` (an ExperimentConfig, a parameters file, or None for the paper's), ``action``, ``reward`` and
    ``window`` (below). ``reset(seed=s)`` makes the run of configuration seed s (the noise, H1's start): the same
    seed gives the same episode.

    ## Action Space

    - ``sides`` (default): Box(b_low, b_high, (2,), float64): b_left, b_right, shared by every motor of a side;
    - ``wheels``: Box(b_low, b_high, (motors,), float64): one b per motor;
    - ``discrete``: Discrete(3): the paper's actions turn left, straight, turn right (H2's b_actions).

    b_low and b_high are the H2 configuration's (0.5, 1.0). An action outside its space, of the wrong shape or not
    finite raises ValueError (nothing is clipped silently).

    ## Observation Space

    Box((2 + motors,), float64), as hk_h2.policy.observation gives it to the graph's learned H2 (paradigm c):

    | index | observation | range |
    |---|---|---|
    | 0 | the paper's goal angle (to the active goal, from the direction of motion) / 180 | [-1, 1] |
    | 1 | the distance to the active goal, m | [0, inf) |
    | 2 ... | the wheel sensors x^R, one per motor | (-inf, inf) |

    ## Rewards

    - ``paper`` (default): the paper's reward of the active goal's angle (hk_h2.task.angle_reward): +1 when the
      goal was and is within reward_on_target degrees (3), -1 when it drifts further off beyond reward_drift (6),
      else 0;
    - ``progress``: the metres gained during the step towards the goal that was active when it began.

    ## Starting State

    Reset builds the world anew and runs the H1-only minute with b = 1; the first observation is of the step that
    ends it (step 600 on the paper's schedule).

    ## Episode End

    Never terminated; truncated at the end of the window (``window``):

    - ``normal`` (default): one of the paper's test windows (600 s) right after the H1-only minute;
    - ``defect``: the same window with one motor inverted (the configuration's defect_motor) from its start. The
      defect acts from the first step after reset: ``info["defect"]`` is false after reset and true from there on;
    - ``run``: the configuration's whole schedule from the end of the H1-only minute, with its learning, tests
      and defect time as they are.

    ## Info

    After reset and every step: ``step`` (control steps since the world was built), ``pose`` (x, y in m, yaw in
    rad), ``wheel`` (x^R), ``active_goal`` (its index), ``reached`` (a dict: goals reached in the ``normal``
    test, the ``defect`` test and ``other`` times, counted by the task's referee, hk_common.task, as in the
    graph), ``defect`` (whether the defect is in force).
    """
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
