"""Train H-PPO on HalfFieldFootball-v0 (Half Field Football, pymunk; Fan et al. 2019), evaluate it greedily.

    python examples/train_half_field_football.py [--steps N --seed S --episodes E --out DIR]

Half Field Football (pymunk): one player, no goalie, DASH, TURN and KICK to score; the tree's directions are
periodic (von Mises heads). ``HPPOConfig()`` and the budget of hierac.table.TASKS["half_field_football"]
(3M env steps).

Measured: hierac.table's H-PPO cells train the same way (results/table.md; this script evaluates on other
episode seeds): seeds 0 / 1 / 2 ended at 99.0 / 99.0 / 99.0% greedy and 94.8 / 94.0 / 98.0% sampled
success over 500 episodes (the paper's H-PPO: 95.39%), 5.3-5.6 min of training each, two at a time.
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["half_field_football"], __doc__)
