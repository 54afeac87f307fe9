"""Train H-PPO on HalfFieldFootball-v0 (Half Field Football (pymunk), Fan et al. 2019) and evaluate it greedily.

    python examples/train_half_field_football.py [--steps N --seed S --out DIR]

Half Field Football (pymunk): DASH, TURN and KICK to score without a goalie.
These settings are the ones tuned on Moving (lr 1e-3, entropy 0.01); they are not yet tuned for this
task, and this script has not yet been run to the end: issue 4 tracks reaching the paper's success rate.
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["half_field_football"], __doc__)
