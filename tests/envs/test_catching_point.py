"""CatchingPoint-v0: MOVE and CATCH physics, attempts, episode ends, and the heuristic and random baselines."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from episodes import success_rate

import hierac_envs.catching_point as cp
from hierac_envs.catching_point import CATCH, MOVE, CatchingPointEnv, heuristic

ENV_ID = "hierac_envs/CatchingPoint-v0"
NO_PARAMS = np.zeros(0, np.float32)


def move(direction: float) -> tuple[int, np.ndarray]:
    return MOVE, np.array([direction], np.float32)


def placed(agent: tuple[float, float], target: tuple[float, float]) -> CatchingPointEnv:
    env = CatchingPointEnv()
    env.reset(seed=0)
    env._agent_x, env._agent_y = agent
    env._target_x, env._target_y = target
    env._distance = math.dist(agent, target)
    return env


@pytest.mark.parametrize("direction", [0.0, 0.7, -2.0, math.pi, -math.pi / 2])
def test_move_moves_exactly_the_move_distance(direction: float) -> None:
    env = placed(agent=(0.0, 0.0), target=(0.9, 0.9))
    obs, reward, terminated, truncated, info = env.step(move(direction))
    d = min(max(float(np.float32(direction)), -math.pi), math.pi)  # float32 parameter, clipped to [-pi, pi]
    assert env.agent_xy == pytest.approx((0.1 * math.cos(d), 0.1 * math.sin(d)), abs=1e-12)
    assert math.hypot(*env.agent_xy) == pytest.approx(cp.MOVE_DISTANCE, abs=1e-12)
    assert obs[4:6] == pytest.approx(env.agent_xy, abs=1e-6)
    assert obs[2] == pytest.approx(math.dist(env.agent_xy, (0.9, 0.9)), abs=1e-6)
    assert obs[0:2] == pytest.approx((0.9 - env.agent_xy[0], 0.9 - env.agent_xy[1]), abs=1e-6)
    assert reward == pytest.approx(math.dist((0, 0), (0.9, 0.9)) - info["distance"])
    assert not (terminated or truncated or info["success"])


def test_move_is_clipped_by_the_walls_and_out_of_range_directions_are_clipped() -> None:
    env = placed(agent=(0.5, -0.98), target=(0.0, 0.0))
    env.step(move(-math.pi / 4))
    assert env.agent_xy == pytest.approx((0.5 + 0.1 * math.cos(-math.pi / 4), -1.0))
    env = placed(agent=(0.0, 0.0), target=(0.5, 0.5))
    env.step(move(10.0))  # clipped to pi
    assert env.agent_xy == pytest.approx((-0.1, 0.0), abs=1e-7)


def test_catch_within_the_radius_wins() -> None:
    env = placed(agent=(0.0, 0.0), target=(cp.CATCH_RADIUS - 1e-4, 0.0))
    obs, reward, terminated, truncated, info = env.step((CATCH, NO_PARAMS))
    assert terminated and not truncated and info["success"] is True
    assert reward == cp.CATCH_REWARD and info["attempts_left"] == cp.MAX_CATCH_ATTEMPTS


def test_catch_beyond_the_radius_fails_and_uses_an_attempt() -> None:
    env = placed(agent=(0.0, 0.0), target=(0.0, cp.CATCH_RADIUS + 1e-4))
    obs, reward, terminated, truncated, info = env.step((np.int64(CATCH), NO_PARAMS))
    assert not terminated and info["success"] is False
    assert reward == -cp.MISS_PENALTY and info["attempts_left"] == cp.MAX_CATCH_ATTEMPTS - 1
    assert obs[3] == pytest.approx(0.9)
    assert env.agent_xy == (0.0, 0.0), "CATCH does not move the agent"


def test_ten_failed_catches_end_the_episode_as_a_loss() -> None:
    env = placed(agent=(0.0, 0.0), target=(0.5, 0.0))
    for attempt in range(1, cp.MAX_CATCH_ATTEMPTS + 1):
        obs, _, terminated, _, info = env.step((CATCH, NO_PARAMS))
        assert terminated == (attempt == cp.MAX_CATCH_ATTEMPTS) and not info["success"]
    assert obs[3] == 0.0


def test_a_catch_from_afar_after_moving_close_is_the_only_way_to_win() -> None:
    env = placed(agent=(0.0, 0.0), target=(0.3, 0.0))
    for _ in range(2):
        _, _, terminated, _, info = env.step(move(0.0))
    assert not terminated and info["distance"] == pytest.approx(0.1)
    assert not env.step((CATCH, NO_PARAMS))[4]["success"]
    env.step(move(0.0))
    assert env.step((CATCH, NO_PARAMS))[4]["success"]


def test_time_limit_truncates_at_50_steps() -> None:
    env = gym.make(ENV_ID)
    env.reset(seed=1)
    for step in range(1, 51):
        _, _, terminated, truncated, _ = env.step(move(math.pi if step % 2 else 0.0))  # back and forth
        assert not terminated and truncated == (step == 50)


def test_invalid_option_index_raises() -> None:
    env = placed(agent=(0.0, 0.0), target=(0.5, 0.5))
    with pytest.raises(ValueError, match="MOVE"):
        env.step((2, NO_PARAMS))


def test_unknown_render_mode_raises_and_render_without_one_warns() -> None:
    with pytest.raises(ValueError, match="render_mode"):
        CatchingPointEnv(render_mode="ansi")
    env = CatchingPointEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="without a render_mode"):
        assert env.render() is None


def test_start_state_and_positions_stay_in_the_field() -> None:
    env = gym.make(ENV_ID)
    env.action_space.seed(0)
    for seed in range(200):
        obs, _ = env.reset(seed=seed)
        assert obs[2] >= cp.MIN_START_DISTANCE and obs[3] == 1.0
        assert env.observation_space.contains(obs)
    for _ in range(3000):
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs) and np.all(np.abs(obs[4:6]) <= 1.0)
        if terminated or truncated:
            env.reset()


def test_heuristic_wins_at_least_90_percent() -> None:
    assert success_rate(ENV_ID, lambda env, obs: heuristic(env.unwrapped, obs)) >= 0.9


def test_random_policy_wins_under_10_percent() -> None:
    assert success_rate(ENV_ID, lambda env, obs: env.action_space.sample()) < 0.1
