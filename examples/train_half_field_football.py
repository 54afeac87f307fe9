"""Train H-PPO on HalfFieldFootball-v0 (Half Field Football, pymunk; Fan et al. 2019), evaluate it greedily.

    python examples/train_half_field_football.py [--steps N --seed S --episodes E --out DIR]

Half Field Football (pymunk): one player, no goalie, DASH, TURN and KICK to score. Settings and budget:
hierac.table.TASKS["half_field_football"] (lr 1e-3, entropy bonus 0.01 on every head, annealed to 0, 3M env
steps).

Measured: this script trains exactly as hierac.table's H-PPO cells (results/table.md, which evaluate on
other episode seeds): seeds 0 / 1 / 2 ended at 97.0 / 97.4 / 98.0% greedy and 94.6 / 97.2 / 97.0% stochastic
success over 500 episodes (the paper's H-PPO: 95.39%), 25.5-26.0 min of training each, three at a time beside
other runs on 2 cores.
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["half_field_football"], __doc__)
