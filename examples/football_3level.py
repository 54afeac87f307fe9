"""Train H-PPO on the three-level Football3Level-v0 and evaluate it greedily.

    python examples/football_3level.py [--steps N --seed S --episodes E --out DIR]

The tree (action_trees/football_3level.yaml): action -> move {dash(power, direction), turn(direction)} |
ball {kick(power, direction), shoot {left, centre, right}}; the env masks the ball branch while the ball is
not kickable (info["action_masks"]), and hierac never samples a masked option. Seven heads, one critic;
with ``conditioning: parent`` every child head also sees the one-hot of its parent's choice.

Measured on code of commit 96bd461 (1M env steps, greedy over 500 episodes): seeds 0 / 1 / 2 won 92.4 / 98.4 / 97.8%
(mean 96.2%; seed 0 from a fresh clone through examples/quickstart.py, which trains identically; 272 s of
training alone, 400 s for seeds 1 and 2 run two at a time with other jobs). examples/tree_study.py measured
the same settings on code of commit 8d771f9 at 99.0 / 97.6 / 96.8%, and the paper's parallel heads at
98.0 / 93.0 / 95.6%: float-level changes since then reorder the random streams, so per-seed values move.
"""

from _common import train_and_evaluate

from hierac.table import FOOTBALL_HPPO, Task

TASK = Task("hierac_envs/Football3Level-v0", "football_3level.yaml", 1_000_000, FOOTBALL_HPPO, conditioning="parent")

if __name__ == "__main__":
    train_and_evaluate(TASK, __doc__)
