"""Train H-PPO on Moving-v0 (Moving, Fan et al. 2019) and evaluate it greedily.

    python examples/train_moving.py [--steps N --seed S --out DIR]

Moving: ACCELERATE(power), TURN(direction) or BRAKE, to stop inside the target area.
Measured with these settings (seed 0, the tuning run, a loaded 2-core machine): 92.8% greedy success
over 500 episodes after 947k env steps and 453 s; examples/quickstart.py gives the same task a shorter run.
"""

from _common import train_and_evaluate

CONFIG = {"learning_rate": 1e-3, "ent_coef": 0.01}  # the rest: hierac.HPPOConfig defaults

if __name__ == "__main__":
    train_and_evaluate("moving.yaml", "hierac_envs/Moving-v0", steps=1_500_000, config=CONFIG, doc=__doc__)
