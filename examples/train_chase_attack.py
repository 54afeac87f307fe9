"""Train H-PPO on ChaseAttack-v0 (Chase and Attack, Fan et al. 2019) and evaluate it greedily.

    python examples/train_chase_attack.py [--steps N --seed S --episodes E --out DIR]

Chase and Attack: RUSH(direction) after a fleeing runner and ATTACK(direction) it three times. Settings and
budget: hierac.table.TASKS["chase_attack"] (lr 1e-3, entropy bonus 0.01 on every head, 1M env steps).

Measured: this script trains exactly as hierac.table's H-PPO cells (results/table.md, which evaluate on
other episode seeds): seeds 0 / 1 / 2 ended at 67.8 / 66.4 / 93.4% greedy success over 500 episodes, 93.0%
stochastic on average (the paper's H-PPO: 99.98%), 2.7-4.2 min of training each. HPPOConfig's defaults (lr
3e-4, no entropy bonus) won 2.6% greedy.
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["chase_attack"], __doc__)
