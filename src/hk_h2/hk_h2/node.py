"""ROS 2 node of H2: pose and x^R of step k -> b_k (paradigms p, h) or the wheel commands (paradigm m), and its
status. Q-tables are loaded from q_table_in at start and saved to q_table_out at shutdown."""
from __future__ import annotations

import numpy as np

from hk_common.joins import make_join
from hk_common.node import HkNode
from hk_common.seeding import derive_rng
from hk_common.spin import spin_node
from hk_common.topics import TOPICS

from .goal_controller import GoalController, H2Config
from .qlearning import QTableError, load_tables, save_tables
from .schedule import PHASES, SCHEDULE_KEYS

# x, y, yaw among the pose topic's values (which follow its step)
_X = TOPICS["pose"].index("x") - 1
POSE_XY_YAW = slice(_X, _X + 3)
FIXED = ("paradigm", "goals", "b_actions", "motor_actions", "tick_steps", "learning", *SCHEDULE_KEYS)


class H2Node(HkNode):
    def __init__(self, **kwargs):
        super().__init__("hk_h2", H2Config, extra={
            "control_dt": (0.1, "length of one control step in s (the simulator's physics_dt * substeps)"),
            "q_table_in": ("", "Q-table file to start from (empty: the diagonal prior)"),
            "q_table_out": ("", "where to save the Q-tables at shutdown (empty: not saved)"),
        }, fixed=FIXED + ("control_dt", "q_table_in", "q_table_out"), **kwargs)
        tables = None
        if self.extra["q_table_in"]:
            try:
                tables = load_tables(self.extra["q_table_in"], len(self.config.goals) // 2)
            except QTableError as err:
                raise SystemExit(f"hk_h2: {err}") from None
        self.h2 = GoalController(self.config, self.extra["control_dt"], derive_rng(self.extra["seed"], "h2"),
                                 tables)
        self.paradigm = self.config.paradigm
        self.pub_out = self.publisher("motor_commands" if self.paradigm == "m" else "b")
        self.pub_status = self.publisher("h2_status")
        self.join = make_join(self.extra["stepping"], 2, self.act)
        self.subscribe("pose", lambda step, v: self.reject_if(self.join.push(0, step, v)))
        self.subscribe("wheel_velocities", lambda step, v: self.reject_if(self.join.push(1, step, v)))

    def on_config(self, new_config, changes) -> None:
        self.h2.set_params(changes)

    def act(self, step: int, inputs) -> None:
        pose, wheel = inputs
        if wheel is None:
            return                  # real time: no wheel reading yet
        try:
            decision = self.h2.step(step, np.asarray(pose[POSE_XY_YAW]), np.asarray(wheel))
        except ValueError as err:
            self.reject(str(err))
            return
        if self.paradigm == "m":
            self.pub_out.send(step, decision.motors)
        else:
            self.pub_out.send(step, decision.b)
        st = self.h2.status()
        self.pub_status.send(step, [
            st["active_goal"], st["reached_normal"], st["reached_defect"], st["reached_other"], st["state"],
            st["action"], st["reward"], PHASES.index(st["phase"]), st["learning_rate"], st["exploration"],
            st["distance"]])

    def close(self) -> None:
        if self.extra["q_table_out"]:
            save_tables(self.extra["q_table_out"], self.h2.tables)


NODE = H2Node  # what a composed graph (hk_bringup.container) instantiates


def main(args=None) -> int:
    return spin_node(H2Node, args)


if __name__ == "__main__":
    raise SystemExit(main())
