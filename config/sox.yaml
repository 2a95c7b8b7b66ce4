# The paper's framework with H1 = Sox, LpzRobots' later homeokinetic controller (fully coupled), instead of the
# authors' four 1-D channels. Swapping H1 is the one line `controller: sox`; the rest is the paper's experiment.
/**:
  ros__parameters:
    seed: 1
/**/hk_sim:
  ros__parameters:
    defect_time: 1300.0        # 21.7 min: motor 1 (front right) is inverted, command and encoder
/**/hk_h1:
  ros__parameters:
    controller: sox
