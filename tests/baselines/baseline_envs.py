"""Small real gymnasium envs for the baseline tests (beside ``tests/contextual.py``)."""

from __future__ import annotations

import contextual
import gymnasium as gym
import numpy as np
from gymnasium import spaces


class TwoLevelTuple(contextual.TwoLevelConcat):
    """TwoLevelConcat in the gym-platform convention ``Tuple(Discrete(2), Tuple(Box(1), Box(2)))``."""

    def __init__(self):
        super().__init__()
        self.action_space = spaces.Tuple((
            spaces.Discrete(2),
            spaces.Tuple((spaces.Box(-1.0, 1.0, (1,), np.float32),
                          spaces.Box(np.array([0, -2], np.float32), np.array([4, 2], np.float32)))),
        ))  # fmt: skip

    def step(self, action):
        choice, (a, b) = action
        if choice == 0:
            reward, info = self._score(0, abs(float(np.clip(a[0], -1, 1)) - self._value) / 2.0)
        else:
            reward, info = self._score(1, abs(float(np.clip(b[0], 0, 4)) - (2.0 + 2.0 * self._value)) / 4.0)
        return self._obs.copy(), reward, True, False, info


class MaskedTwoLevel(contextual.TwoLevelConcat):
    """TwoLevelConcat whose ``info["action_masks"]`` forbids option 1 at random; choosing it then is an error."""

    def reset(self, *, seed=None, options=None):
        obs, info = super().reset(seed=seed, options=options)
        self._allowed = np.array([True, bool(self.np_random.integers(2))])
        return obs, {**info, "action_masks": {"action": self._allowed.copy()}}

    def step(self, action):
        if not self._allowed[int(action[0])]:
            raise AssertionError(f"masked option {int(action[0])} was chosen")
        obs, reward, terminated, truncated, info = super().step(action)
        return obs, reward, terminated, truncated, {**info, "action_masks": {"action": self._allowed.copy()}}


class Counter(gym.Env):
    """Observation ``[t]``; ends after 3 steps: terminated if ``terminate`` else truncated. Reward 1 per step."""

    def __init__(self, terminate: bool = False):
        self.terminate = terminate
        self.observation_space = spaces.Box(0.0, 10.0, (1,), np.float32)
        self.action_space = spaces.OneOf([spaces.Box(-1.0, 1.0, (1,), np.float32), spaces.Box(0.0, 0.0, (0,))])

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.array([0.0], np.float32), {}

    def step(self, action):
        self.t += 1
        done = self.t == 3
        return np.array([self.t], np.float32), 1.0, done and self.terminate, done and not self.terminate, {}


COUNTER_TREE = """
name: counter
root:
  kind: discrete
  options:
    go: {kind: continuous, params: {x: [-1, 1]}}
    stop: null
"""
