# The paper's experiment, paradigm m (manually predefined motor primitives, no H1).
# As in the authors' code (docs/experiment.md, "The other paradigms"): the active goal's state picks the primitive
# directly (goal left -> left, in front -> straight, right -> right), which is the greedy choice under the diagonal
# prior with learning off. `learning: true` would Q-learn over the primitives instead, with the schedule of p.
# A ROS 2 parameters file: the graph's nodes read it with --params-file, the batch runner reads the same file.
/**:
  ros__parameters:
    seed: 1
/**/hk_sim:
  ros__parameters:
    defect_time: 1300.0        # 21.7 min: motor 1 (front right) is inverted, command and encoder
/**/hk_h2:
  ros__parameters:
    paradigm: m
    learning: false
