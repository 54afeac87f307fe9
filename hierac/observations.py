"""Observations beyond a ``Box``: a flat float32 vector from any observation space built of ``Box``,
``Discrete``, ``MultiBinary``, ``MultiDiscrete``, ``Tuple`` and ``Dict``.

The parts are concatenated in the space's order (a ``Dict`` in its key order, which gymnasium sorts):

- ``Box``: its values, flattened;
- ``MultiBinary``: its 0/1 values;
- ``Discrete(n)`` (and each entry of a ``MultiDiscrete``): one-hot over the n values when it is the whole
  observation (a state index, as in Taxi or FrozenLake: its numbers carry no order) or n <= 32 (a category);
  a scaled scalar ``(x - start) / (n - 1)`` in [0, 1] when it is a part of a larger observation with n > 32.
  Such large parts are counters in the wild (Platform's and Goal's ``Discrete(200)`` step counter): a scalar
  keeps their order and costs one input, where a one-hot would cost n inputs, all but one zero, and lose it.
- the key ``"action_mask"`` of a top-level ``Dict`` is not an input: it is a mask (PettingZoo's classic
  envs' convention, read by :mod:`hierac.masks`).

The encoder's plan is plain data (:attr:`ObsEncoder.parts`), saved with an agent so that a loaded agent reads
the same observations. This module knows nothing of torch.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from hierac.errors import ObservationSpaceError

ONE_HOT_MAX = 32  # a Discrete part with more values than this is a scaled scalar (see the module docstring)
MASK_KEY = "action_mask"  # a Dict observation's mask entry (PettingZoo classic)

Part = dict[str, Any]  # {"path": [keys...], "kind": "box" | "one_hot" | "scalar", "size": int, "n": [...], ...}


def plan(space: gym.Space) -> list[Part]:
    """The parts of an observation space, in order (see the module docstring).

    Raises:
        ObservationSpaceError: a part is a Text, Graph, Sequence or OneOf space (no fixed size).
    """
    parts: list[Part] = []
    if isinstance(space, spaces.Dict) and MASK_KEY in space.spaces:
        space = spaces.Dict({k: v for k, v in space.spaces.items() if k != MASK_KEY})
    _plan(space, [], parts, whole=True)
    return parts


def _plan(space: gym.Space, path: list[Any], parts: list[Part], whole: bool) -> None:
    if isinstance(space, spaces.Box):
        parts.append({"path": path, "kind": "box", "size": int(np.prod(space.shape))})
    elif isinstance(space, spaces.MultiBinary):
        parts.append({"path": path, "kind": "box", "size": int(np.prod(space.shape))})
    elif isinstance(space, (spaces.Discrete, spaces.MultiDiscrete)):
        n = np.ravel(space.nvec if isinstance(space, spaces.MultiDiscrete) else space.n).astype(int).tolist()
        start = np.ravel(space.start).astype(int).tolist()
        one_hot = whole or max(n) <= ONE_HOT_MAX
        size = sum(n) if one_hot else len(n)
        parts.append({"path": path, "kind": "one_hot" if one_hot else "scalar", "size": size, "n": n, "start": start})
    elif isinstance(space, spaces.Dict):
        for key, sub in space.spaces.items():
            _plan(sub, [*path, key], parts, whole=False)
    elif isinstance(space, spaces.Tuple):
        for i, sub in enumerate(space.spaces):
            _plan(sub, [*path, i], parts, whole=False)
    else:
        where = "".join(f"[{p!r}]" for p in path) or " (the whole space)"
        raise ObservationSpaceError(
            f"observation{where} is {space!r}: hierac flattens Box, Discrete, MultiBinary, MultiDiscrete, Tuple "
            "and Dict observations; wrap the env in a gymnasium ObservationWrapper that gives one of those"
        )


class ObsEncoder:
    """Flattens raw observations (one, or a vector env's batch) to ``(B, size)`` float32 rows."""

    def __init__(self, parts: list[Part]):
        self.parts = parts
        self.size = sum(part["size"] for part in parts)
        # a single Box: the common case stays a reshape
        self._plain = len(parts) == 1 and parts[0]["kind"] == "box" and not parts[0]["path"]

    @classmethod
    def for_space(cls, space: gym.Space) -> ObsEncoder:
        """The encoder of an env's (single) observation space."""
        return cls(plan(space))

    def __call__(self, obs: Any, batched: bool = True) -> np.ndarray:
        """``(B, size)`` float32 rows of a batch of observations (``batched``) or ``(1, size)`` of one."""
        if self._plain:
            array = np.asarray(obs, dtype=np.float32)
            per_row = array[0].size if batched and array.ndim else array.size
            if per_row != self.size:  # a reshape would still work where the sizes divide: a batch of the wrong rows
                one = array.shape[1:] if batched and array.ndim else array.shape
                raise ValueError(
                    f"an observation of shape {one} ({per_row} values) where {self.size} values are expected"
                    + (f" (in a batch of shape {array.shape})" if batched and len(array) > 1 else "")
                )
            return array.reshape(-1, self.size)
        columns = [self._encode(part, _at(obs, part["path"]), batched) for part in self.parts]
        return np.concatenate(columns, axis=-1)

    @staticmethod
    def _encode(part: Part, value: Any, batched: bool) -> np.ndarray:
        value = np.asarray(value)
        batch = value.shape[0] if batched else 1
        if part["kind"] == "box":
            return value.astype(np.float32).reshape(batch, part["size"])
        values = value.reshape(batch, len(part["n"])).astype(np.int64) - np.asarray(part["start"])
        n = np.asarray(part["n"])
        if part["kind"] == "scalar":
            return (values / np.maximum(n - 1, 1)).astype(np.float32)
        out = np.zeros((batch, part["size"]), dtype=np.float32)
        offsets = np.concatenate([[0], np.cumsum(n)[:-1]])
        np.put_along_axis(out, values + offsets, 1.0, axis=1)
        return out


def _at(obs: Any, path: list[Any]) -> Any:
    for key in path:
        obs = obs[key]
    return obs


def batch_of_one(value: Any, copies: int = 1) -> Any:
    """One observation (or info dict) as a batch of it, ``copies`` rows of the same: arrays get a leading axis,
    dicts and tuples recurse."""
    if isinstance(value, dict):
        return {key: batch_of_one(v, copies) for key, v in value.items()}
    if isinstance(value, tuple):
        return tuple(batch_of_one(v, copies) for v in value)
    row = np.asarray(value)[None]
    return row if copies == 1 else np.repeat(row, copies, 0)
