"""The H-PPO trainer: rollouts, updates, checkpoints, logging. :func:`hierac.train` dispatches here."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch

from hierac import hppo
from hierac.agent import Agent
from hierac.config import HPPOConfig, check_node_keys, load_config, saved_config
from hierac.envloop import EnvLoop, EpisodeCallback
from hierac.nn import torch_threads
from hierac.normalization import RunningMeanStd
from hierac.progress import Progress, TensorBoardLogger
from hierac.runs import CHECKPOINT_FORMAT, RunFolder
from hierac.spaces import Codec
from hierac.tree import ActionTree, warn_unmarked_full_turns
from hierac.vector import EnvLike, setup, sized_config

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
        self.log_prob = np.zeros((*shape, len(layout.head_nodes)), dtype=np.float32)
        self.values = np.zeros(shape, dtype=np.float32)
        self.rewards = np.zeros(shape, dtype=np.float32)
        self.terminated = np.zeros(shape, dtype=np.float32)
        self.truncated = np.zeros(shape, dtype=bool)
        self.done = np.zeros(shape, dtype=np.float32)
        self.valid = np.ones(shape, dtype=bool)
        self.has_bootstrap = np.zeros(shape, dtype=bool)  # a truncated episode whose final state has its own value
        self.bootstrap = np.zeros(shape, dtype=np.float32)  # V(final obs) there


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
        run_dir: str | Path | None = None,
        on_episode: EpisodeCallback | None = None,
        stop_at_success: float | None = None,
    ):
        config = load_config(config)
        self.seed = seed
        self.folder = None if run_dir is None else RunFolder(run_dir)
        ready = setup(tree, env, config.n_envs, config.vectorization, codec)  # a mismatch stops here
        self.envs, self._owns_envs, self.tree, self.codec, obs_size, self.env_name, observations = ready
        try:
            check_node_keys(config, list(self.tree.node_index), f"tree {self.tree.name!r}")
            warn_unmarked_full_turns(self.tree)
            self.config = config = sized_config(config, self.envs, self.env_name)
            if seed is not None:
                torch.manual_seed(seed)
            self.agent = Agent(self.tree, obs_size, config, self.codec.name)
            self.agent.observations = observations
            self.agent.codec = self.codec  # act() answers in the env's own format
            self.agent.rng = np.random.default_rng(seed)
            self.policy = self.agent.policy
            # fused Adam: one kernel for all parameters instead of one per tensor
            self.optimizer = torch.optim.Adam(
                self.policy.parameters(), lr=config.learning_rate, eps=config.adam_eps, fused=True
            )
            self.buffer = _Rollout(config.n_steps, config.n_envs, obs_size, self.agent)
            self.return_rms = RunningMeanStd()
            self.discounted_return = np.zeros(config.n_envs)
            self.update_index = 0  # updates done so far
            self.elapsed = 0.0  # training wall time so far, over resumed segments
            self.loop = EnvLoop(
                self.envs,
                self.env_name,
                self.agent.layout,
                observations,
                config.use_action_masks,
                on_episode,
                stop_at_success is not None,
            )
            self.loop.reset(seed)
        except BaseException:
            self.close()  # the envs are made: close them even if training never starts
            raise

    def state_dict(self) -> dict[str, Any]:
        """A checkpoint: weights, optimiser, observation and reward statistics, RNG state and counters."""
        return {
            "format": CHECKPOINT_FORMAT,
            "agent": self.agent.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "update": self.update_index,
            "steps": self.loop.steps,
            "episodes": self.loop.stats.episodes,
            "elapsed": self.elapsed,
            "episode_returns": list(self.loop.stats.returns),
            "episode_successes": list(self.loop.stats.successes),
            "return_rms": {k: torch.as_tensor(v) for k, v in self.return_rms.state_dict().items()},
            "torch_rng": torch.get_rng_state(),
            "numpy_rng": self.agent.rng.bit_generator.state,
            "history": self.agent.history,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Continue from a checkpoint. The envs start fresh episodes (their state is not saved)."""
        if state.get("format") != CHECKPOINT_FORMAT:
            raise ValueError(f"not a hierac checkpoint (format {state.get('format')!r})")
        saved = Agent.from_state_dict(state["agent"])
        if saved.tree != self.tree:
            raise ValueError("the checkpoint was trained with another action tree")
        self.policy.load_state_dict(saved.policy.state_dict())
        self.agent.obs_rms = saved.obs_rms
        self.agent.history = list(state["history"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.update_index, self.loop.steps = state["update"], state["steps"]
        self.loop.stats.episodes = state["episodes"]
        self.elapsed = state["elapsed"]
        self.loop.stats.returns.extend(state["episode_returns"])
        self.loop.stats.successes.extend(state["episode_successes"])
        self.return_rms.load_state_dict({k: v.numpy() for k, v in state["return_rms"].items()})
        torch.set_rng_state(state["torch_rng"])
        self.agent.rng.bit_generator.state = state["numpy_rng"]
        seed = None if self.seed is None else self.seed + 7919 * self.update_index  # new episodes, reproducibly
        self.loop.reset(seed)

    def close(self) -> None:
        if self._owns_envs:
            self.envs.close()

    def _observe(self, obs: np.ndarray) -> np.ndarray:
        """Update the running statistics, normalise."""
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
        """Run ``n_steps`` in every env; return the flattened batch with GAE advantages.

        Actions are chosen by the numpy :class:`~hierac.policy.Actor`; their log-probabilities and the values
        are computed after the rollout by the torch policy in one batched pass (the weights do not change
        within a rollout), so the first minibatch's ratios are exactly 1.
        """
        buf, cfg, loop = self.buffer, self.config, self.loop
        actor = self.agent.actor
        bootstrap_obs, bootstrap_at = [], []  # final observations of truncated episodes, and where they go
        for t in range(cfg.n_steps):
            obs = self._observe(loop.obs)
            masks = loop.masks() if cfg.use_action_masks else None
            buf.obs[t] = obs
            buf.masks[t] = True if masks is None else masks
            buf.discrete[t], buf.continuous[t] = actor(obs, masks, False, self.agent.rng)
            step = loop.step(self.codec.encode_batch(buf.discrete[t], buf.continuous[t]))
            buf.rewards[t] = self._scale_rewards(step.reward, step.done)
            buf.terminated[t], buf.truncated[t], buf.done[t] = step.terminated, step.truncated, step.done
            buf.valid[t], buf.has_bootstrap[t] = step.valid, step.bootstrap
            if step.bootstrap.any():  # bootstrap V(final obs) on time limits
                bootstrap_obs.append(self.agent.normalize(step.next_obs[step.bootstrap]))
                bootstrap_at.append((t, np.flatnonzero(step.bootstrap)))

        flat = lambda a: torch.from_numpy(a.reshape(cfg.batch_size, *a.shape[2:]))  # noqa: E731
        flat_masks = None if buf.masks.all() else flat(buf.masks)
        with torch.no_grad():
            out = self.policy(flat(buf.obs), flat_masks, flat(buf.discrete), flat(buf.continuous), entropy=False)
            extra = np.concatenate([self.agent.normalize(loop.obs), *bootstrap_obs])
            extra_values = self.policy.value(torch.from_numpy(extra)).numpy()
        buf.log_prob[:] = out.log_prob.numpy().reshape(buf.log_prob.shape)
        buf.values[:] = out.value.numpy().reshape(buf.values.shape)
        last_value, start = extra_values[: loop.n], loop.n
        for t, envs in bootstrap_at:
            buf.bootstrap[t, envs] = extra_values[start : start + len(envs)]
            start += len(envs)

        next_values = np.concatenate([buf.values[1:], last_value[None]])
        next_values = np.where(buf.has_bootstrap, buf.bootstrap, next_values)
        advantages, returns = hppo.compute_gae(
            buf.rewards, buf.values, next_values, buf.terminated, buf.done, cfg.gamma, cfg.gae_lambda
        )
        return hppo.Batch(
            obs=flat(buf.obs),
            masks=flat_masks,
            discrete=flat(buf.discrete),
            continuous=flat(buf.continuous),
            log_prob=flat(buf.log_prob),
            values=flat(buf.values),
            advantages=flat(advantages),
            returns=flat(returns),
            valid=flat(buf.valid),
        )

    def _update(self, n_updates: int, start: float) -> dict[str, float]:
        """One rollout and one H-PPO update at the learning rate due; returns the update's metrics."""
        cfg = self.config
        trained = self.update_index / n_updates  # the fraction of training behind
        lr = (1.0 - trained if cfg.anneal_lr else 1.0) * cfg.learning_rate
        for group in self.optimizer.param_groups:
            group["lr"] = lr
        diagnostics = hppo.update(self.policy, self.optimizer, self.collect(), cfg, trained)
        self.update_index += 1
        self.elapsed = time.perf_counter() - start
        return {
            "update": self.update_index,
            "steps": self.loop.steps,
            "time": self.elapsed,
            "sps": self.loop.steps / self.elapsed,
            "episodes": self.loop.stats.episodes,
            "lr": lr,
            **self.loop.stats.summary(),
            **diagnostics,
        }

    def run(
        self,
        total_steps: int,
        verbose: int = 1,
        on_update: UpdateCallback | None = None,
        stop_at_success: float | None = None,
        checkpoint_every: int = 10,
    ) -> Agent:
        """Alternate rollouts and updates until ``total_steps`` env steps (rounded up to whole rollouts).

        With a run folder, every update appends a row to ``metrics.csv``, and a checkpoint is written
        atomically every ``checkpoint_every`` updates and at the end, with the final ``agent.pt``.
        """
        cfg = self.config
        n_updates = max(1, math.ceil(total_steps / cfg.batch_size))
        progress = Progress(n_updates * cfg.batch_size, verbose)
        tensorboard = TensorBoardLogger(self.folder.path / "tensorboard", verbose) if self.folder else None
        start = time.perf_counter() - self.elapsed
        try:
            with torch_threads(cfg.torch_threads):
                while self.update_index < n_updates:
                    metrics = self._update(n_updates, start)
                    self.agent.history.append(metrics)
                    progress.update(metrics)
                    stop = on_update is not None and on_update(metrics) is False
                    stop = stop or (
                        stop_at_success is not None
                        and len(self.loop.stats.successes) == 100
                        and metrics["success_rate"] >= stop_at_success
                    )
                    if self.folder is not None:
                        self.folder.append_metrics(metrics)
                        if tensorboard is not None:
                            tensorboard.log(metrics, self.loop.steps)
                        if stop or self.update_index % checkpoint_every == 0 or self.update_index == n_updates:
                            self.folder.save_checkpoint(self.state_dict())
                    if stop:
                        break
            if self.folder is not None:
                self.agent.save(self.folder.agent)
        finally:
            progress.close()
            if tensorboard is not None:
                tensorboard.close()
        return self.agent


def train_hppo(
    tree: ActionTree | dict | str | Path | None,
    env: EnvLike,
    *,
    total_steps: int,
    seed: int | None = None,
    config: HPPOConfig | dict | str | Path | None = None,
    codec: str | type[Codec] | None = None,
    verbose: int = 1,
    run_dir: str | Path | None = None,
    resume: str | Path | None = None,
    checkpoint_every: int = 10,
    on_update: UpdateCallback | None = None,
    on_episode: EpisodeCallback | None = None,
    stop_at_success: float | None = None,
) -> Agent:
    """Train an H-PPO agent: :func:`hierac.train` with ``algo="hppo"``, whose arguments these are."""
    state = None
    if resume is not None:
        run_dir = resume
        saved_tree, saved, meta = RunFolder(resume).read()
        tree = saved_tree if tree is None else tree
        config = saved_config(saved) if config is None else config
        seed = meta.get("seed") if seed is None else seed
        state = RunFolder(resume).load_checkpoint()
    trainer = Trainer(
        tree,
        env,
        seed=seed,
        config=config,
        codec=codec,
        run_dir=run_dir,
        on_episode=on_episode,
        stop_at_success=stop_at_success,
    )
    try:
        folder = trainer.folder
        if folder is not None and state is not None:  # a resumed run has one: run_dir is resume
            folder.check_resumable(trainer.tree, trainer.config, trainer.env_name)
            trainer.load_state_dict(state)
            folder.truncate_metrics(trainer.update_index)
        elif folder is not None:
            meta = {"env": trainer.env_name, "algo": "hppo", "seed": seed, "total_steps": total_steps}
            folder.create(trainer.tree, trainer.config, meta)
        return trainer.run(total_steps, verbose, on_update, stop_at_success, checkpoint_every)
    finally:
        trainer.close()
