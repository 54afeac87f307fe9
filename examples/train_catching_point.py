"""Train H-PPO on CatchingPoint-v0 (Catching Point, Fan et al. 2019) and evaluate it greedily.

    python examples/train_catching_point.py [--steps N --seed S --out DIR]

Catching Point: MOVE(direction) a constant 0.1 or CATCH within 0.08, at most 10 tries.
Measured (seed 0, shared 2-core machine): stopped at 90% training success after 135k env steps and 30 s;
greedy success 62.8% over 500 episodes. A tuning run with the same settings that trained on to 96.32%
training success reached 99.0% greedy after 164k steps (36 s): the early-stop threshold matters here.
"""

from _common import train_and_evaluate

from hierac.table import TASKS

if __name__ == "__main__":
    train_and_evaluate(TASKS["catching_point"], __doc__)
