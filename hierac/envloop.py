"""The env loop every algorithm and evaluation share: stepping a vector env, its autoreset mode, the true next
state of each transition, bootstrap inputs, episode statistics and the per-episode callback.

gymnasium's vector envs end episodes in one of two ways (both accepted; envs hierac makes use SAME_STEP):

- ``NEXT_STEP``: the step that ends an episode returns its final observation; the next step resets the env,
  ignores the action and is no transition (``Step.valid`` is False there). The final state's value is the
  value of the next step's observation.
- ``SAME_STEP``: the step that ends an episode resets the env at once and returns the new episode's first
  observation; the final observation and info arrive in ``info["final_obs"]`` and ``info["final_info"]``.
  ``Step.next_obs`` puts the final observation back in place, and ``Step.bootstrap`` marks the time limits
  whose final state needs its own value.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from hierac.masks import METHOD, call_envs, env_has_mask_method, read_masks
from hierac.observations import ObsEncoder
from hierac.spaces import Layout
from hierac.vector import autoreset_mode, check_finite, episode_success

EpisodeCallback = Callable[[dict[str, Any]], None]


class Step(NamedTuple):
    """One step of every env, batch first (N envs)."""

    obs: np.ndarray  # (N, obs_size) float32 rows of what the envs show now (under SAME_STEP, a new episode's first)
    reward: np.ndarray  # (N,)
    terminated: np.ndarray  # (N,) bool
    truncated: np.ndarray  # (N,) bool
    valid: np.ndarray  # (N,) bool: a real transition; False for the reset step a NEXT_STEP env inserts
    final: np.ndarray  # (N,) bool: the episode ended and the env has already reset (SAME_STEP)
    next_obs: np.ndarray  # (N, obs_size) float32: the true next state (the final observation where ``final``)
    info: dict[str, Any]

    @property
    def done(self) -> np.ndarray:
        """(N,) bool: the episode ended at this step."""
        return self.terminated | self.truncated

    @property
    def bootstrap(self) -> np.ndarray:
        """(N,) bool: time limits whose final state (``next_obs``) needs a value of its own; under NEXT_STEP the
        next step's observation is that state, so its value serves."""
        return self.truncated & self.final


class EpisodeStats:
    """Return, length and success of finished episodes: how many, and the last ``window`` of them."""

    def __init__(self, window: int = 100):
        self.returns: deque[float] = deque(maxlen=window)
        self.successes: deque[bool] = deque(maxlen=window)
        self.episodes = 0

    def add(self, episode: dict[str, Any]) -> None:
        self.returns.append(episode["return"])
        if episode["success"] is not None:
            self.successes.append(episode["success"])
        self.episodes += 1

    def summary(self) -> dict[str, float]:
        """Mean return and success rate of the last ``window`` episodes (NaN before any)."""
        mean = lambda values: float(np.mean(values)) if values else math.nan  # noqa: E731
        return {"return_mean": mean(self.returns), "success_rate": mean(self.successes)}


