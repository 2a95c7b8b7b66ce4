# Beyond the paper: the two-wheeled Nimm2 (docs/nimm2.md) with the paper's H1, framework and Q-learning. One line
# picks the body; H2's actions are the paper's b per side (b_left, b_right of turn left, straight, turn right) and
# its primitives (paradigm m) the paper's commands per side. `--paradigm h` runs H1 alone.
/**:
  ros__parameters:
    seed: 1
/**/hk_sim:
  ros__parameters:
    robot: nimm2
    defect_time: 1300.0        # 21.7 min: motor 1, the right wheel, is inverted (command and encoder)
/**/hk_h2:
  ros__parameters:
    paradigm: p
    b_actions: [0.5, 1.0,  1.0, 1.0,  1.0, 0.5]
    motor_actions: [0.3, 0.6,  0.6, 0.6,  0.6, 0.3]
