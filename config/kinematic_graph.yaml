# The paper's graph on a robot whose wheels follow their commands exactly (hk_robot.kinematic_robot: what most ROS 2
# drivers' stiff velocity loops and ros2_control's mock hardware give), which speaks only ROS 2's standard
# interfaces (/joint_states, /odom, /clock, a forward command controller's /wheel_velocity_controller/commands),
# and the robot bridge (hk_robot) in the simulator's place. config/kinematic.yaml drives its four wheels as four
# motors, config/kinematic_sides.yaml as two, one per side:
#   .venv/bin/python scripts/run_graph.py --config config/kinematic.yaml --graph config/kinematic_graph.yaml --realtime
#   .venv/bin/python scripts/run_graph.py --config config/kinematic_sides.yaml --graph config/kinematic_graph.yaml --realtime
namespace: /hk
nodes:
  - {name: robot, module: hk_robot.kinematic_robot, params: {real_time_factor: 4.0}}
  - {name: hk_sim, module: hk_robot.node}
  - {name: hk_h2, module: hk_h2.node}
  - {name: hk_pre, module: hk_prepost.pre_node, framework: true}
  - {name: hk_h1, module: hk_h1.node, framework: true}
  - {name: hk_post, module: hk_prepost.post_node, framework: true}
