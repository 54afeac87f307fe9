"""Small contextual tasks for learning tests: one-step episodes where the observation says which action
(path through the tree) and which parameter value win. Real gymnasium envs, in two action-space conventions."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

TOLERANCE = 0.1  # a parameter wins within this distance of its target, in units of the parameter's range


class _ContextualEnv(gym.Env):
    """Observation: one-hot of the winning target, then the target value in [-1, 1]. One step per episode."""

    n_targets: int

    def __init__(self):
        self.observation_space = spaces.Box(-1.0, 1.0, (self.n_targets + 1,), np.float32)
        self._obs = np.zeros(self.n_targets + 1, dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._target = int(self.np_random.integers(self.n_targets))
        self._value = float(self.np_random.uniform(-1.0, 1.0))
        self._obs[:] = 0.0
        self._obs[self._target] = 1.0
        self._obs[-1] = self._value
        return self._obs.copy(), {"success": False}

    def _score(self, target: int, error: float) -> tuple[float, dict]:
        """Reward for choosing ``target`` with a normalised parameter error ``error`` (0 if parameterless)."""
        if target != self._target:
            return -1.0, {"success": False}
        success = error < TOLERANCE
        return (1.0 if success else -error), {"success": success}


class TwoLevelConcat(_ContextualEnv):
    """Two-level, gym-hybrid convention ``Tuple(Discrete(2), Box(3))``: a(p in [-1, 1]), b(q in [0, 4], r in [-2, 2]).

    Target 0 wins with a and p = v; target 1 with b and q = 2 + 2v (r is free)."""

    n_targets = 2

    def __init__(self):
        super().__init__()
        self.action_space = spaces.Tuple(
            (spaces.Discrete(2), spaces.Box(np.array([-1, 0, -2], np.float32), np.array([1, 4, 2], np.float32)))
        )

    def step(self, action):
        choice, params = action
        params = np.clip(params, self.action_space[1].low, self.action_space[1].high)
        if choice == 0:
            reward, info = self._score(0, abs(params[0] - self._value) / 2.0)
        else:
            reward, info = self._score(1, abs(params[1] - (2.0 + 2.0 * self._value)) / 4.0)
        return self._obs.copy(), reward, True, False, info


class ThreeLevelOneOf(_ContextualEnv):
    """Three-level, canonical nested ``OneOf``::

        action: {move: {left: (p in [-1, 1]), right: (q in [0, 10])}, wait: null, pick: {x, y, z}}

    Targets: 0 move.left with p = v; 1 move.right with q = 5 + 5v; 2 wait; 3 pick.y."""

    n_targets = 4

    def __init__(self):
        super().__init__()
        move = spaces.OneOf([spaces.Box(-1.0, 1.0, (1,), np.float32), spaces.Box(0.0, 10.0, (1,), np.float32)])
        self.action_space = spaces.OneOf([move, spaces.Box(0.0, 0.0, (0,), np.float32), spaces.Discrete(3)])

    def step(self, action):
        choice, sub = action
        if choice == 0:
            side, value = sub
            if side == 0:
                reward, info = self._score(0, abs(float(np.clip(value[0], -1, 1)) - self._value) / 2.0)
            else:
                reward, info = self._score(1, abs(float(np.clip(value[0], 0, 10)) - (5 + 5 * self._value)) / 10.0)
        elif choice == 1:
            reward, info = self._score(2, 0.0)
        else:
            reward, info = self._score(3 if sub == 1 else -1, 0.0)
        return self._obs.copy(), reward, True, False, info


TWO_LEVEL_TREE = """
name: two_level
root:
  kind: discrete
  options:
    a: {kind: continuous, params: {p: [-1, 1]}}
    b: {kind: continuous, params: {q: [0, 4], r: [-2, 2]}}
"""

THREE_LEVEL_TREE = """
name: three_level
root:
  kind: discrete
  options:
    move:
      kind: discrete
      options:
        left: {kind: continuous, params: {p: [-1, 1]}}
        right: {kind: continuous, params: {q: [0, 10]}}
    wait: null
    pick: {kind: discrete, options: {x: null, y: null, z: null}}
"""


class AimAtBearing(gym.Env):
    """Observation (cos b, sin b) of a bearing b uniform on the circle; the action is one angle in [-pi, pi],
    reward cos(angle - b), success within 0.2 rad. One step per episode. The best angle turns once round as b
    does, so a policy whose mean cannot wrap must jump somewhere."""

    observation_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
    action_space = spaces.Box(-np.pi, np.pi, (1,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._bearing = float(self.np_random.uniform(-np.pi, np.pi))
        return np.array([np.cos(self._bearing), np.sin(self._bearing)], np.float32), {"success": False}

    def step(self, action):
        error = float(action[0]) - self._bearing
        obs = np.array([np.cos(self._bearing), np.sin(self._bearing)], np.float32)
        return obs, float(np.cos(error)), True, False, {"success": bool(np.cos(error) > np.cos(0.2))}


class TurnAround(gym.Env):
    """A relative turn in [-pi, pi] that should turn the agent round: reward -cos(angle), success within 0.3
    rad of +-pi. One step per episode; the observation is noise. Both bounds are the same best turn, so a
    Gaussian wide enough to land its samples on either wins as its sampled policy while its mean, the greedy
    turn, lies between them (a full turn not marked periodic, where a periodic head has no bounds)."""

    observation_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
    action_space = spaces.Box(-np.pi, np.pi, (1,), np.float32)
    tree = {"name": "turn", "root": {"kind": "continuous", "params": {"angle": [-np.pi, np.pi]},
                                     "not_periodic": ["angle"]}}  # fmt: skip

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._obs = self.np_random.uniform(-1.0, 1.0, 2).astype(np.float32)
        return self._obs, {"success": False}

    def step(self, action):
        reward = -np.cos(np.clip(float(action[0]), -np.pi, np.pi))
        return self._obs, float(reward), True, False, {"success": bool(reward > np.cos(0.3))}


def aim_tree(periodic: bool) -> dict:
    """The tree of :class:`AimAtBearing`: one continuous root, its angle periodic or not."""
    root = {"kind": "continuous", "params": {"angle": [-np.pi, np.pi]}}
    return {"name": "aim", "root": {**root, "periodic": ["angle"]} if periodic else root}
