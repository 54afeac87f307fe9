"""Train H-PPO on HalfFieldFootball-v0 (Half Field Football, pymunk; Fan et al. 2019), evaluate it greedily.

    python examples/train_half_field_football.py [--steps N --seed S --episodes E --out DIR]

Half Field Football (pymunk): DASH, TURN and KICK to score past a goalie. Settings and budget:
hierac.table.TASKS["half_field_football"] (lr 1e-3, entropy bonus 0.001 on every head, 3M env steps).

Measured: this script trains exactly as hierac.table's H-PPO cells (results/table.md, which evaluate on
other episode seeds): seeds 0 / 1 / 2 ended at 96.2 / 95.4 / 0.0% greedy success over 500 episodes (the
paper's H-PPO: 95.39%), 9.6-11.9 min of training each, two runs at a time. Seed 2 never took off (training
success at most 2% in 3M steps); seed 1 only after 1M steps.
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["half_field_football"], __doc__)
