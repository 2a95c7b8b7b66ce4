"""Facts of the paper's experiment that more than one package needs (docs/experiment.md)."""

# The goals, visited in this order: (-10,-10), (10,10), (10,-10), (-10,10): a diagonal, a side, a diagonal, a side.
PAPER_GOALS = (-10.0, -10.0, 10.0, 10.0, 10.0, -10.0, -10.0, 10.0)
