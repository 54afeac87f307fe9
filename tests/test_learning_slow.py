"""Learning on a bundled task: minutes of CPU, so marked slow (``python -m pytest -m slow``), not run in CI."""

from pathlib import Path

import pytest

import hierac
import hierac_envs  # noqa: F401

TREES = Path(__file__).resolve().parent.parent / "action_trees"


@pytest.mark.slow
def test_hppo_learns_the_three_level_football_task():
    """examples/quickstart.py's run (its docstring gives the success rates seen, 92-96% greedy over 500 episodes)."""
    tree = hierac.load_tree(TREES / "football_3level.yaml")
    tree = hierac.load_tree({**tree.to_dict(), "conditioning": "parent"})
    agent = hierac.train(tree, "hierac_envs/Football3Level-v0", total_steps=1_000_000, seed=0, verbose=0,
                         config={"learning_rate": 1e-3, "ent_coef": 0.001})  # fmt: skip
    assert agent.history[-1]["success_rate"] >= 0.9
    assert agent.evaluate("hierac_envs/Football3Level-v0", episodes=200, seed=12_345)["success_rate"] >= 0.85
