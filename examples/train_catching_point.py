"""Train H-PPO on CatchingPoint-v0 (Catching Point, Fan et al. 2019) and evaluate it greedily.

    python examples/train_catching_point.py [--steps N --seed S --out DIR]

Catching Point: MOVE(direction) a constant 0.1 or CATCH within 0.08, at most 10 tries.
These settings are the ones tuned on Moving (lr 1e-3, entropy 0.01); they are not yet tuned for this
task, and this script has not yet been run to the end: issue 4 tracks reaching the paper's success rate.
"""

from _common import train_and_evaluate

CONFIG = {"learning_rate": 1e-3, "ent_coef": 0.01}  # the rest: hierac.HPPOConfig defaults

if __name__ == "__main__":
    train_and_evaluate(
        "catching_point.yaml", "hierac_envs/CatchingPoint-v0", steps=1_000_000, config=CONFIG, doc=__doc__
    )
