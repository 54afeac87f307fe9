"""Platform-v0: gym-platform's trajectories (fixtures), its physics at the edges, the interface.

Fixture ``fixtures/platform.npz`` was recorded from cycraig/gym-platform at commit e932987
(``gym_platform/envs/platform_env.py``), run under python 3.11 with numpy 2 and gymnasium 1.x standing in
for the old ``gym`` package (its ``spaces``; ``Env`` as a plain base class; pygame unused). Procedure: build
``PlatformEnv()``, set its ``np_random`` to ``gymnasium.utils.seeding.np_random(seed)[0]`` and call
``_update_seeds()`` (the enemies and player share it), then ``reset()``; then step it with actions from
``numpy.random.default_rng(100 + seed)``: option ``integers(3)``, parameter ``uniform(-0.05, 1.05)`` times
the option's maximum (so some are clipped), rounded to float32 and passed as float64 arrays, resetting after
each terminal step. Runs 0 and 1 (seeds 0, 1; 300 steps) start at gym-platform's start; runs 2-4 (seeds 2-4;
150 steps) set ``player.position[0]`` to ``start_x`` (480, 640, 990) after every reset, to reach the second
and third platforms, the second enemy and the goal. Recorded per row: the state vector and frame counter of
the observation, the reward and the terminal flag.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from replay import load_runs, replay

from hierac_envs.platform import HOP, LEAP, PLATFORM_HEIGHT, RUN, PlatformEnv, _on_platform

ENV_ID = "hierac_envs/Platform-v0"
RUNS = load_runs("platform")


def _action(index: int, param: np.ndarray) -> tuple[int, np.ndarray]:
    return index, param.astype(np.float32)


@pytest.mark.parametrize("run", sorted(RUNS))
def test_matches_gym_platform_trajectory(run: int) -> None:
    record = RUNS[run]
    start_x = float(record["start_x"])

    def place(env: gym.Env) -> None:
        env.unwrapped._x = start_x

    rows = replay(PlatformEnv(), record, _action, place if start_x else None)
    assert rows == len(record["reward"]) and record["terminal"].sum() > 50


def test_fixtures_reach_the_goal_and_both_enemies() -> None:
    """The recorded runs cover wins and the second platform with its enemy, not only the first."""
    x = np.concatenate([r["obs"][:, 0] for r in RUNS.values()]) * 1055 - 20
    assert (x >= 1035 - 1e-6).any() and ((x > 475) & (x < 750)).sum() > 50


def test_run_lasts_twenty_frames_and_adds_the_power_each() -> None:
    env = PlatformEnv()
    env.reset(seed=0)
    (_, frames), reward, terminated, _, _ = env.step((RUN, np.array([2.0], np.float32)))
    assert frames == 20 and not terminated
    assert 0.0 < env._vx < 20 * 2.0 and reward == pytest.approx(env._x / 1035)


@pytest.mark.parametrize("option", [HOP, LEAP])
def test_a_jump_lasts_until_the_player_lands(option: int) -> None:
    env = PlatformEnv()
    env.reset(seed=0)
    env._x = 990.0  # on the third platform, which has no enemy
    (_, frames), _, terminated, _, _ = env.step((option, np.array([20.0], np.float32)))
    assert not terminated and env._y == PLATFORM_HEIGHT and _on_platform(env._x, env._y)
    assert frames == pytest.approx(2 * (35.0 if option == HOP else 25.0) / 0.49, abs=3)


def test_parameters_are_clipped_and_the_index_is_checked() -> None:
    env, clipped = PlatformEnv(), PlatformEnv()
    env.reset(seed=3)
    clipped.reset(seed=3)
    assert env.step((RUN, np.array([30.0], np.float32)))[0][0].tolist() == (
        clipped.step((RUN, np.array([99.0], np.float32)))[0][0].tolist()
    )
    with pytest.raises(ValueError, match="Platform-v0: option index must be 0, 1 or 2"):
        env.step((3, np.zeros(1, np.float32)))


def test_random_play_rarely_wins() -> None:
    env = gym.make(ENV_ID)
    env.action_space.seed(0)
    wins, returns = 0, []
    for seed in range(200):
        env.reset(seed=seed)
        done, total = False, 0.0
        while not done:
            _, reward, terminated, truncated, info = env.step(env.action_space.sample())
            total += reward
            done = terminated or truncated
        wins += info["success"]
        returns.append(total)
    assert wins <= 2 and 0.0 < float(np.mean(returns)) < 0.2
