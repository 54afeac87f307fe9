"""Train H-PPO on Moving-v0 (Moving, Fan et al. 2019) and evaluate it greedily.

    python examples/train_moving.py [--steps N --seed S --episodes E --out DIR]

Moving: ACCELERATE(power), TURN(direction) or BRAKE, to stop inside the target area. Settings and budget:
hierac.table.TASKS["moving"] (lr 1e-3, entropy bonus 0.02 on the two Gaussian heads, 1.5M env steps).

Measured: this script trains exactly as hierac.table's H-PPO cells (results/table.md, which evaluate on
other episode seeds): seeds 0 / 1 / 2 ended at 54.0 / 97.2 / 1.0% greedy and 96.6 / 97.4 / 0.4% stochastic
success over 500 episodes (the paper's H-PPO: 90.45%), 3.6-3.9 min of training each, two runs at a time. A
seed either takes off (here between 500k and 1.1M steps) or stays near 0, and the greedy policy can lag the
sampled one far behind (seed 0; a one-off look pointed at the option argmax, which stalls where the policy
mixes its options).
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["moving"], __doc__)
