"""A uniform replay buffer of fixed capacity: preallocated numpy rings, written and sampled in batches."""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import torch


class Batch(NamedTuple):
    """A sample of transitions (s, a, r, s'), batch first."""

    obs: torch.Tensor  # (B, obs_size) normalised with the agent's current statistics
    discrete: torch.Tensor  # (B,) int64: the stored discrete action (DQN: grid action; others: root option)
    continuous: torch.Tensor  # (B, m) float32: the stored continuous action (P-DQN: params; PA-DDPG: scores+params)
    rewards: torch.Tensor  # (B,)
    next_obs: torch.Tensor  # (B, obs_size): the true next state (the final observation at an episode end)
    terminated: torch.Tensor  # (B,) float: 1 where s' is terminal (no bootstrap); truncation bootstraps
    next_masks: torch.Tensor  # (B, n_options) bool: the root's options allowed in s'


class ReplayBuffer:
    """Transitions in a ring of ``capacity`` rows; raw observations, normalised when sampled."""

    def __init__(self, capacity: int, obs_size: int, continuous_size: int, n_options: int):
        self.capacity = capacity
        self.obs = np.zeros((capacity, obs_size), dtype=np.float32)
        self.next_obs = np.zeros((capacity, obs_size), dtype=np.float32)
        self.discrete = np.zeros(capacity, dtype=np.int64)
        self.continuous = np.zeros((capacity, continuous_size), dtype=np.float32)
        self.rewards = np.zeros(capacity, dtype=np.float32)
        self.terminated = np.zeros(capacity, dtype=np.float32)
        self.next_masks = np.ones((capacity, n_options), dtype=bool)
        self.pos = 0  # next row to write
        self.size = 0

    def __len__(self) -> int:
        return self.size

    def add(self, obs, discrete, continuous, rewards, next_obs, terminated, next_masks) -> None:
        """Append a batch of transitions (one per row), overwriting the oldest once full."""
        n = len(obs)
        rows = (self.pos + np.arange(n)) % self.capacity
        self.obs[rows], self.next_obs[rows] = obs, next_obs
        self.discrete[rows], self.continuous[rows] = discrete, continuous
        self.rewards[rows], self.terminated[rows], self.next_masks[rows] = rewards, terminated, next_masks
        self.pos = (self.pos + n) % self.capacity
        self.size = min(self.size + n, self.capacity)

    def sample(self, batch_size: int, rng: np.random.Generator, normalize: Callable[[np.ndarray], np.ndarray]) -> Batch:
        """``batch_size`` transitions drawn uniformly with replacement."""
        rows = rng.integers(0, self.size, batch_size)
        t = torch.from_numpy
        return Batch(
            obs=t(normalize(self.obs[rows])),
            discrete=t(self.discrete[rows]),
            continuous=t(self.continuous[rows]),
            rewards=t(self.rewards[rows]),
            next_obs=t(normalize(self.next_obs[rows])),
            terminated=t(self.terminated[rows]),
            next_masks=t(self.next_masks[rows]),
        )
