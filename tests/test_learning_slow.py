"""Learning on a bundled task: minutes of CPU, so marked slow (``python -m pytest -m slow``), not run in CI."""

from pathlib import Path

import pytest

import hierac
import hierac_envs  # noqa: F401

TREES = Path(__file__).resolve().parent.parent / "action_trees"


@pytest.mark.slow
def test_hppo_learns_moving():
    """examples/quickstart.py's run: measured 873k steps, then 76.0% greedy success over 200 episodes."""
    agent = hierac.train(TREES / "moving.yaml", "hierac_envs/Moving-v0", total_steps=1_500_000, seed=0,
                         config={"learning_rate": 1e-3, "ent_coef": 0.01}, stop_at_success=0.9, verbose=0)  # fmt: skip
    assert agent.history[-1]["success_rate"] >= 0.9
    assert agent.evaluate("hierac_envs/Moving-v0", episodes=200, seed=12_345)["success_rate"] >= 0.7
