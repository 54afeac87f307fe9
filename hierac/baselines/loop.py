"""The off-policy training loop every baseline shares: envs, epsilon-greedy steps, replay, updates, metrics.

It treats episode ends as :mod:`hierac.train` does: a SAME_STEP vector env's final observation (and its
``final_info`` masks) is the next state of the last transition; a NEXT_STEP env's reset step is no transition;
time limits bootstrap from the final observation, terminations do not. Only :class:`Learner.update` and the
agent's acting differ between algorithms.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch
from gymnasium.vector import AutoresetMode

from hierac.baselines.config import BaselineConfig
from hierac.baselines.core import BaselineAgent, Learner
from hierac.baselines.replay import ReplayBuffer
from hierac.config import load_config
from hierac.masks import METHOD, env_has_mask_method, read_masks
from hierac.progress import Progress
from hierac.spaces import Codec
from hierac.tree import ActionTree
from hierac.vector import EnvLike, autoreset_mode, check_finite, episode_success, setup

UpdateCallback = Callable[[dict[str, float]], bool | None]


class EpisodeStats:
    """Return and success of finished training episodes, fed one vector step at a time: the count, and the
    mean return and success rate of the last ``window`` (NaN before any)."""

    def __init__(self, n_envs: int, mode: AutoresetMode, window: int = 100):
        self.mode = mode
        self.returns: deque[float] = deque(maxlen=window)
        self.successes: deque[bool] = deque(maxlen=window)
        self.episodes = 0
        self._ret = np.zeros(n_envs)

    def record(self, reward: np.ndarray, ended: np.ndarray, valid: np.ndarray, info: dict[str, Any]) -> None:
        """Add one step's rewards (where ``valid``) and close the episodes that ``ended``."""
        self._ret += reward * valid
        if ended.any():
            success = episode_success(info, ended, self.mode)
            self.returns.extend(self._ret[ended].tolist())
            if success is not None:
                self.successes.extend(success[ended].tolist())
            self.episodes += int(ended.sum())
            self._ret[ended] = 0.0

    def summary(self) -> dict[str, float]:
        mean = lambda values: float(np.mean(values)) if values else math.nan  # noqa: E731
        return {"episodes": self.episodes, "return_mean": mean(self.returns), "success_rate": mean(self.successes)}


