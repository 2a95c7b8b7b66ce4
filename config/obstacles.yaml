# The paper's framework (paradigm p) in the variant arena: the four obstacle boxes of the authors' archived code,
# 3 x 2 x 1 m at (+-10, 0) and 2 x 3 x 1 m at (0, +-10). The paper's arena is open (docs/physics.md, The arena).
# For h or m in this arena add `paradigm: h` (or m, with `learning: false`) under hk_h2, or run
# `scripts/reproduce.py --obstacles`.
/**:
  ros__parameters:
    seed: 1
/**/hk_sim:
  ros__parameters:
    defect_time: 1300.0        # 21.7 min: motor 1 (front right) is inverted, command and encoder
    obstacles_on: true
/**/hk_h2:
  ros__parameters:
    paradigm: p
