"""Train H-PPO on the three-level Football3Level-v0 and evaluate it greedily.

    python examples/football_3level.py [--steps N --seed S --out DIR]

The tree (action_trees/football_3level.yaml): action -> move {dash(power, direction), turn(direction)} |
ball {kick(power, direction), shoot {left, centre, right}}; the env masks the ball branch while the ball is
not kickable (info["action_masks"]), and hierac never samples a masked option. Seven heads, one critic.
These settings are the ones tuned on Moving; this script has not yet been run to the end: issue 5 tracks
reaching 95% and comparing with the two-level HalfFieldFootball-v0.
"""

from _common import train_and_evaluate

CONFIG = {"learning_rate": 1e-3, "ent_coef": 0.01}  # the rest: hierac.HPPOConfig defaults

if __name__ == "__main__":
    train_and_evaluate("football_3level.yaml", "hierac_envs/Football3Level-v0", steps=3_000_000, config=CONFIG,
                       doc=__doc__)  # fmt: skip
