"""Train H-PPO on the three-level Football3Level-v0 and evaluate it greedily.

    python examples/football_3level.py [--steps N --seed S --episodes E --out DIR]

The tree (action_trees/football_3level.yaml): action -> move {dash(power, direction), turn(direction)} |
ball {kick(power, direction), shoot {left, centre, right}}; the env masks the ball branch while the ball is
not kickable (info["action_masks"]), and hierac never samples a masked option. Seven heads, one critic;
with ``conditioning: parent`` every child head also sees the one-hot of its parent's choice.

Measured by examples/tree_study.py (1M env steps, greedy over 500 episodes, code of commit 8d771f9, two runs
at a time on the 2-core machine): with these settings 99.0 / 97.6 / 96.8% on seeds 0 / 1 / 2 (6.0 min of
training per seed); with the paper's parallel heads 98.0 / 93.0 / 95.6%. Training success first reached 90%
after about 200k steps (75 s). Later code gives other per-seed values (float-level changes reorder the
random streams); the comparison is in results/tree_study.md.
"""

from _common import train_and_evaluate

from hierac.table import FOOTBALL_HPPO, Task

TASK = Task("hierac_envs/Football3Level-v0", "football_3level.yaml", 1_000_000, FOOTBALL_HPPO, conditioning="parent")

if __name__ == "__main__":
    train_and_evaluate(TASK, __doc__)