class EnvLoop:
    """Steps a vector env and keeps what every algorithm needs between steps.

    Args:
        envs: the vector env, in ``NEXT_STEP`` or ``SAME_STEP`` autoreset mode.
        name: the env's name for messages.
        layout: the tree's layout, to read action masks (:func:`hierac.masks.read_masks`).
        encode: flattens the env's observations into rows.
        mask_method: also read masks from the envs' ``action_masks()`` method, where they have one.
        on_episode: called with ``{"env", "return", "length", "success", "steps"}`` for each finished episode.
        needs_success: raise at the first episode end if the env does not report ``info["success"]``.
    """

    def __init__(
        self,
        envs: VectorEnv,
        name: str,
        layout: Layout,
        encode: ObsEncoder,
        mask_method: bool = True,
        on_episode: EpisodeCallback | None = None,
        needs_success: bool = False,
    ):
        self.envs, self.name, self.layout, self.encode = envs, name, layout, encode
        self.mask_method = mask_method and env_has_mask_method(envs)
        self.n = envs.num_envs
        self.mode = autoreset_mode(envs)
        self.on_episode = on_episode
        self.needs_success = needs_success
        self.stats = EpisodeStats()
        self.steps = 0  # real transitions so far, over all envs
        self.obs = np.zeros((self.n, 0), dtype=np.float32)
        self.raw_obs: Any = None  # as the envs gave it: a Dict observation may carry a mask
        self.info: dict[str, Any] = {}
        self._prev_done = np.zeros(self.n, dtype=bool)
        self._ret, self._len = np.zeros(self.n), np.zeros(self.n, dtype=int)

    def reset(self, seed: int | None = None) -> np.ndarray:
        """Start new episodes in every env (the running ones are dropped); returns the observations."""
        self.raw_obs, self.info = self.envs.reset(seed=seed)
        self.envs.action_space.seed(seed)
        self.obs = self._checked("observation", self.encode(self.raw_obs))
        self._prev_done[:] = False
        self._ret[:], self._len[:] = 0.0, 0
        return self.obs

    def masks(self) -> np.ndarray | None:
        """(N, n_mask) bool action masks in force now, in every convention the envs give; None if they give none."""
        method = call_envs(self.envs, METHOD) if self.mask_method else None
        return read_masks(self.layout, self.info, self.n, self.steps, self.raw_obs, method)

    def next_masks(self, step: Step) -> np.ndarray | None:
        """(N, n_mask) bool masks of each transition's true next state (``final_info``'s where ``final``);
        called right after :meth:`step`."""
        masks = self.masks()
        if not step.final.any():
            return masks
        final = read_masks(self.layout, step.info.get("final_info", {}), self.n, self.steps)
        if masks is None and final is None:
            return None
        masks = np.ones((self.n, self.layout.n_mask), dtype=bool) if masks is None else masks
        masks[step.final] = True if final is None else final[step.final]
        return masks

    def step(self, actions: Any) -> Step:
        """Step every env with ``actions`` (in the env's format); record the episodes that end."""
        raw_obs, reward, terminated, truncated, info = self.envs.step(actions)
        check_finite("reward", reward, self.name, self.steps)
        obs = self._checked("observation", self.encode(raw_obs))
        done = terminated | truncated
        # a NEXT_STEP vector env spends the step after an episode end on a reset: not a transition
        valid = ~self._prev_done if self.mode == AutoresetMode.NEXT_STEP else np.ones(self.n, dtype=bool)
        final = done if self.mode == AutoresetMode.SAME_STEP else np.zeros(self.n, dtype=bool)
        next_obs = obs
        if final.any():
            next_obs = obs.copy()
            rows = [self.encode(o, batched=False) for o in info["final_obs"][final]]
            next_obs[final] = self._checked("final observation", np.concatenate(rows))
        step = Step(obs, reward, terminated, truncated, valid, final, next_obs, info)
        self._record(step)
        self.obs, self.raw_obs, self.info, self._prev_done = obs, raw_obs, info, done
        self.steps += int(valid.sum())
        return step

    def _checked(self, what: str, rows: np.ndarray) -> np.ndarray:
        check_finite(what, rows, self.name, self.steps)
        return rows

    def _record(self, step: Step) -> None:
        self._ret += step.reward * step.valid
        self._len += step.valid
        ended = step.done & step.valid
        if not ended.any():
            return
        success = episode_success(step.info, ended, self.mode)
        if success is None and self.needs_success:
            raise ValueError(
                f"stop_at_success needs info['success'] at episode ends, but env {self.name!r} did not report it "
                f"when its first episode ended (env {int(np.flatnonzero(ended)[0])}, step {self.steps}); "
                "report it from the env or leave stop_at_success unset"
            )
        for i in np.flatnonzero(ended):
            episode = {
                "env": int(i),
                "return": float(self._ret[i]),
                "length": int(self._len[i]),
                "success": None if success is None else bool(success[i]),
                "steps": self.steps,
            }
            self.stats.add(episode)
            if self.on_episode is not None:
                self.on_episode(episode)
        self._ret[ended], self._len[ended] = 0.0, 0
