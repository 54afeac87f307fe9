"""Each baseline must learn a one-step contextual task: the right option, and its parameter within 0.1 of its
range (``tests/contextual.py``). Measured on the shared 2-core machine: each reached >= 95.8% greedy success over
500 episodes with seeds 0, 1 and 2 (98-100% with seed 0, used here) in 12-17 s of wall time (17-37 s at a load
average of 6); 90% leaves a margin."""

import contextual
import pytest

import hierac

SMALL = dict(hidden_sizes=(64, 64), learning_starts=500)  # the paper's (256, 256, 128, 64) also learns, slower
CONFIGS = {
    # a grid of 11 values puts a point within half a bin (1/11 of the range) of every target; r is free
    "dqn": dict(SMALL, learning_rate=1e-3, target_update_interval=100, exploration_fraction=0.2,
                grid_sizes={"p": 11, "q": 11, "r": 1}),
    "pdqn": SMALL,
    "mpdqn": SMALL,
    "paddpg": SMALL,
}  # fmt: skip
STEPS = {"dqn": 4000, "pdqn": 3000, "mpdqn": 3000, "paddpg": 3000}


@pytest.mark.parametrize("algo", sorted(CONFIGS))
def test_learns_the_two_level_contextual_task_to_90_percent_greedy_success(algo):
    agent = hierac.train(contextual.TWO_LEVEL_TREE, contextual.TwoLevelConcat, algo=algo, total_steps=STEPS[algo],
                         seed=0, config=CONFIGS[algo], verbose=0)  # fmt: skip
    assert agent.algo == algo
    stats = agent.evaluate(contextual.TwoLevelConcat, episodes=500, seed=1)
    assert stats["episodes"] == 500
    assert stats["success_rate"] >= 0.9, stats
    assert agent.history[-1]["steps"] == STEPS[algo]
