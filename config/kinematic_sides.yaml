# The kinematic robot (config/kinematic_graph.yaml) as the two-motor body it is as a skid-steer: one motor a side,
# each over its side's two wheels (joint_motors), as a diff_drive_controller's left_wheel_names and
# right_wheel_names group them; H2's actions per side, as config/nimm2.yaml has them:
#   .venv/bin/python scripts/run_graph.py --config config/kinematic_sides.yaml --graph config/kinematic_graph.yaml --realtime
/**:
  ros__parameters:
    seed: 1
/**/hk_sim:
  ros__parameters:
    robot: nimm2                             # two motors: l, r
    use_sim_time: true
    defect_time: 1300.0                      # motor 1, the right side, inverted (command and reading)
    joints: [front_left_wheel_joint, rear_left_wheel_joint, front_right_wheel_joint, rear_right_wheel_joint]
    joint_motors: [l, l, r, r]               # each joint's motor: the same rate to both, their mean read
    max_wheel_rate: 15.0
    command_joints: [front_left_wheel_joint, rear_left_wheel_joint, front_right_wheel_joint, rear_right_wheel_joint]
    pose_topic: /odom
/**/hk_h2:
  ros__parameters:
    paradigm: p
    b_actions: [0.5, 1.0,  1.0, 1.0,  1.0, 0.5]
    motor_actions: [0.3, 0.6,  0.6, 0.6,  0.6, 0.3]
