"""Train H-PPO on Moving-v0 (Moving, Fan et al. 2019) and evaluate it greedily.

    python examples/train_moving.py [--steps N --seed S --episodes E --out DIR]

Moving: ACCELERATE(power), TURN(direction) or BRAKE, to stop inside the target area. Settings and budget:
hierac.table.TASKS["moving"] (lr 1e-3, (128, 128) networks, entropy bonus 0.02 on the two Gaussian heads,
annealed to 0, 1.5M env steps).

Measured: this script trains exactly as hierac.table's H-PPO cells (results/table.md, which evaluate on
other episode seeds): seeds 0 / 1 / 2 ended at 93.0 / 83.2 / 93.8% greedy and 97.6 / 97.4 / 97.0% stochastic
success over 500 episodes (the paper's H-PPO: 90.45%), 7.4-8.1 min of training each with three other runs on
the 2 cores. A one-off look at seed 1 found its greedy failures stopped just outside the target, braking
for ever (a deterministic policy has no way out of that state; the sampled one nudges on).
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["moving"], __doc__)
