"""Small synthetic tasks that probe one thing each, for judging a configuration beyond the bundled envs.

Each task is a one-step episode (observe, act once, done), so a run of a few tens of thousands of steps
says whether a configuration can learn what the task needs:

- ``Aim-v0``: one continuous parameter that must land within :data:`TOLERANCE` of a target given in the
  observation (precise parameters: a Gaussian's std must shrink well below its initial value);
- ``DeepTree-v0``: a three-level tree with a parameterless option, a discrete leaf and two continuous
  leaves, one of which the observation asks for (deep trees, every node kind);
- ``Throw-v0``: three throwing options whose direction spans one full turn, each reaching its own distance
  band (periodic angles and a choice that depends on the parameter's target).

Importing this module registers them as ``hierac_synthetic/<Name>-v0``; :data:`TREES` holds each task's
action tree (dicts in the YAML form). The envs use the tree's canonical space, ``tree.to_space()``.
Rewards are 1 on success, else minus the miss (or -1 for a wrong option), so every task has a dense signal.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.envs.registration import register

from hierac.tree import load_tree

TOLERANCE = 0.1  # a parameter hits when it is within this of its target (in the parameter's own units)
PI = math.pi
TREES: dict[str, dict[str, Any]] = {
    "aim": {"name": "aim", "root": {"kind": "discrete", "options": {
        "aim": {"kind": "continuous", "params": {"x": [-1.0, 1.0]}}}}},
    "deep_tree": {"name": "deep_tree", "root": {"kind": "discrete", "options": {
        "wait": None,
        "move": {"kind": "discrete", "options": {
            "left": {"kind": "continuous", "params": {"x": [-1.0, 1.0]}},
            "right": {"kind": "continuous", "params": {"x": [-1.0, 1.0], "y": [0.0, 2.0]}}}},
        "pick": {"kind": "discrete", "options": {"red": None, "green": None, "blue": None}}}}},
    "throw": {"name": "throw", "root": {"kind": "discrete", "options": {
        option: {"kind": "continuous", "params": {"angle": [-PI, PI]}, "periodic": ["angle"]}
        for option in ("roll", "throw", "lob")}}},
}  # fmt: skip
THROW_RANGES = (0.3, 0.6, 0.9)  # roll, throw, lob: the distance at which each option lands
THROW_TOLERANCE = 0.15  # a throw hits when it lands within this of the target


class OneStepEnv(gym.Env):
    """A one-step task: :meth:`_new_task` draws the observation, :meth:`_score` judges the one action."""

    metadata: dict[str, Any] = {"render_modes": []}
    tree_name: str
    obs_size: int

    def __init__(self) -> None:
        self.action_space = load_tree(TREES[self.tree_name]).to_space()
        self.observation_space = gym.spaces.Box(-2.0, 2.0, (self.obs_size,), np.float32)
        self._obs = np.zeros(self.obs_size, dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self._obs = self._new_task().astype(np.float32)
        return self._obs.copy(), {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        reward, success = self._score(action)
        return self._obs.copy(), float(reward), True, False, {"success": bool(success)}

    def _new_task(self) -> np.ndarray:
        raise NotImplementedError

    def _score(self, action: Any) -> tuple[float, bool]:
        raise NotImplementedError


def _miss(value: float, target: float, low: float, high: float) -> float:
    """Distance of the clipped ``value`` from ``target``."""
    return abs(min(max(float(value), low), high) - target)


class AimEnv(OneStepEnv):
    """Aim: observation ``(target,)``, target uniform in [-0.9, 0.9]; success when ``|x - target| < 0.1``."""

    tree_name, obs_size = "aim", 1

    def _new_task(self) -> np.ndarray:
        return self.np_random.uniform(-0.9, 0.9, size=1)

    def _score(self, action: Any) -> tuple[float, bool]:
        miss = _miss(action[1][0], float(self._obs[0]), -1.0, 1.0)
        return (1.0, True) if miss < TOLERANCE else (-miss, False)


class DeepTreeEnv(OneStepEnv):
    """DeepTree: the observation asks for one of six leaves and gives the targets of the continuous ones.

    Observation (8): the one-hot of the asked goal among (wait, left, right, red, green, blue), then the
    target x in [-0.9, 0.9] and the target y in [0.1, 1.9]. Success: the asked path, with every parameter on
    it within 0.1 of its target (left: x; right: x and y).
    """

    tree_name, obs_size = "deep_tree", 8
    PATHS = ((0, None), (1, 0), (1, 1), (2, 0), (2, 1), (2, 2))  # goal -> (root option, sub-option)

    def _new_task(self) -> np.ndarray:
        obs = np.zeros(8)
        obs[self.np_random.integers(6)] = 1.0
        obs[6], obs[7] = self.np_random.uniform(-0.9, 0.9), self.np_random.uniform(0.1, 1.9)
        return obs

    def _score(self, action: Any) -> tuple[float, bool]:
        goal = int(np.argmax(self._obs[:6]))
        option, sub = self.PATHS[goal]
        if int(action[0]) != option:
            return -1.0, False
        if option == 0:
            return 1.0, True
        chosen = int(action[1]) if option == 2 else int(action[1][0])
        if chosen != sub:
            return -1.0, False
        if option == 2:
            return 1.0, True
        params = action[1][1]
        miss = _miss(params[0], float(self._obs[6]), -1.0, 1.0)
        if sub == 1:
            miss = max(miss, _miss(params[1], float(self._obs[7]), 0.0, 2.0))
        return (1.0, True) if miss < TOLERANCE else (-miss, False)


class ThrowEnv(OneStepEnv):
    """Throw: observation ``(cos phi, sin phi, d)`` of a target at bearing phi (uniform over the full turn)
    and distance d (one of the three options' ranges, plus uniform noise within +-0.05). Each option lands
    at its range (0.3, 0.6, 0.9) in the thrown angle; success when it lands within 0.15 of the target.
    """

    tree_name, obs_size = "throw", 3

    def _new_task(self) -> np.ndarray:
        phi = self.np_random.uniform(-PI, PI)
        distance = THROW_RANGES[self.np_random.integers(3)] + self.np_random.uniform(-0.05, 0.05)
        return np.array([math.cos(phi), math.sin(phi), distance])

    def _score(self, action: Any) -> tuple[float, bool]:
        reach, angle = THROW_RANGES[int(action[0])], float(action[1][0])
        miss = math.hypot(reach * math.cos(angle) - self._obs[0] * self._obs[2],
                          reach * math.sin(angle) - self._obs[1] * self._obs[2])  # fmt: skip
        return (1.0, True) if miss < THROW_TOLERANCE else (-miss, False)


ENVS = {"aim": ("Aim-v0", AimEnv), "deep_tree": ("DeepTree-v0", DeepTreeEnv), "throw": ("Throw-v0", ThrowEnv)}
for _name, (_id, _cls) in ENVS.items():
    register(id=f"hierac_synthetic/{_id}", entry_point=f"{__name__}:{_cls.__name__}")
