"""Train H-PPO on Moving-v0 (Moving, Fan et al. 2019) and evaluate it greedily.

    python examples/train_moving.py [--steps N --seed S --episodes E --out DIR]

Moving: ACCELERATE(power), TURN(direction) or BRAKE, to stop inside the target area. ``HPPOConfig()`` and
the budget of hierac.table.TASKS["moving"] (2M env steps).

Measured: hierac.table's H-PPO cells train the same way (results/table.md; this script evaluates on other
episode seeds): seeds 0 / 1 / 2 ended at 97.6 / 96.6 / 96.2% greedy and 98.4 / 97.6 / 97.6% sampled success
over 500 episodes (the paper's H-PPO: 90.45%), 2.3-2.4 min of training each, two at a time
(results/README.md, "The paper's table").
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["moving"], __doc__)
