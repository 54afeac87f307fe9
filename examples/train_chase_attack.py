"""Train H-PPO on ChaseAttack-v0 (Chase and Attack, Fan et al. 2019) and evaluate it greedily.

    python examples/train_chase_attack.py [--steps N --seed S --episodes E --out DIR]

Chase and Attack: RUSH(direction) after a fleeing runner and ATTACK(direction) it three times; the tree marks
both directions periodic (von Mises heads). ``HPPOConfig()`` and the budget of
hierac.table.TASKS["chase_attack"] (1M env steps).

Measured: hierac.table's H-PPO cells train the same way (results/table.md; this script evaluates on other
episode seeds): seeds 0 / 1 / 2 ended at 100% greedy and 100% sampled success over 500 episodes (the paper's
H-PPO: 99.98%), 1.3-1.4 min of training each, two at a time. With Gaussian directions the mean must jump
across the seam at +-pi somewhere, and points the wrong way near the jump (results/tuning.md).
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["chase_attack"], __doc__)
