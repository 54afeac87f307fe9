"""Train H-PPO on ChaseAttack-v0 (Chase and Attack, Fan et al. 2019) and evaluate it greedily.

    python examples/train_chase_attack.py [--steps N --seed S --episodes E --out DIR]

Chase and Attack: RUSH(direction) after a fleeing runner and ATTACK(direction) it three times. Settings and
budget: hierac.table.TASKS["chase_attack"] (lr 1e-3, entropy bonus 0.01 on every head, annealed to 0, 1M env
steps); the tree marks both directions periodic (von Mises heads).

Measured: this script trains exactly as hierac.table's H-PPO cells (results/table.md, which evaluate on
other episode seeds): seeds 0 / 1 / 2 ended at 100% greedy and 100% stochastic success over 500 episodes
(the paper's H-PPO: 99.98%), 4.9-7.1 min of training each with three other runs on the 2 cores. Without
the annealing: 99.6 / 98.6 / 99.0% greedy. With Gaussian directions and no annealing: 67.8 / 66.4 / 93.4%
greedy; the Gaussian mean must jump across the seam at +-pi somewhere, and points the wrong way near the
jump. With lr 3e-4, no entropy bonus and Gaussian directions: 2.6% greedy (results/tuning.md).
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["chase_attack"], __doc__)
