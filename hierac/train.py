"""``hierac.train``: vector envs, rollouts, H-PPO updates, logging."""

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

from hierac import hppo
from hierac.agent import Agent, BaseAgent
from hierac.baselines import BASELINES
from hierac.config import HPPOConfig, load_config
from hierac.normalization import RunningMeanStd
from hierac.spaces import Codec
from hierac.tree import ActionTree
from hierac.vector import EnvLike, autoreset_mode, check_finite, episode_success, setup

UpdateCallback = Callable[[dict[str, float]], bool | None]


class _Rollout:
    """Preallocated (T, N, ...) arrays of one rollout."""

    def __init__(self, n_steps: int, n_envs: int, obs_size: int, agent: Agent):
        layout = agent.policy.layout
        shape = (n_steps, n_envs)
        self.obs = np.zeros((*shape, obs_size), dtype=np.float32)
        self.masks = np.ones((*shape, layout.n_mask), dtype=bool)
        self.discrete = np.zeros((*shape, layout.n_discrete), dtype=np.int64)
        self.continuous = np.zeros((*shape, layout.n_continuous), dtype=np.float32)
        self.log_prob = np.zeros((*shape, len(layout.nodes)), dtype=np.float32)
        self.values = np.zeros(shape, dtype=np.float32)
        self.rewards = np.zeros(shape, dtype=np.float32)
        self.terminated = np.zeros(shape, dtype=np.float32)
        self.truncated = np.zeros(shape, dtype=bool)
        self.done = np.zeros(shape, dtype=np.float32)
        self.valid = np.ones(shape, dtype=bool)
        self.bootstrap = np.zeros(shape, dtype=np.float32)  # V(final obs) where an episode was truncated


