# The paper's experiment, paradigm p, on the kinematic robot (hk_robot.kinematic_robot, config/kinematic_graph.yaml),
# its four wheels driven as the paper's four motors fl, fr, rl, rr:
#   .venv/bin/python scripts/run_graph.py --config config/kinematic.yaml --graph config/kinematic_graph.yaml --realtime
# Under hk_sim: `robot` names the motor layout, physics_dt * substeps the control period, defect_time /
# defect_motor the defect, which the bridge applies to the command and the reading; the rest are the bridge's
# parameters (docs/robots.md).
/**:
  ros__parameters:
    seed: 1
/**/hk_sim:
  ros__parameters:
    use_sim_time: true                       # the robot's /clock, not the wall clock
    defect_time: 1300.0
    joints: [front_left_wheel_joint, front_right_wheel_joint, rear_left_wheel_joint, rear_right_wheel_joint]
    max_wheel_rate: 15.0                     # rad/s at command 1, as the Nimm4's
    command_joints: [front_left_wheel_joint, rear_left_wheel_joint, front_right_wheel_joint, rear_right_wheel_joint]
    pose_topic: /odom
    pose_frame: odom                         # the default: the frame the goals lie in
/**/hk_h2:
  ros__parameters:
    paradigm: p
