"""Train H-PPO on CatchingPoint-v0 (Catching Point, Fan et al. 2019) and evaluate it greedily.

    python examples/train_catching_point.py [--steps N --seed S --episodes E --out DIR]

Catching Point: MOVE(direction) a constant 0.1 or CATCH within 0.08, at most 10 tries. ``HPPOConfig()`` and
the budget of hierac.table.TASKS["catching_point"] (1M env steps).

Measured: hierac.table's H-PPO cells train the same way (results/table.md; this script evaluates on other
episode seeds): seeds 0 / 1 / 2 ended at 100% greedy and 100% sampled success over 500 episodes (the paper's
H-PPO: 96.32%), 1.2 min of training each, two at a time.
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["catching_point"], __doc__)
