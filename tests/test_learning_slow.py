"""Learning on a bundled task: minutes of CPU, so marked slow (``python -m pytest -m slow``), not run in CI."""

from pathlib import Path

import pytest

import hierac
import hierac_envs  # noqa: F401

TREES = Path(__file__).resolve().parent.parent / "action_trees"


@pytest.mark.slow
def test_hppo_learns_the_three_level_football_task():
    """examples/quickstart.py's run, HPPOConfig() (its docstring gives the success rates seen)."""
    tree = hierac.load_tree(TREES / "football_3level.yaml")
    agent = hierac.train(tree, "hierac_envs/Football3Level-v0", total_steps=1_000_000, seed=0, verbose=0)
    assert agent.history[-1]["success_rate"] >= 0.9
    assert agent.evaluate("hierac_envs/Football3Level-v0", episodes=200, seed=12_345)["success_rate"] >= 0.85
