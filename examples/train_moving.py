"""Train H-PPO on Moving-v0 (Moving, Fan et al. 2019) and evaluate it greedily.

    python examples/train_moving.py [--steps N --seed S --episodes E --out DIR]

Moving: ACCELERATE(power), TURN(direction) or BRAKE, to stop inside the target area. Settings and budget:
hierac.table.TASKS["moving"] (lr 1e-3, (128, 128) networks, an entropy bonus of 0.02 on the two Gaussian
heads and 0.01 on the option head, annealed, then from half the run a penalty of 0.02 on the option head's
entropy, which sharpens it; 1.5M env steps).

Measured: hierac.table's H-PPO cells with these settings (results/table.md; this script trains the same way
and evaluates on other episode seeds) ended at 93.8 / 91.4 / 93.4% greedy and 99.0 / 98.0 / 97.2%
stochastic success over 500 episodes on seeds 0 / 1 / 2 (the paper's H-PPO: 90.45%), 4.5-4.6 min of
training each, two at a time.
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["moving"], __doc__)