class OffPolicyTrainer:
    """One baseline run: a vector env, an agent and its learner, a replay buffer. :func:`make_train` builds the
    ``BASELINES`` entry around it."""

    def __init__(
        self,
        agent_cls: type[BaselineAgent],
        learner_cls: type[Learner],
        tree: ActionTree | dict | str | Path | None,
        env: EnvLike,
        *,
        seed: int | None = None,
        config: BaselineConfig | dict | str | Path | None = None,
        codec: str | type[Codec] | None = None,
    ):
        self.config = cfg = load_config(config, agent_cls.config_cls)
        ready = setup(tree, env, cfg.n_envs, "sync", codec)  # a mismatch stops here
        self.envs, self._owns_envs, self.tree, self.codec, obs_size, self.env_name, observations = ready
        try:
            if seed is not None:
                torch.manual_seed(seed)
            self.agent = agent_cls(self.tree, obs_size, cfg, self.codec.name)  # a deeper tree stops here
            self.agent.observations = observations
            self.agent.codec = self.codec  # act() answers in the env's own format
        except Exception:
            self.close()
            raise
        self.learner = learner_cls(self.agent, cfg)
        self.rng = self.agent.rng = np.random.default_rng(seed)
        self.n = self.envs.num_envs
        self.mode = autoreset_mode(self.envs)
        self.layout = self.agent.layout
        self.buffer = ReplayBuffer(cfg.buffer_size, obs_size, self.agent.continuous_size, self.agent.n_options)
        self.stats = EpisodeStats(self.n, self.mode)
        self.steps = 0
        self._prev_done = np.zeros(self.n, dtype=bool)
        self._diagnostics: dict[str, list[float]] = {key: [] for key in learner_cls.diagnostics}
        self.mask_method = env_has_mask_method(self.envs)
        self.raw_obs, self.info = self.envs.reset(seed=seed)  # raw: a Dict observation may carry the mask
        self.envs.action_space.seed(seed)
        self.obs = self._checked("observation", self.raw_obs)

    def close(self) -> None:
        if self._owns_envs:
            self.envs.close()

    def _checked(self, what: str, obs: Any) -> np.ndarray:
        obs = self.agent.observations(obs)
        check_finite(what, obs, self.env_name, self.steps)
        return obs

    def epsilon(self, total_steps: int) -> float:
        """Linear decay from ``epsilon_start`` to ``epsilon_end`` over ``exploration_fraction * total_steps``."""
        cfg = self.config
        decay_steps = cfg.exploration_fraction * total_steps
        frac = min(1.0, self.steps / decay_steps) if decay_steps > 0 else 1.0
        return cfg.epsilon_start + frac * (cfg.epsilon_end - cfg.epsilon_start)

    def step(self, epsilon: float) -> None:
        """One epsilon-greedy step of every env; its transitions go to the replay buffer."""
        if self.config.norm_obs:
            self.agent.obs_rms.update(self.obs)
        masks = self._masks()
        discrete, continuous = self.agent.explore(self.agent.normalize(self.obs), masks, epsilon, self.rng)
        actions = self.codec.encode_batch(*self.agent.to_rows(discrete, continuous))
        self.raw_obs, reward, terminated, truncated, self.info = self.envs.step(actions)
        check_finite("reward", reward, self.env_name, self.steps)
        next_obs = self._checked("observation", self.raw_obs)
        done = terminated | truncated
        # a NEXT_STEP vector env spends the step after an episode end on a reset: not a transition
        valid = ~self._prev_done if self.mode == AutoresetMode.NEXT_STEP else np.ones(self.n, dtype=bool)
        real_next, next_masks = self._next_states(next_obs, done)
        self.buffer.add(self.obs[valid], discrete[valid], continuous[valid], reward[valid], real_next[valid],
                        terminated[valid], next_masks[valid])  # fmt: skip
        self.stats.record(reward, done & valid, valid, self.info)
        self.obs, self._prev_done = next_obs, done
        self.steps += int(valid.sum())

    def _next_states(self, next_obs: np.ndarray, done: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The true next state of each env's transition, and the root options allowed there."""
        masks = self._masks()
        masks = np.ones((self.n, self.agent.n_options), dtype=bool) if masks is None else masks
        if self.mode != AutoresetMode.SAME_STEP or not done.any():
            return next_obs, masks
        # SAME_STEP: next_obs already starts the new episode; the episode's last state is in the infos
        real_next = next_obs.copy()
        real_next[done] = self._checked_final(self.info["final_obs"][done])
        final_masks = read_masks(self.layout, self.info.get("final_info", {}), self.n, self.steps)
        masks[done] = True if final_masks is None else final_masks[done]
        return real_next, masks

    def _masks(self) -> np.ndarray | None:
        """The action masks in force, in every convention the envs give (:func:`hierac.masks.read_masks`)."""
        method = self.envs.call(METHOD) if self.mask_method else None
        return read_masks(self.layout, self.info, self.n, self.steps, self.raw_obs, method)

    def _checked_final(self, final_obs: np.ndarray) -> np.ndarray:
        final = np.concatenate([self.agent.observations(o, batched=False) for o in final_obs])
        check_finite("final observation", final, self.env_name, self.steps)
        return final

    def learn(self) -> None:
        """The gradient steps due: one per ``train_freq`` env steps after ``learning_starts``."""
        cfg = self.config
        due = (self.steps - cfg.learning_starts) // cfg.train_freq - self.learner.n_updates
        for _ in range(max(0, due) if len(self.buffer) else 0):
            batch = self.buffer.sample(cfg.batch_size, self.rng, self.agent.normalize)
            for key, value in self.learner.update(batch).items():
                self._diagnostics[key].append(value)

    def metrics(self, start: float, epsilon: float) -> dict[str, float]:
        """One history row: progress, the last 100 episodes, and the mean diagnostics since the last row."""
        elapsed = time.perf_counter() - start
        row = {
            "steps": self.steps, "time": elapsed, "sps": self.steps / max(elapsed, 1e-9),
            "updates": self.learner.n_updates, "epsilon": epsilon, **self.stats.summary(),
        }  # fmt: skip
        for key, values in self._diagnostics.items():
            row[key] = float(np.mean(values)) if values else math.nan
            values.clear()
        return row

    def run(self, total_steps: int, verbose: int = 1, on_update: UpdateCallback | None = None) -> BaselineAgent:
        """Step, store and learn until ``total_steps`` env steps; a history row every ``log_interval`` steps."""
        cfg = self.config
        previous_threads = torch.get_num_threads()
        torch.set_num_threads(cfg.torch_threads)
        progress = Progress(total_steps, verbose)
        start = time.perf_counter()
        next_row = cfg.log_interval
        try:
            while self.steps < total_steps:
                epsilon = self.epsilon(total_steps)
                self.step(epsilon)
                self.learn()
                if self.steps >= next_row or self.steps >= total_steps:
                    next_row = (self.steps // cfg.log_interval + 1) * cfg.log_interval
                    metrics = self.metrics(start, epsilon)
                    self.agent.history.append(metrics)
                    progress.update(metrics)
                    if on_update is not None and on_update(metrics) is False:
                        break
        finally:
            progress.close()
            torch.set_num_threads(previous_threads)
        return self.agent


def make_train(agent_cls: type[BaselineAgent], learner_cls: type[Learner]) -> Callable[..., BaselineAgent]:
    """The ``BASELINES`` entry of one algorithm: :func:`hierac.train`'s signature, less ``algo``."""

    def train(
        tree: ActionTree | dict | str | Path | None,
        env: EnvLike,
        *,
        total_steps: int,
        seed: int | None = None,
        config: BaselineConfig | dict | str | Path | None = None,
        codec: str | type[Codec] | None = None,
        verbose: int = 1,
        on_update: UpdateCallback | None = None,
    ) -> BaselineAgent:
        trainer = OffPolicyTrainer(agent_cls, learner_cls, tree, env, seed=seed, config=config, codec=codec)
        try:
            return trainer.run(total_steps, verbose, on_update)
        finally:
            trainer.close()

    train.__name__ = train.__qualname__ = f"train_{agent_cls.algo}"
    train.__doc__ = (
        f"Train {agent_cls.__name__.removesuffix('Agent')} on ``env`` with the two-level action tree ``tree``.\n\n"
        f"Arguments as :func:`hierac.train`; ``config`` is a :class:`{agent_cls.config_cls.__name__}`, a dict of "
        "its fields, or a YAML path.\n\nReturns:\n    The trained agent; its ``history`` holds a row of metrics "
        "every ``config.log_interval`` env steps.\n\nRaises:\n    ValueError: the tree is not two-level.\n"
        "    TreeSpaceMismatch: the tree does not fit the env's action space (before any step).\n"
        "    NonFiniteError: an observation, reward or loss became NaN or infinite."
    )
    return train
