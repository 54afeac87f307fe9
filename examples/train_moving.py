"""Train H-PPO on Moving-v0 (Moving, Fan et al. 2019) and evaluate it greedily.

    python examples/train_moving.py [--steps N --seed S --out DIR]

Moving: ACCELERATE(power), TURN(direction) or BRAKE, to stop inside the target area.
Measured with these settings (seed 0, the tuning run, a loaded 2-core machine): 92.8% greedy success
over 500 episodes after 947k env steps and 453 s; examples/quickstart.py gives the same task a shorter run.
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["moving"], __doc__)
