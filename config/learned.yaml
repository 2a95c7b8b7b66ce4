# H1 as in the paper, but H2 = a continuous policy on b learned in the Gymnasium environment (paradigm c):
# scripts/train_h2.py trained the linear policy shipped with hk_h2 (hk_h2/policies/linear_sides.json) by CMA-ES.
# Swapping H2 is the one line `paradigm: c`; `policy_in: FILE` under /**/hk_h2 runs another trained policy.
/**:
  ros__parameters:
    seed: 1
/**/hk_sim:
  ros__parameters:
    defect_time: 1300.0        # 21.7 min: motor 1 (front right) is inverted, command and encoder
/**/hk_h2:
  ros__parameters:
    paradigm: c
