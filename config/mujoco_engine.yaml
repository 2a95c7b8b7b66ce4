# The paper's experiment, paradigm p, with the Nimm4 simulated in MuJoCo (hk_sim's engine key; docs/engines.md):
# its model from the body's own dimensions and masses, ODE's force-dependent slip made with MuJoCo's means
# (contact: slip; contact: mujoco is MuJoCo's own friction). Deterministic as on pybullet: the graph and the batch
# runner give the same trajectory, bit for bit.
#   .venv/bin/python scripts/run_graph.py --config config/mujoco_engine.yaml
/**:
  ros__parameters:
    seed: 1
/**/hk_sim:
  ros__parameters:
    engine: mujoco
    contact: slip
    defect_time: 1300.0        # 21.7 min: motor 1 (front right) is inverted (command and encoder)
/**/hk_h2:
  ros__parameters:
    paradigm: p
