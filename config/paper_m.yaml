# The paper's experiment, paradigm m (Q-learning over manually defined motor primitives, no H1).
# A ROS 2 parameters file: the graph's nodes read it with --params-file, the batch runner reads the same file.
# Only what differs from the defaults is listed; every run directory holds the complete configuration used.
/**:
  ros__parameters:
    seed: 1
/**/hk_sim:
  ros__parameters:
    defect_time: 1300.0        # 21.7 min: motor 1 (front right) is inverted, command and encoder
/**/hk_h2:
  ros__parameters:
    paradigm: m