class Trainer:
    """The state of one H-PPO run; :func:`train` is the usual way in."""

    def __init__(
        self,
        tree: ActionTree | dict | str | Path | None,
        env: EnvLike,
        *,
        seed: int | None = None,
        config: HPPOConfig | dict | str | Path | None = None,
        codec: str | type[Codec] | None = None,
    ):
        self.config = config = load_config(config)
        ready = setup(tree, env, config.n_envs, config.vectorization, codec)  # a mismatch stops here
        self.envs, self._owns_envs, self.tree, self.codec, obs_size, self.env_name = ready
        if seed is not None:
            torch.manual_seed(seed)
        self.agent = Agent(self.tree, obs_size, config, self.codec.name)
        self.policy = self.agent.policy
        self.optimizer = torch.optim.Adam(self.policy.parameters(), lr=config.learning_rate, eps=config.adam_eps)
        self.n = self.envs.num_envs
        self.mode = autoreset_mode(self.envs)
        self.buffer = _Rollout(config.n_steps, self.n, obs_size, self.agent)
        self.return_rms = RunningMeanStd()
        self.discounted_return = np.zeros(self.n)
        self.steps = 0
        self.episode_returns: deque[float] = deque(maxlen=100)
        self.episode_successes: deque[bool] = deque(maxlen=100)
        self.episodes = 0
        self._ret = np.zeros(self.n)
        self._prev_done = np.zeros(self.n, dtype=bool)
        self.obs, self.info = self.envs.reset(seed=seed)
        self.envs.action_space.seed(seed)

    def close(self) -> None:
        if self._owns_envs:
            self.envs.close()

    def _observe(self, obs: np.ndarray, step: int) -> np.ndarray:
        """Check, update the running statistics, normalise."""
        obs = np.asarray(obs, dtype=np.float32).reshape(self.n, -1)
        check_finite("observation", obs, self.env_name, step)
        if self.config.norm_obs:
            self.agent.obs_rms.update(obs)
        return self.agent.normalize(obs)

    def _scale_rewards(self, reward: np.ndarray, done: np.ndarray) -> np.ndarray:
        if not self.config.norm_reward:
            return reward
        self.discounted_return = self.discounted_return * self.config.gamma + reward
        self.return_rms.update(self.discounted_return)
        self.discounted_return[done] = 0.0
        return reward / np.sqrt(self.return_rms.var + 1e-8)

    def collect(self) -> hppo.Batch:
        """Run ``n_steps`` in every env; return the flattened batch with GAE advantages."""
        buf, cfg = self.buffer, self.config
        for t in range(cfg.n_steps):
            obs = self._observe(self.obs, self.steps)
            masks = self.policy.layout.masks_from_info(self.info, self.n)
            out = self.agent.policy_step(obs, masks, deterministic=False)
            buf.obs[t] = obs
            buf.masks[t] = True if masks is None else masks
            buf.discrete[t], buf.continuous[t] = out.discrete.numpy(), out.continuous.numpy()
            buf.log_prob[t], buf.values[t] = out.log_prob.numpy(), out.value.numpy()
            # a NEXT_STEP vector env spends the step after an episode end on a reset: not a transition
            valid = ~self._prev_done if self.mode == AutoresetMode.NEXT_STEP else np.ones(self.n, dtype=bool)
            buf.valid[t] = valid

            actions = self.codec.encode_batch(buf.discrete[t], buf.continuous[t])
            self.obs, reward, terminated, truncated, self.info = self.envs.step(actions)
            check_finite("reward", reward, self.env_name, self.steps)
            done = terminated | truncated
            buf.rewards[t] = self._scale_rewards(reward, done)
            buf.terminated[t], buf.truncated[t], buf.done[t] = terminated, truncated, done
            if self.mode == AutoresetMode.SAME_STEP and done.any():
                final = np.stack([np.asarray(o, dtype=np.float32).ravel() for o in self.info["final_obs"][done]])
                check_finite("final observation", final, self.env_name, self.steps)
                if truncated.any():  # bootstrap V(final obs) on time limits
                    final = self.agent.normalize(final[truncated[done]])
                    buf.bootstrap[t, truncated] = self.agent.policy_step(final, None, False).value.numpy()
            self._record_episodes(reward, done & valid, valid)
            self._prev_done = done
            self.steps += int(valid.sum())

        # bootstrap value if not done
        last_value = self.agent.policy.value(torch.from_numpy(self.agent.normalize(self.obs))).detach().numpy()
        next_values = np.concatenate([buf.values[1:], last_value[None]])
        if self.mode == AutoresetMode.SAME_STEP:
            next_values = np.where(buf.truncated, buf.bootstrap, next_values)
        advantages, returns = hppo.compute_gae(
            buf.rewards, buf.values, next_values, buf.terminated, buf.done, cfg.gamma, cfg.gae_lambda
        )
        flat = lambda a: torch.from_numpy(a.reshape(cfg.batch_size, *a.shape[2:]))  # noqa: E731
        masks = None if buf.masks.all() else flat(buf.masks)
        return hppo.Batch(
            obs=flat(buf.obs), masks=masks, discrete=flat(buf.discrete), continuous=flat(buf.continuous),
            log_prob=flat(buf.log_prob), values=flat(buf.values), advantages=flat(advantages),
            returns=flat(returns), valid=flat(buf.valid),
        )  # fmt: skip

    def _record_episodes(self, reward: np.ndarray, ended: np.ndarray, valid: np.ndarray) -> None:
        self._ret += reward * valid
        if ended.any():
            success = episode_success(self.info, ended, self.mode)
            for i in np.flatnonzero(ended):
                self.episode_returns.append(float(self._ret[i]))
                if success is not None:
                    self.episode_successes.append(bool(success[i]))
                self.episodes += 1
            self._ret[ended] = 0.0

    def run(
        self, total_steps: int, verbose: int = 1, on_update: UpdateCallback | None = None, log_every: float = 5.0
    ) -> Agent:
        """Alternate rollouts and updates until ``total_steps`` env steps (rounded up to whole rollouts)."""
        cfg = self.config
        n_updates = max(1, math.ceil(total_steps / cfg.batch_size))
        previous_threads = torch.get_num_threads()
        torch.set_num_threads(cfg.torch_threads)
        start = last_log = time.perf_counter()
        try:
            for update in range(n_updates):
                lr = cfg.learning_rate * (1.0 - update / n_updates if cfg.anneal_lr else 1.0)
                for group in self.optimizer.param_groups:
                    group["lr"] = lr
                batch = self.collect()
                diagnostics = hppo.update(self.policy, self.optimizer, batch, cfg)
                elapsed = time.perf_counter() - start
                metrics = {
                    "update": update + 1, "steps": self.steps, "time": elapsed, "sps": self.steps / elapsed,
                    "episodes": self.episodes, "lr": lr, **self.episode_stats(), **diagnostics,
                }  # fmt: skip
                self.agent.history.append(metrics)
                now = time.perf_counter()
                if verbose and (now - last_log >= log_every or update + 1 == n_updates):
                    last_log = now
                    print(format_metrics(metrics), flush=True)
                if on_update is not None and on_update(metrics) is False:
                    break
        finally:
            torch.set_num_threads(previous_threads)
        return self.agent

    def episode_stats(self) -> dict[str, float]:
        """Mean return and success rate over the last 100 finished training episodes (NaN before any)."""
        mean = lambda values: float(np.mean(values)) if values else math.nan  # noqa: E731
        return {"return_mean": mean(self.episode_returns), "success_rate": mean(self.episode_successes)}


