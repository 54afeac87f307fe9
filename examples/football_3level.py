"""Train H-PPO on the three-level Football3Level-v0, with conditioned heads, and evaluate it greedily.

    python examples/football_3level.py [--steps N --seed S --episodes E --out DIR]

The tree (action_trees/football_3level.yaml): action -> move {dash(power, direction), turn(direction)} |
ball {kick(power, direction), shoot {left, centre, right}}; the env masks the ball branch while the ball is
not kickable (info["action_masks"]), and hierac never samples a masked option. Seven heads, one critic;
with ``conditioning: parent`` every child head also sees the one-hot of its parent's choice. It trains
``HPPOConfig()``; examples/quickstart.py trains the same tree with its heads in parallel (the paper's).
Seed 0 won 99.6% greedy over 500 episodes with the entropy floor of the defaults before (results/README.md,
"Football3Level-v0").
"""

from _common import train_and_evaluate

from hierac.table import Task

TASK = Task("hierac_envs/Football3Level-v0", "football_3level", 1_000_000, conditioning="parent")

if __name__ == "__main__":
    train_and_evaluate(TASK, __doc__)
