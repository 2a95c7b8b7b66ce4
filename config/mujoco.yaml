# The paper's experiment, paradigm p, on the four-wheeled robot in MuJoCo (hk_mujoco) through the robot bridge
# (hk_robot) in the simulator's place; the graph is config/mujoco_graph.yaml:
#   .venv/bin/python scripts/run_graph.py --config config/mujoco.yaml --graph config/mujoco_graph.yaml --realtime
# Under hk_sim: `robot` names the motor layout (nimm4: fl, fr, rl, rr), physics_dt * substeps the control period,
# defect_time / defect_motor the defect, which the bridge applies to the command and the reading; the rest are the
# bridge's parameters (docs/robots.md).
/**:
  ros__parameters:
    seed: 1
/**/hk_sim:
  ros__parameters:
    use_sim_time: true                       # the robot's /clock (MuJoCo's), not the wall clock
    defect_time: 1300.0
    joints: [front_left_wheel_joint, front_right_wheel_joint, rear_left_wheel_joint, rear_right_wheel_joint]
    max_wheel_rate: 15.0                     # rad/s at command 1, as the Nimm4's
    command_interface: forward
    command_topic: /wheel_velocity_controller/commands
    command_joints: [front_left_wheel_joint, rear_left_wheel_joint, front_right_wheel_joint, rear_right_wheel_joint]
    pose_topic: /odom
    pose_frame: odom
/**/hk_h2:
  ros__parameters:
    paradigm: p
