"""ROS 2 node of H2: the pose, x^R and the active goal (the task topic) of step k -> b_k (the paradigms whose H2
sets b) or the wheel commands (paradigm m: hk_common.paradigms), and its status. Q-tables are loaded from
q_table_in at start and saved to q_table_out at shutdown."""
from __future__ import annotations

import numpy as np

from hk_common.config import ConfigError
from hk_common.dataflow import offsets, reads
from hk_common.joins import make_join
from hk_common.node import HkNode
from hk_common.schedule import PHASES
from hk_common.seeding import derive_rng
from hk_common.spin import spin_node
from hk_common.topics import H2_STATUS, POSE, TASK

from .config import H2Config, H2NodeParams
from .goal_controller import GoalController
from .qlearning import QTableError, load_tables, save_tables

# Entries among a topic's values (which follow its step)
_X = POSE.index("x") - 1
POSE_XY_YAW = slice(_X, _X + 3)
ACTIVE_GOAL = TASK.index("active_goal") - 1
STATUS = H2_STATUS[1:]


class H2Node(HkNode):
    def __init__(self, **kwargs):
        super().__init__("hk_h2", H2Config, H2NodeParams, task=True, **kwargs)
        tables = None
        if self.params.q_table_in:
            try:
                tables = load_tables(self.params.q_table_in, len(self.task.goal_points))
            except QTableError as err:
                raise SystemExit(f"hk_h2: {err}") from None
        try:
            self.h2 = GoalController(self.config, self.task, self.params.motors, self.params.control_dt,
                                     derive_rng(self.params.seed, "h2"), tables)
        except ConfigError as err:
            raise SystemExit(f"{self.get_fully_qualified_name()}: bad parameters: {err}") from None
        self.pub_out = self.publisher(self.h2.kind.h2_output)
        self.pub_status = self.publisher("h2_status")
        self.phase = None                   # the learning phase the log last named
        self.join = make_join(self.params.stepping, len(reads("hk_h2")), self.act, offsets=offsets("hk_h2"))
        for i, topic in enumerate(reads("hk_h2")):          # task, pose, wheel_velocities (hk_common.dataflow)
            self.subscribe(topic, lambda step, v, i=i: self.reject_if(self.join.push(i, step, v)))

    def on_config(self, new_config, changes) -> None:
        self.h2.set_params(changes)

    def act(self, step: int, inputs) -> None:
        task, pose, wheel = inputs
        if pose is None or wheel is None:
            return                  # real time: no pose or wheel reading yet
        try:
            decision = self.h2.step(step, np.asarray(pose[POSE_XY_YAW]), np.asarray(wheel), task[ACTIVE_GOAL])
        except ValueError as err:
            self.reject(str(err))
            return
        self.pub_out.send(step, decision.motors if decision.motors is not None else decision.b)
        status = self.h2.status()
        if status["phase"] != self.phase:
            self.phase = status["phase"]
            self.get_logger().info(f"step {step}: phase {self.phase} (learning rate {status['learning_rate']:g}, "
                                   f"exploration {status['exploration']:g})")
        status["phase"] = PHASES.index(status["phase"])
        self.pub_status.send(step, [status[name] for name in STATUS])

    def close(self) -> None:
        if self.params.q_table_out:
            save_tables(self.params.q_table_out, self.h2.tables)
            self.get_logger().info(f"saved the Q-tables to {self.params.q_table_out}")
        super().close()


NODE = H2Node  # what a composed graph (hk_bringup.container) instantiates


def main(args=None) -> int:
    return spin_node(H2Node, args)


if __name__ == "__main__":
    raise SystemExit(main())
