# The paper's graph on a robot the project never simulated: a four-wheeled robot in MuJoCo (package hk_mujoco),
# which speaks only ROS 2's standard interfaces (/joint_states, /odom, /clock, a forward command controller's
# /wheel_velocity_controller/commands), and the robot bridge (hk_robot) in the simulator's place. With your own
# robot, leave the robot's line out (its drivers run beside the graph) and set the bridge's parameters for it.
#   .venv/bin/python scripts/run_graph.py --config config/mujoco.yaml --graph config/mujoco_graph.yaml --realtime
namespace: /hk
nodes:
  - {name: robot, module: hk_mujoco.node, params: {real_time_factor: 4.0}}
  - {name: hk_sim, module: hk_robot.node}
  - {name: hk_h2, module: hk_h2.node}
  - {name: hk_pre, module: hk_prepost.pre_node, framework: true}
  - {name: hk_h1, module: hk_h1.node, framework: true}
  - {name: hk_post, module: hk_prepost.post_node, framework: true}
