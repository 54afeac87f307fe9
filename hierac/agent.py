"""A trained agent: tree, weights, observation statistics and config, so that a saved file is complete."""

from __future__ import annotations

import os
import pickle
import tempfile
from collections.abc import Callable
from collections.abc import Set as AbstractSet
from pathlib import Path
from typing import Any, ClassVar, TypeVar

import gymnasium as gym
import numpy as np
import torch
from pydantic import BaseModel

from hierac import arguments
from hierac.config import HPPOConfig, saved_config
from hierac.envloop import EnvLoop
from hierac.errors import NonFiniteError
from hierac.masks import INFO_KEYS, read_masks
from hierac.nn import torch_threads
from hierac.normalization import RunningMeanStd
from hierac.observations import ObsEncoder, batch_of_one
from hierac.policy import HybridActorCritic
from hierac.spaces import Codec, Layout, codec_class, make_codec
from hierac.tree import ActionTree, load_tree
from hierac.vector import EnvLike, env_name, make_vector_env

FORMAT = "hierac-agent/1"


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


AgentT = TypeVar("AgentT", bound="BaseAgent")


class BaseAgent:
    """What every trained agent shares (H-PPO and the baselines): a tree, the codec of the convention it was
    trained with, :meth:`act`, :meth:`evaluate`, :meth:`save` and loading through :func:`load_agent`.

    Subclasses set ``algo`` and ``config_cls``, implement :meth:`_act_rows`, and extend :meth:`state_dict` and
    :meth:`_load_state` with their own weights; registering in :data:`AGENTS` makes them loadable.
    """

    algo: ClassVar[str]
    config_cls: ClassVar[type[BaseModel]]

    def __init__(self, tree: ActionTree, obs_size: int, config: BaseModel, codec: str = "oneof"):
        self.tree = tree
        self.obs_size = obs_size
        self.config: Any = config  # a config_cls: every algorithm's config has norm_obs and obs_clip
        self.obs_rms = RunningMeanStd((obs_size,))
        self.codec_name = codec
        self.layout = Layout(tree)
        self.history: list[dict[str, float]] = []  # per-update training metrics, filled by the trainer
        self.rng = np.random.default_rng()  # stochastic actions; trainers seed it
        codec_cls = codec_class(codec)
        self.codec = codec_cls(tree, codec_cls.space_for(tree))
        # raw observations -> (B, obs_size) rows; a Box by default, the env's own once trained or loaded
        self.observations = ObsEncoder([{"path": [], "kind": "box", "size": obs_size}])

    def codec_for(self, space: gym.Space) -> Codec:
        """The codec for an env's action space; raises TreeSpaceMismatch if the tree does not fit it."""
        return self.codec if space == self.codec.space else make_codec(self.tree, space, type(self.codec))

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """Flatten to (B, obs_size) and apply the observation statistics (if ``config.norm_obs``)."""
        obs = np.asarray(obs, dtype=np.float32).reshape(-1, self.obs_size)
        return self.obs_rms.normalize(obs, self.config.obs_clip) if self.config.norm_obs else obs

    def _act_rows(
        self, obs: np.ndarray, masks: np.ndarray | None, deterministic: bool, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """Flat action rows for flat observation rows ``obs`` (B, obs_size) under flat ``masks`` (B, n_mask),
        sampling from ``rng``."""
        raise NotImplementedError

    def act_batch(
        self, obs: Any, info: dict[str, Any] | None = None, deterministic: bool = True
    ) -> tuple[np.ndarray, np.ndarray]:
        """Flat action rows ``(discrete (B, n_discrete), continuous (B, n_continuous))`` for a batch of raw ``obs``.

        ``info`` is a vector env's info, read for masks as :meth:`act` reads one env's: each mask holds one row
        per observation (``info["action_masks"][node]`` of shape ``(B, k)``).
        """
        rows = self.observations(obs)
        if not np.isfinite(rows).all():
            bad = np.argwhere(~np.isfinite(rows))[:5].tolist()
            raise NonFiniteError(f"the observation to act on is not finite (at [row, value] {bad}): NaN or inf")
        masks = read_masks(self.layout, info or {}, len(rows), obs=obs)
        return self._act_rows(rows, masks, deterministic, self.rng)

    def act(self, obs: Any, info: dict[str, Any] | None = None, deterministic: bool = True) -> Any:
        """An action for one observation, in the env's format (the canonical space of the tree unless trained
        with another convention). ``info`` from the env's last ``reset``/``step`` supplies masks
        (``info["action_masks"]``, per node or flat; ``info["action_mask"]``); a Dict observation's
        ``"action_mask"`` masks too (see :mod:`hierac.masks`). For an env's ``action_masks()`` method, pass
        ``info={"action_masks": env.action_masks()}``."""
        batched_info = {key: batch_of_one(value) for key, value in (info or {}).items() if key in INFO_KEYS}
        discrete, continuous = self.act_batch(batch_of_one(obs), batched_info, deterministic)
        return self.codec.encode(discrete[0], continuous[0])

    def evaluate(
        self,
        env: EnvLike,
        episodes: int = 100,
        deterministic: bool | AbstractSet[str] = True,
        seed: int | None = None,
        n_envs: int | None = None,
        on_step: Callable[[dict[str, Any]], None] | None = None,
    ) -> dict[str, float | None]:
        """Run ``episodes`` whole episodes (greedy by default) and report their statistics.

        ``deterministic`` may also be a set of node names, for agents with a head per node (H-PPO): the mode at
        those nodes, samples at the others. Which node's greedy choice costs the greedy policy its success is
        then one evaluation per node (``benchmarks/greedy_failures.py --by-node``).

        ``seed`` seeds the envs' first reset and, for stochastic acting, a sampling stream of the evaluation's
        own: the agent's ``rng`` is left as it is. Without a seed, stochastic acting draws from the agent's ``rng``.

        Returns:
            ``episodes``, ``success_rate`` (None if the env never reports ``info["success"]``),
            ``mean_return``, ``std_return``, ``mean_length``.
        """
        episodes, seed = arguments.count("episodes", episodes), arguments.seed("seed", seed)
        if not isinstance(deterministic, bool):
            self._check_modes(deterministic)
        if n_envs is None:  # an env instance without a spec cannot be copied: evaluate on it alone
            n_envs = 1 if isinstance(env, gym.Env) and env.spec is None else min(8, episodes)
        n_envs = arguments.count("n_envs", n_envs)
        envs, owned = make_vector_env(env, n_envs)
        rng = self.rng if seed is None else np.random.default_rng(seed)
        try:
            with torch_threads(1):
                return self._evaluate(envs, episodes, deterministic, seed, rng, on_step)
        finally:
            if owned:
                envs.close()

    def _check_modes(self, nodes: AbstractSet[str]) -> None:
        """Refuses per-node modes: this agent acts greedily or not as a whole."""
        raise TypeError(f"{self.algo} acts greedily or not as a whole: deterministic must be True or False, "
                        f"got {set(nodes)!r}")  # fmt: skip

    def _evaluate(self, envs, episodes, deterministic, seed, rng, on_step) -> dict[str, float | None]:
        codec = self.codec_for(envs.single_action_space)
        n = envs.num_envs
        quota = np.full(n, episodes // n) + (np.arange(n) < episodes % n)  # fixed quota: no bias to short ones
        finished = np.zeros(n, dtype=int)
        results: list[dict[str, Any]] = []

        def count(episode: dict[str, Any]) -> None:
            if finished[episode["env"]] < quota[episode["env"]]:
                results.append(episode)
                finished[episode["env"]] += 1

        loop = EnvLoop(envs, env_name(envs), self.layout, self.observations, on_episode=count)
        loop.reset(seed)
        while (finished < quota).any():
            discrete, continuous = self._act_rows(loop.obs, loop.masks(), deterministic, rng)
            step = loop.step(codec.encode_batch(discrete, continuous))
            if on_step is not None:
                on_step({"obs": step.obs, "reward": step.reward, "info": step.info})
        returns = [episode["return"] for episode in results]
        successes = [episode["success"] for episode in results if episode["success"] is not None]
        return {
            "episodes": len(results),
            "success_rate": float(np.mean(successes)) if successes else None,
            "mean_return": float(np.mean(returns)),
            "std_return": float(np.std(returns)),
            "mean_length": float(np.mean([episode["length"] for episode in results])),
        }

    def state_dict(self) -> dict[str, Any]:
        """Everything to rebuild the agent, as plain types and tensors (loadable with ``weights_only=True``)."""
        return {
            "format": FORMAT,
            "algo": self.algo,
            "tree": self.tree.to_dict(),
            "codec": self.codec_name,
            "obs_size": self.obs_size,
            "observations": self.observations.parts,
            "config": self.config.model_dump(mode="json"),
            "obs_rms": {k: torch.as_tensor(v) for k, v in self.obs_rms.state_dict().items()},
        }

    def save(self, path: str | Path) -> Path:
        """Write the agent to ``path`` atomically (a crash never leaves a half-written file)."""
        return atomic_save(self.state_dict(), path)

    def _load_state(self, state: dict[str, Any]) -> None:
        """Load the subclass's own weights from a :meth:`state_dict`."""
        raise NotImplementedError

    @classmethod
    def from_state_dict(cls: type[AgentT], state: dict[str, Any]) -> AgentT:
        """The agent a :meth:`state_dict` describes."""
        fields = saved_config(state["config"]) if cls.config_cls is HPPOConfig else state["config"]
        config = cls.config_cls(**fields)
        agent = cls(load_tree(state["tree"]), int(state["obs_size"]), config, state["codec"])
        agent._load_state(state)
        agent.obs_rms.load_state_dict(state["obs_rms"])  # its arrays read the saved tensors
        return agent


AGENTS: dict[str, type[BaseAgent]] = {}


def register_agent(cls: type[BaseAgent]) -> type[BaseAgent]:
    """Class decorator: make agents of ``cls.algo`` loadable by :func:`load_agent`."""
    AGENTS[cls.algo] = cls
    return cls


@register_agent
class Agent(BaseAgent):
    """An H-PPO policy: the hybrid actor-critic, observation statistics and config."""

    algo = "hppo"
    config_cls = HPPOConfig

    def __init__(self, tree: ActionTree, obs_size: int, config: HPPOConfig, codec: str = "oneof"):
        super().__init__(tree, obs_size, config, codec)
        self.policy = HybridActorCritic(tree, obs_size, config)
        # made once: it works on views of the weights, which optimiser steps and load_state_dict update in place
        self.actor = self.policy.actor()

    def _act_rows(self, obs, masks, deterministic, rng):
        return self.actor(self.normalize(obs), masks, deterministic, rng)

    def _check_modes(self, nodes: AbstractSet[str]) -> None:
        if unknown := sorted(set(nodes) - {info.name for info in self.layout.nodes}):
            raise ValueError(f"deterministic names node(s) {unknown} that {self.tree.name!r} does not have; its "
                             f"nodes are {[info.name for info in self.layout.nodes]}")  # fmt: skip

    def state_dict(self) -> dict[str, Any]:
        return {**super().state_dict(), "policy": self.policy.state_dict()}

    def _load_state(self, state: dict[str, Any]) -> None:
        self.policy.load_state_dict(state["policy"])


def load_state(path: str | Path, fmt: str, what: str) -> dict[str, Any]:
    """The dict of ``format`` ``fmt`` saved at ``path`` by hierac, read with ``torch.load(weights_only=True)``
    (no code runs).

    Raises:
        FileNotFoundError: no file at ``path``.
        ValueError: the file is not a ``what`` (not a torch file, or another format), naming the file.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{what} not found: {path}")
    try:
        state = torch.load(path, weights_only=True, map_location="cpu")
    # what torch.load raises on other files: text (KeyError), empty (EOFError), other pickles (UnpicklingError),
    # other zip archives (RuntimeError)
    except (pickle.UnpicklingError, RuntimeError, EOFError, KeyError, ValueError) as exc:
        reason = str(exc).strip().splitlines()[0][:200] if str(exc).strip() else type(exc).__name__
        raise ValueError(f"{path} is not a {what}: torch cannot read it ({reason})") from None
    found = state.get("format") if isinstance(state, dict) else type(state).__name__
    if found != fmt:
        raise ValueError(f"{path} is not a {what}: expected format {fmt!r}, found {found!r}")
    return state


def load_agent(path: str | Path) -> BaseAgent:
    """Load an agent saved by :meth:`BaseAgent.save` (H-PPO's :class:`Agent` or a baseline's).
    Uses ``torch.load(weights_only=True)``: no code runs.

    Raises:
        FileNotFoundError: no file at ``path``.
        ValueError: the file is not a hierac agent file, or a damaged one, naming the file.
    """
    state = load_state(path, FORMAT, "hierac agent file")
    if state.get("algo") not in AGENTS:
        raise ValueError(f"{path} holds an agent of unknown algorithm {state.get('algo')!r}; known: {sorted(AGENTS)}")
    try:
        agent = AGENTS[state["algo"]].from_state_dict(state)
    except (KeyError, TypeError, RuntimeError) as exc:  # a missing entry, or weights of other shapes
        raise ValueError(f"{path} is a damaged hierac agent file: {type(exc).__name__}: {exc}") from None
    if "observations" in state:  # files written before observations beyond a Box read a Box
        agent.observations = ObsEncoder(state["observations"])
    return agent
