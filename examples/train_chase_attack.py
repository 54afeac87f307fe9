"""Train H-PPO on ChaseAttack-v0 (Chase and Attack, Fan et al. 2019) and evaluate it greedily.

    python examples/train_chase_attack.py [--steps N --seed S --out DIR]

Chase and Attack: RUSH(direction) after a fleeing runner and ATTACK(direction) it three times.
These settings are the ones tuned on Moving (lr 1e-3, entropy 0.01); they are not yet tuned for this
task, and this script has not yet been run to the end: issue 4 tracks reaching the paper's success rate.
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["chase_attack"], __doc__)
