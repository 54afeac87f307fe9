"""Train H-PPO on the three-level Football3Level-v0 and evaluate it greedily.

    python examples/football_3level.py [--steps N --seed S --episodes E --out DIR]

The tree (action_trees/football_3level.yaml): action -> move {dash(power, direction), turn(direction)} |
ball {kick(power, direction), shoot {left, centre, right}}; the env masks the ball branch while the ball is
not kickable (info["action_masks"]), and hierac never samples a masked option. Seven heads, one critic;
with ``conditioning: parent`` every child head also sees the one-hot of its parent's choice.

It trains with the tree study's settings (hierac.table.FOOTBALL_HPPO, conditioned heads) and, as they were found
with, Gaussian directions (hierac.table.gaussian_angles; the shipped tree's are periodic); examples/quickstart.py
trains the tree as shipped with HPPOConfig(). Its greedy success over 500 episodes, per seed, and the tree study's
cells with the same settings are in results/README.md ("Football3Level-v0").
"""

from _common import train_and_evaluate

from hierac.table import FOOTBALL_HPPO, Task, gaussian_angles

FOOTBALL_TREE = gaussian_angles("football_3level")
TASK = Task("hierac_envs/Football3Level-v0", FOOTBALL_TREE, 1_000_000, FOOTBALL_HPPO, conditioning="parent")

if __name__ == "__main__":
    train_and_evaluate(TASK, __doc__)
