"""The synthetic tasks of the suite: valid gymnasium envs whose one-step episodes a scripted policy always
wins and a random one rarely does."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import hierac
import hierac.synthetic as synthetic
from hierac.tree import load_tree


def _scripted(name: str, obs: np.ndarray):
    """The action that wins the task whose observation is ``obs``."""
    if name == "aim":
        return 0, np.array([obs[0]], np.float32)
    if name == "deep_tree":
        goal, x, y = int(np.argmax(obs[:6])), obs[6], obs[7]
        return [(0, np.zeros(0, np.float32)), (1, (0, np.array([x], np.float32))),
                (1, (1, np.array([x, y], np.float32))), (2, 0), (2, 1), (2, 2)][goal]  # fmt: skip
    distance = obs[2]
    option = int(np.argmin([abs(reach - distance) for reach in synthetic.THROW_RANGES]))
    return option, np.array([math.atan2(obs[1], obs[0])], np.float32)


def _success(name: str, policy, episodes: int = 300) -> float:
    env = gym.make(f"hierac_synthetic/{synthetic.ENVS[name][0]}")
    env.action_space.seed(0)
    wins = 0
    for episode in range(episodes):
        obs, _ = env.reset(seed=episode)
        _, _, terminated, _, info = env.step(policy(name, obs))
        assert terminated
        wins += info["success"]
    return wins / episodes


@pytest.mark.parametrize("name", list(synthetic.ENVS))
def test_synthetic_tasks_are_valid_envs_with_their_trees_space(name):
    env = gym.make(f"hierac_synthetic/{synthetic.ENVS[name][0]}")
    check_env(env.unwrapped, skip_render_check=True)
    assert env.action_space == load_tree(synthetic.TREES[name]).to_space()
    first, second = env.reset(seed=3)[0], env.reset(seed=3)[0]
    np.testing.assert_array_equal(first, second)


@pytest.mark.parametrize("name", list(synthetic.ENVS))
def test_a_scripted_policy_always_wins_and_a_random_one_rarely(name):
    assert _success(name, _scripted) == 1.0
    env = gym.make(f"hierac_synthetic/{synthetic.ENVS[name][0]}")
    env.action_space.seed(0)
    assert _success(name, lambda _, obs: env.action_space.sample()) < 0.2


def test_the_defaults_learn_the_deep_tree_to_its_end():
    """A seeded run of the suite's DeepTree cell (100k steps, ``HPPOConfig()``, seed 1: 100% greedy). With the
    Gaussian std's floor at 0.01 the late entropy penalty sharpened a leaf past where its mean could follow its
    targets, and this seed ended at 82.4% (results/tuning.md)."""
    env = f"hierac_synthetic/{synthetic.ENVS['deep_tree'][0]}"
    agent = hierac.train(load_tree(synthetic.TREES["deep_tree"]), env, total_steps=100_000, seed=1, verbose=0)
    assert agent.evaluate(env, episodes=300, seed=10_001)["success_rate"] >= 0.95
