"""Train H-PPO on CatchingPoint-v0 (Catching Point, Fan et al. 2019) and evaluate it greedily.

    python examples/train_catching_point.py [--steps N --seed S --episodes E --out DIR]

Catching Point: MOVE(direction) a constant 0.1 or CATCH within 0.08, at most 10 tries. Settings and budget:
hierac.table.TASKS["catching_point"] (lr 1e-3, entropy bonus 0.01 on every head, 1M env steps).

Measured: this script trains exactly as hierac.table's H-PPO cells (results/table.md, which evaluate on
other episode seeds): seeds 0 / 1 / 2 ended at 100.0 / 100.0 / 99.8% greedy success over 500 episodes (the
paper's H-PPO: 96.32%), about 2.5 min of training each, two runs at a time.
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["catching_point"], __doc__)
