# The paper's experiment with H1 = Sox, LpzRobots' later homeokinetic controller, steerable by the framework
# (docs/generality.md). Every Sox parameter not listed is its published default (LpzRobots' selforg/controller/
# sox.cpp); the two values set here are measured to be needed: with Sox as published (`controller: sox` alone)
# H2 steers it to no more than a goal or two in the framework.
/**:
  ros__parameters:
    seed: 1
    # The framework's learning hold (hk_pre and hk_post share it): H1 does not learn in the 3 steps after b
    # changes (the wheels take 2 to reach their new rates; Sox learns from the step before): the jumps of x^C
    # while they do are the framework's, not the body's.
    learning_hold: 3
/**/hk_sim:
  ros__parameters:
    defect_time: 1300.0        # 21.7 min: motor 1 (front right) is inverted, command and encoder
/**/hk_h1:
  ros__parameters:
    controller: sox
    # One 1-D Sox per wheel, as the paper wires its own H1. Fully coupled, Sox learns H2's switching of b between
    # the robot's sides as a coupling between them and makes spinning in place its strongest mode.
    coupled: false
