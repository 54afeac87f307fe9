"""Shared by the env tests: the success rate of a policy over seeded episodes made through gymnasium.make."""

from collections.abc import Callable

import gymnasium as gym
import numpy as np

import hierac_envs  # noqa: F401  (registers the tasks)


def success_rate(env_id: str, policy: Callable[[gym.Env, np.ndarray], object], episodes: int = 200) -> float:
    """Fraction of ``episodes`` (``reset(seed=0..)``, ``action_space.seed(0)``) ending with ``info["success"]``."""
    env = gym.make(env_id)
    env.action_space.seed(0)
    wins = 0
    for seed in range(episodes):
        obs, info = env.reset(seed=seed)
        terminated = truncated = False
        while not (terminated or truncated):
            obs, _, terminated, truncated, info = env.step(policy(env, obs))
        wins += info["success"]
    return wins / episodes
