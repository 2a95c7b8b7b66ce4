# The paper's framework with H1 = DEP (differential extrinsic plasticity, Der and Martius 2015), instead of the
# authors' four 1-D channels. Swapping H1 is the one line `controller: dep`; the rest is the paper's experiment.
/**:
  ros__parameters:
    seed: 1
/**/hk_sim:
  ros__parameters:
    defect_time: 1300.0        # 21.7 min: motor 1 (front right) is inverted, command and encoder
/**/hk_h1:
  ros__parameters:
    controller: dep
