"""The entry points above the trainers: :func:`train` picks H-PPO or a baseline by ``algo``, and
:func:`load_agent` (with :data:`AGENTS`) loads an agent of any of them once this module has registered the
baselines. The trainers themselves know nothing of each other."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hierac import arguments
from hierac.agent import AGENTS, BaseAgent, load_agent
from hierac.baselines import BASELINES  # importing the baselines registers their agents in AGENTS for load_agent
from hierac.config import HPPOConfig
from hierac.envloop import EpisodeCallback
from hierac.spaces import Codec
from hierac.trainer import UpdateCallback, train_hppo
from hierac.tree import ActionTree
from hierac.vector import EnvLike

__all__ = ["AGENTS", "load_agent", "train"]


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
    run_dir: str | Path | None = None,
    resume: str | Path | bool | None = None,
    checkpoint_every: int = 10,
    on_update: UpdateCallback | None = None,
    on_episode: EpisodeCallback | None = None,
    stop_at_success: float | None = None,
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
        verbose: 0 silent, 1 a progress bar on a terminal and a line every few seconds otherwise.
        run_dir: a folder for the run (tree, config, ``metrics.csv``, checkpoints, final ``agent.pt``).
        resume: a run folder to continue from its last checkpoint up to ``total_steps``, with its own tree,
            config and seed when they are not given (True: ``run_dir``'s run); a given tree, config or env that
            differs from the run's is refused (:class:`~hierac.runs.ResumeMismatch`, naming each difference).
        checkpoint_every: updates between checkpoints in the run folder (one is always written at the end).
        on_update: called with each update's metrics; returning False stops training.
        on_episode: called with ``{"env", "return", "length", "success", "steps"}`` for each finished episode.
        stop_at_success: stop once the success rate over the last 100 training episodes reaches this.

    Returns:
        The trained agent (an :class:`Agent` for H-PPO); its ``history`` holds the metrics of every update.

    Raises:
        TreeSpaceMismatch: the tree does not fit the env's action space (before any training).
        NonFiniteError: an observation, reward or loss became NaN or infinite.
        ResumeMismatch: ``resume`` with another tree, config or env than the run's.
        ValueError: an unknown ``algo``, or an option the baseline does not support.
    """
    total_steps = arguments.count("total_steps", total_steps)
    seed = arguments.seed("seed", seed)
    checkpoint_every = arguments.count("checkpoint_every", checkpoint_every)
    stop_at_success = arguments.fraction("stop_at_success", stop_at_success)
    resume = arguments.resume_folder(resume, run_dir)
    common: dict[str, Any] = dict(
        total_steps=total_steps, seed=seed, config=config, codec=codec, verbose=verbose, on_update=on_update
    )
    hppo_only: dict[str, Any] = dict(
        run_dir=run_dir, resume=resume, on_episode=on_episode, stop_at_success=stop_at_success
    )
    if algo == "hppo":
        return train_hppo(tree, env, **common, **hppo_only, checkpoint_every=checkpoint_every)
    if algo not in BASELINES:
        raise ValueError(f"unknown algo {algo!r}; known: {['hppo', *sorted(BASELINES)]}")
    if given := [name for name, value in hppo_only.items() if value is not None]:
        raise ValueError(f"{', '.join(given)}: only supported for algo='hppo' so far, not {algo!r}")
    return BASELINES[algo](tree, env, **common)
