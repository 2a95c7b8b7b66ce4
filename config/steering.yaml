# H1 as in the paper, but H2 = a non-learning steering rule: b from the angle to the active goal (paradigm s).
# Swapping H2 is the one line `paradigm: s`; the rest is the paper's experiment.
/**:
  ros__parameters:
    seed: 1
/**/hk_sim:
  ros__parameters:
    defect_time: 1300.0        # 21.7 min: motor 1 (front right) is inverted, command and encoder
/**/hk_h2:
  ros__parameters:
    paradigm: s
