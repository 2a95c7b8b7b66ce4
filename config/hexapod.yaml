# Beyond the paper: the six-legged walker driven by a CPG (docs/hexapod.md), steered by the paper's framework and
# Q-learning. One line picks the body (robot), one the controller; H2 gets actions for the body's two sides, and
# explores less (below). `--paradigm h` runs the CPG alone (b = 1), for comparison.
/**:
  ros__parameters:
    seed: 1
/**/hk_sim:
  ros__parameters:
    robot: hexapod
    defect_time: 1300.0        # 21.7 min: motor 1, the front right leg's swing joint, is inverted (command, sensor)
/**/hk_h1:
  ros__parameters:
    controller: cpg            # the SO(2) oscillator in a tripod gait; it ignores its sensors
/**/hk_h2:
  ros__parameters:
    paradigm: p
    b_actions: [0.25, 1.0,  1.0, 1.0,  1.0, 0.25]  # b_left, b_right of turn left, straight, turn right
    motion_sensor: -1          # a CPG walks forward only: the goal angle is taken from the heading
    # A CPG cannot walk backward, so a wall it walks into holds it; the paper's exploration (0.9, then 0.5)
    # walks it into one in most runs (docs/hexapod.md). Half of it leaves the prior's steering in force.
    exploration: 0.5
    decay_exploration: 0.25
