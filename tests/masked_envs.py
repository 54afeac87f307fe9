"""Envs that give action masks in each of the ecosystem's conventions, and fail loudly when a masked option is
taken. Every step a random subset of each discrete part's options is allowed (at least one)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

CONVENTIONS = ("info", "info_lists", "info_flat", "method", "obs", "info_mask")

ACTION_SPACES = {
    "discrete": spaces.Discrete(5),
    "multidiscrete": spaces.MultiDiscrete([3, 4]),
    # a product: two discrete children and a continuous one (names from the Dict's keys: gear, lights, steer)
    "product": spaces.Dict(
        {"gear": spaces.Discrete(3), "lights": spaces.Discrete(2), "steer": spaces.Box(-1.0, 1.0, (1,), np.float32)}
    ),
}
# the discrete parts of each space: (node name of the inferred tree, number of options), in tree order
PARTS = {
    "discrete": [("action", 5)],
    "multidiscrete": [("action_0", 3), ("action_1", 4)],
    "product": [("gear", 3), ("lights", 2)],
}


class MaskedTaskError(AssertionError):
    """The agent took an option that the env had masked."""


class MaskedEnv(gym.Env):
    """Rewards taking the highest allowed option of each discrete part; a masked option raises.

    Args:
        convention: how the env gives its masks, one of :data:`CONVENTIONS`.
        kind: the action space, a key of :data:`ACTION_SPACES`.
    """

    def __init__(self, convention: str = "info", kind: str = "discrete"):
        self.convention, self.kind = convention, kind
        self.action_space = ACTION_SPACES[kind]
        self.parts = PARTS[kind]
        self.n_mask = sum(n for _, n in self.parts)
        state = spaces.Box(0.0, 1.0, (self.n_mask,), np.float32)
        if convention == "obs":
            mask = spaces.MultiBinary(self.n_mask)
            self.observation_space = spaces.Dict({"observation": state, "action_mask": mask})
        else:
            self.observation_space = state
        self.taken = 0  # options taken, all checked

    def _new_mask(self) -> None:
        rows = []
        for _, n in self.parts:
            row = self.np_random.random(n) < 0.5
            row[self.np_random.integers(n)] = True
            rows.append(row)
        self._rows = rows
        self._flat = np.concatenate(rows)

    def _observe(self) -> tuple[object, dict]:
        state = self._flat.astype(np.float32)
        info: dict = {}
        if self.convention == "info":
            info["action_masks"] = {name: row.copy() for (name, _), row in zip(self.parts, self._rows)}
        elif self.convention == "info_lists":  # Python lists, which a vector env keeps as one object per env
            info["action_masks"] = {name: row.tolist() for (name, _), row in zip(self.parts, self._rows)}
        elif self.convention == "info_flat":
            info["action_masks"] = self._flat.copy()
        elif self.convention == "info_mask":
            info["action_mask"] = self._flat.astype(np.int8)
        if self.convention == "obs":
            return {"observation": state, "action_mask": self._flat.astype(np.int8)}, info
        return state, info

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._new_mask()
        return self._observe()

    def _choices(self, action) -> list[int]:
        if self.kind == "discrete":
            return [int(action)]
        if self.kind == "multidiscrete":
            return [int(a) for a in action]
        return [int(action["gear"]), int(action["lights"])]

    def step(self, action):
        reward = 0.0
        for (name, _), row, choice in zip(self.parts, self._rows, self._choices(action)):
            if not row[choice]:
                raise MaskedTaskError(
                    f"{name}: option {choice} was masked ({row.tolist()}), convention {self.convention}"
                )
            reward += float(choice == np.flatnonzero(row).max())
            self.taken += 1
        self._new_mask()
        obs, info = self._observe()
        return obs, reward, False, False, info


class MaskMethodEnv(MaskedEnv):
    """sb3-contrib MaskablePPO's convention: an ``action_masks()`` method."""

    def action_masks(self) -> np.ndarray:
        return self._flat.copy()


def make(convention: str, kind: str = "discrete") -> gym.Env:
    """The env of a convention, behind a TimeLimit of 8 steps: the method must be found through wrappers."""
    cls = MaskMethodEnv if convention == "method" else MaskedEnv
    return gym.wrappers.TimeLimit(cls(convention, kind), max_episode_steps=8)
