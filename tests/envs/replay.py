"""Shared by the fixture tests: replay a trajectory recorded from an original env and compare every step.

A fixture (``tests/envs/fixtures/<task>.npz``) holds runs ``run<k>_<field>``, one row per reset or step:
``reset`` (bool: the row is a reset, else a step), ``index`` (the option, -1 on resets), ``param`` (the
chosen option's parameters, zero-padded), ``obs`` (the original's observation, or its state vector where the
observation is a ``(state, frames)`` tuple), ``frames`` (that frame counter, where there is one: the env
reports it in ``info["frames"]`` and at most ``n - 1`` of its ``Discrete(n)`` in the observation), ``reward``,
``terminal`` and ``seed`` (the run's seed, used on its first reset).
"""

from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

FIXTURES = Path(__file__).resolve().parent / "fixtures"
ATOL = 1e-5


def load_runs(task: str) -> dict[int, dict[str, np.ndarray]]:
    """The runs of ``fixtures/<task>.npz``, by run number."""
    runs: dict[int, dict[str, np.ndarray]] = {}
    with np.load(FIXTURES / f"{task}.npz") as data:
        for key in data.files:
            run, field = key.split("_", 1)
            runs.setdefault(int(run[3:]), {})[field] = data[key]
    return runs


def replay(
    env: gym.Env,
    run: dict[str, np.ndarray],
    action: Callable[[int, np.ndarray], Any],
    after_reset: Callable[[gym.Env], None] | None = None,
) -> int:
    """Replays ``run`` on ``env`` and asserts observation, reward and termination at every row to 1e-5.

    Args:
        env: The env under test (unwrapped, so that no time limit cuts a recorded episode).
        run: One run of :func:`load_runs`.
        action: Builds the env's action from a row's option index and parameters.
        after_reset: Puts the env into the run's start state after each reset, where the run needs one.

    Returns:
        The number of rows replayed.
    """
    for t, is_reset in enumerate(run["reset"]):
        where = f"row {t}"
        if is_reset:
            obs, info = env.reset(seed=int(run["seed"]) if t == 0 else None)
            if after_reset is not None:
                after_reset(env)
                obs = env.unwrapped._observation()
            reward, terminated = 0.0, False
        else:
            obs, reward, terminated, _, info = env.step(action(int(run["index"][t]), run["param"][t]))
        if "frames" in run:
            obs, frames = obs
            expected = int(run["frames"][t])
            assert info["frames"] == expected, f"{where}: frames {info['frames']}, original {expected}"
            assert frames == min(expected, env.observation_space[1].n - 1), f"{where}: observed frames {frames}"
        np.testing.assert_allclose(obs, run["obs"][t], rtol=0, atol=ATOL, err_msg=where)
        assert abs(reward - run["reward"][t]) <= ATOL, f"{where}: reward {reward}, original {run['reward'][t]}"
        assert terminated == bool(run["terminal"][t]), f"{where}: terminated {terminated}, original"
    return len(run["reset"])
