"""A trained agent: tree, weights, observation statistics and config, so that a saved file is complete."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from hierac.config import HPPOConfig
from hierac.normalization import RunningMeanStd
from hierac.policy import HybridActorCritic, PolicyOutput
from hierac.spaces import CODECS, Codec, make_codec
from hierac.tree import ActionTree, load_tree
from hierac.vector import EnvLike, autoreset_mode, check_finite, env_name, episode_success, make_vector_env

FORMAT = "hierac-agent/1"


def observation_size(space: gym.Space, env: str) -> int:
    """The flat size of a ``Box`` observation space (other spaces: wrap the env in FlattenObservation)."""
    if not isinstance(space, gym.spaces.Box):
        raise TypeError(
            f"env {env!r} has observation space {space!r}; hierac needs a Box: wrap the env in "
            "gymnasium.wrappers.FlattenObservation"
        )
    return int(np.prod(space.shape))


def atomic_save(obj: Any, path: str | Path) -> Path:
    """``torch.save`` to a temporary file in the same folder, then rename: never a half-written file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            torch.save(obj, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
    return path


class Agent:
    """An H-PPO policy with everything needed to act: tree, codec, observation statistics and config.

    Use :meth:`act` in a gymnasium loop (``action = agent.act(obs, info)``), :meth:`evaluate` for statistics,
    :meth:`save` and :func:`load_agent` to keep it.
    """

    def __init__(self, tree: ActionTree, obs_size: int, config: HPPOConfig, codec: str = "oneof"):
        self.tree = tree
        self.config = config
        self.obs_size = obs_size
        self.codec_name = codec
        self.policy = HybridActorCritic(tree, obs_size, config)
        self.obs_rms = RunningMeanStd((obs_size,))
        self.history: list[dict[str, float]] = []  # per-update training metrics, filled by hierac.train
        codec_cls = CODECS[codec]
        self.codec = codec_cls(tree, codec_cls.space_for(tree))

    def codec_for(self, space: gym.Space) -> Codec:
        """The codec for an env's action space; raises TreeSpaceMismatch if the tree does not fit it."""
        return self.codec if space == self.codec.space else make_codec(self.tree, space, type(self.codec))

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """Flatten to (B, obs_size) and apply the frozen observation statistics."""
        obs = np.asarray(obs, dtype=np.float32).reshape(-1, self.obs_size)
        if not self.config.norm_obs:
            return obs
        return self.obs_rms.normalize(obs, self.config.obs_clip)

    @torch.no_grad()
    def policy_step(self, obs: np.ndarray, masks: np.ndarray | None, deterministic: bool) -> PolicyOutput:
        """One batched forward pass on normalised ``obs``."""
        mask_t = None if masks is None else torch.from_numpy(masks)
        return self.policy(torch.from_numpy(obs), mask_t, deterministic=deterministic)

    def act(self, obs: np.ndarray, info: dict[str, Any] | None = None, deterministic: bool = True) -> Any:
        """An action for one observation, in the env's format (the canonical ``OneOf`` unless trained with
        another convention). ``info`` from the env's last ``reset``/``step`` supplies ``action_masks``."""
        given = (info or {}).get("action_masks") or {}
        batched = {"action_masks": {name: np.asarray(value)[None] for name, value in given.items()}}
        out = self.policy_step(self.normalize(obs), self.policy.layout.masks_from_info(batched, 1), deterministic)
        return self.codec.encode(out.discrete[0].numpy(), out.continuous[0].numpy())

    def evaluate(
        self,
        env: EnvLike,
        episodes: int = 100,
        deterministic: bool = True,
        seed: int | None = None,
        n_envs: int | None = None,
        on_step: Callable[[dict[str, Any]], None] | None = None,
    ) -> dict[str, float | None]:
        """Run ``episodes`` whole episodes (greedy by default) and report their statistics.

        Returns:
            ``episodes``, ``success_rate`` (None if the env never reports ``info["success"]``),
            ``mean_return``, ``std_return``, ``mean_length``.
        """
        n_envs = n_envs or min(8, episodes)
        envs, owned = make_vector_env(env, n_envs)
        try:
            return self._evaluate(envs, episodes, deterministic, seed, on_step)
        finally:
            if owned:
                envs.close()

    def _evaluate(self, envs, episodes, deterministic, seed, on_step) -> dict[str, float | None]:
        n = envs.num_envs
        codec = self.codec_for(envs.single_action_space)
        mode = autoreset_mode(envs)
        quota = np.full(n, episodes // n) + (np.arange(n) < episodes % n)  # fixed quota: no bias to short ones
        finished = np.zeros(n, dtype=int)
        ret, length = np.zeros(n), np.zeros(n, dtype=int)
        prev_done = np.zeros(n, dtype=bool)
        returns, lengths, successes = [], [], []
        obs, info = envs.reset(seed=seed)
        step = 0
        while (finished < quota).any():
            check_finite("observation", np.asarray(obs), env_name(envs), step)
            out = self.policy_step(self.normalize(obs), self.policy.layout.masks_from_info(info, n), deterministic)
            obs, reward, terminated, truncated, info = envs.step(
                codec.encode_batch(out.discrete.numpy(), out.continuous.numpy())
            )
            valid = ~prev_done if mode == gym.vector.AutoresetMode.NEXT_STEP else np.ones(n, dtype=bool)
            ret += reward * valid
            length += valid
            done = (terminated | truncated) & valid
            success = episode_success(info, done, mode)
            for i in np.flatnonzero(done & (finished < quota)):
                returns.append(ret[i])
                lengths.append(length[i])
                if success is not None:
                    successes.append(bool(success[i]))
                finished[i] += 1
            ret[done], length[done] = 0.0, 0
            prev_done = terminated | truncated
            step += 1
            if on_step is not None:
                on_step({"obs": obs, "reward": reward, "info": info})
        return {
            "episodes": len(returns),
            "success_rate": float(np.mean(successes)) if successes else None,
            "mean_return": float(np.mean(returns)),
            "std_return": float(np.std(returns)),
            "mean_length": float(np.mean(lengths)),
        }

    def state_dict(self) -> dict[str, Any]:
        """Everything to rebuild the agent, as plain types and tensors (loadable with ``weights_only=True``)."""
        return {
            "format": FORMAT,
            "tree": self.tree.to_dict(),
            "config": self.config.model_dump(mode="json"),
            "codec": self.codec_name,
            "obs_size": self.obs_size,
            "policy": self.policy.state_dict(),
            "obs_rms": {k: torch.as_tensor(v) for k, v in self.obs_rms.state_dict().items()},
        }

    def save(self, path: str | Path) -> Path:
        """Write the agent to ``path`` atomically (a crash never leaves a half-written file)."""
        return atomic_save(self.state_dict(), path)

    @classmethod
    def from_state_dict(cls, state: dict[str, Any]) -> Agent:
        if state.get("format") != FORMAT:
            raise ValueError(f"not a hierac agent file (format {state.get('format')!r}, expected {FORMAT!r})")
        agent = cls(load_tree(state["tree"]), int(state["obs_size"]), HPPOConfig(**state["config"]), state["codec"])
        agent.policy.load_state_dict(state["policy"])
        agent.obs_rms.load_state_dict({k: v.numpy() if torch.is_tensor(v) else v for k, v in state["obs_rms"].items()})
        return agent


def load_agent(path: str | Path) -> Agent:
    """Load an agent saved by :meth:`Agent.save`. Uses ``torch.load(weights_only=True)``: no code runs."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"agent file not found: {path}")
    return Agent.from_state_dict(torch.load(path, weights_only=True, map_location="cpu"))
