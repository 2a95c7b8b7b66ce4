# The paper's experiment with H1 = DEP (differential extrinsic plasticity, Der and Martius 2015), steerable by
# the framework (docs/generality.md). Every DEP parameter not listed is hk_h1.dep's default; the two values set
# here are measured to be needed: with DEP as it is set by default (`controller: dep` alone) the Nimm4 does not
# roll.
/**:
  ros__parameters:
    seed: 1
    # The framework's learning hold (hk_pre and hk_post share it): H1 does not learn in the 3 steps after b
    # changes. The jumps of x^C while the wheels reach their new rates are the framework's, not the body's, and
    # they would be DEP's largest sensor changes.
    learning_hold: 3
/**/hk_sim:
  ros__parameters:
    defect_time: 1300.0        # 21.7 min: motor 1 (front right) is inverted, command and encoder
/**/hk_h1:
  ros__parameters:
    controller: dep
    # The rule correlates the sensors' change now with their change time_dist steps ago. At an odd distance (1, 3)
    # a flip of the wheels every step reinforces itself, and DEP finds it at once; at 2 it does not, and DEP rolls.
    time_dist: 2
