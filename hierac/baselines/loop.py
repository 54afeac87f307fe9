"""The off-policy training loop every baseline shares: epsilon-greedy steps, replay, updates, metrics.

The envs are driven by :class:`hierac.envloop.EnvLoop`, as in H-PPO: each transition's next state is its true
next state (the final observation, with its ``final_info`` masks, where a SAME_STEP env has reset), a NEXT_STEP
env's reset step is no transition, and time limits bootstrap while terminations do not. Only
:class:`Learner.update` and the agent's acting differ between algorithms.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch

from hierac.baselines.config import BaselineConfig
from hierac.baselines.core import BaselineAgent, Learner
from hierac.baselines.replay import ReplayBuffer
from hierac.config import load_config
from hierac.envloop import EnvLoop
from hierac.nn import torch_threads
from hierac.progress import Progress
from hierac.spaces import Codec
from hierac.tree import ActionTree
from hierac.vector import EnvLike, setup, sized_config

UpdateCallback = Callable[[dict[str, float]], bool | None]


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
        cfg = load_config(config, agent_cls.config_cls)
        ready = setup(tree, env, cfg.n_envs, "sync", codec)  # a mismatch stops here
        self.envs, self._owns_envs, self.tree, self.codec, obs_size, self.env_name, observations = ready
        try:
            self.config = cfg = sized_config(cfg, self.envs, self.env_name)
            if seed is not None:
                torch.manual_seed(seed)
            self.agent = agent_cls(self.tree, obs_size, cfg, self.codec.name)  # a deeper tree stops here
            self.agent.observations = observations
            self.agent.codec = self.codec  # act() answers in the env's own format
            self.learner = learner_cls(self.agent, cfg)
            self.rng = self.agent.rng = np.random.default_rng(seed)
            self.buffer = ReplayBuffer(cfg.buffer_size, obs_size, self.agent.continuous_size, self.agent.n_options)
            self._diagnostics: dict[str, list[float]] = {key: [] for key in learner_cls.diagnostics}
            self.loop = EnvLoop(self.envs, self.env_name, self.agent.layout, observations)
            self.loop.reset(seed)
        except BaseException:
            self.close()  # the envs are made: close them even if training never starts
            raise

    def close(self) -> None:
        if self._owns_envs:
            self.envs.close()

    def epsilon(self, total_steps: int) -> float:
        """Linear decay from ``epsilon_start`` to ``epsilon_end`` over ``exploration_fraction * total_steps``."""
        cfg = self.config
        decay_steps = cfg.exploration_fraction * total_steps
        frac = min(1.0, self.loop.steps / decay_steps) if decay_steps > 0 else 1.0
        return cfg.epsilon_start + frac * (cfg.epsilon_end - cfg.epsilon_start)

    def step(self, epsilon: float) -> None:
        """One epsilon-greedy step of every env; its transitions go to the replay buffer."""
        loop = self.loop
        obs = loop.obs
        if self.config.norm_obs:
            self.agent.obs_rms.update(obs)
        discrete, continuous = self.agent.explore(self.agent.normalize(obs), loop.masks(), epsilon, self.rng)
        step = loop.step(self.codec.encode_batch(*self.agent.to_rows(discrete, continuous)))
        next_masks = loop.next_masks(step)
        if next_masks is None:
            next_masks = np.ones((loop.n, self.agent.n_options), dtype=bool)
        valid = step.valid
        self.buffer.add(
            obs[valid],
            discrete[valid],
            continuous[valid],
            step.reward[valid],
            step.next_obs[valid],
            step.terminated[valid],
            next_masks[valid],
        )

    def learn(self) -> None:
        """The gradient steps due: one per ``train_freq`` env steps after ``learning_starts``."""
        cfg = self.config
        due = (self.loop.steps - cfg.learning_starts) // cfg.train_freq - self.learner.n_updates
        for _ in range(max(0, due) if len(self.buffer) else 0):
            batch = self.buffer.sample(cfg.batch_size, self.rng, self.agent.normalize)
            for key, value in self.learner.update(batch).items():
                self._diagnostics[key].append(value)

    def metrics(self, start: float, epsilon: float) -> dict[str, float]:
        """One history row: progress, the last 100 episodes, and the mean diagnostics since the last row."""
        elapsed = time.perf_counter() - start
        row = {
            "steps": self.loop.steps,
            "time": elapsed,
            "sps": self.loop.steps / max(elapsed, 1e-9),
            "updates": self.learner.n_updates,
            "epsilon": epsilon,
            "episodes": self.loop.stats.episodes,
            **self.loop.stats.summary(),
        }
        for key, values in self._diagnostics.items():
            row[key] = float(np.mean(values)) if values else math.nan
            values.clear()
        return row

    def run(self, total_steps: int, verbose: int = 1, on_update: UpdateCallback | None = None) -> BaselineAgent:
        """Step, store and learn until ``total_steps`` env steps; a history row every ``log_interval`` steps."""
        cfg = self.config
        progress = Progress(total_steps, verbose)
        start = time.perf_counter()
        next_row = cfg.log_interval
        try:
            with torch_threads(cfg.torch_threads):
                while self.loop.steps < total_steps:
                    epsilon = self.epsilon(total_steps)
                    self.step(epsilon)
                    self.learn()
                    if self.loop.steps >= next_row or self.loop.steps >= total_steps:
                        next_row = (self.loop.steps // cfg.log_interval + 1) * cfg.log_interval
                        metrics = self.metrics(start, epsilon)
                        self.agent.history.append(metrics)
                        progress.update(metrics)
                        if on_update is not None and on_update(metrics) is False:
                            break
        finally:
            progress.close()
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