def format_metrics(m: dict[str, Any]) -> str:
    """One log line."""
    return (
        f"steps {m['steps']:>9,d}  sps {m['sps']:>7,.0f}  episodes {m['episodes']:>6d}  "
        f"return {m['return_mean']:>8.3f}  success {m['success_rate']:>6.1%}  "
        f"v_loss {m['v_loss']:.3g}  expl_var {m['explained_variance']:.2f}"
    )


def train(
    tree: ActionTree | dict | str | Path | None,
    env: EnvLike,
    *,
    total_steps: int,
    seed: int | None = None,
    config: HPPOConfig | dict | str | Path | None = None,
    algo: str = "hppo",
    codec: str | type[Codec] | None = None,
    verbose: int = 1,
    on_update: UpdateCallback | None = None,
) -> BaseAgent:
    """Train an H-PPO agent (or a baseline, with ``algo``) on ``env`` with action tree ``tree``.

    Args:
        tree: an :class:`ActionTree`, a dict, YAML text or a YAML path; None infers one from the action space.
        env: a gymnasium env id, a zero-argument callable returning an env, a ``gymnasium.Env`` (copied
            through its spec when more than one env is needed), or a ``gymnasium.vector.VectorEnv``.
        total_steps: env steps to train for (rounded up to whole rollouts of ``n_envs * n_steps``).
        seed: seeds torch and the envs; the same seed gives the same run.
        config: an :class:`HPPOConfig`, a dict of its fields, or a YAML path (for a baseline: its own config).
        algo: ``"hppo"`` or a baseline of :data:`hierac.baselines.BASELINES`.
        codec: force an action-space convention (see :data:`hierac.spaces.CODECS`); default: automatic.
        verbose: 0 silent, 1 a progress line every few seconds.
        on_update: called with each update's metrics; returning False stops training.

    Returns:
        The trained agent (an :class:`Agent` for H-PPO); its ``history`` holds the metrics of every update.

    Raises:
        TreeSpaceMismatch: the tree does not fit the env's action space (before any training).
        NonFiniteError: an observation, reward or loss became NaN or infinite.
    """
    if algo != "hppo":
        if algo not in BASELINES:
            raise ValueError(f"unknown algo {algo!r}; known: {['hppo', *sorted(BASELINES)]}")
        return BASELINES[algo](tree, env, total_steps=total_steps, seed=seed, config=config, codec=codec,
                               verbose=verbose, on_update=on_update)  # fmt: skip
    trainer = Trainer(tree, env, seed=seed, config=config, codec=codec)
    try:
        return trainer.run(total_steps, verbose=verbose, on_update=on_update)
    finally:
        trainer.close()
