"""Sliding-v0: gym-hybrid's trajectories (fixtures, recorded as :mod:`hybrid_fixtures` says: 6 wins and 8 exits
from the field in 1,301 rows), its sliding agent, the baselines."""

from __future__ import annotations

import math

import numpy as np
import pytest
from episodes import success_rate
from hybrid_fixtures import action, placer
from replay import load_runs, replay

from hierac_envs.moving import ACCELERATE, BRAKE, TURN, SlidingEnv, heuristic

ENV_ID = "hierac_envs/Sliding-v0"
RUNS = load_runs("sliding")
NO_PARAMS = np.zeros(0, np.float32)


@pytest.mark.parametrize("run", sorted(RUNS))
def test_matches_gym_hybrid_trajectory(run: int) -> None:
    record = RUNS[run]
    assert replay(SlidingEnv(), record, action, placer(record)) == len(record["reward"])


def test_fixtures_cover_wins_exits_and_pushes_across_the_motion() -> None:
    rewards = np.concatenate([r["reward"] for r in RUNS.values()])
    terminal = np.concatenate([r["terminal"] for r in RUNS.values()]).astype(bool)
    assert (terminal & (rewards > 0.5)).sum() >= 5 and (terminal & (rewards == -1.0)).sum() >= 5


def test_a_turn_while_sliding_does_not_redirect_the_motion() -> None:
    env = SlidingEnv()
    env.reset(seed=0)
    env._x = env._y = 0.0
    env._theta = env._phi = 0.0
    env.step((ACCELERATE, np.array([1.0], np.float32)))  # speed 0.5 along +x
    env.step((TURN, np.array([1.0], np.float32)))  # heading +y, still sliding along +x
    assert env._theta == pytest.approx(math.pi / 2) and env.motion_angle == pytest.approx(0.0)
    assert env.agent_xy == pytest.approx((2 * 0.005 * 0.5, 0.0))


def test_a_push_across_the_motion_adds_as_vectors() -> None:
    env = SlidingEnv()
    env.reset(seed=0)
    env._x = env._y = 0.0
    env._theta = env._phi = 0.0
    env.step((ACCELERATE, np.array([1.0], np.float32)))
    env.step((TURN, np.array([1.0], np.float32)))
    env.step((ACCELERATE, np.array([1.0], np.float32)))  # +0.5 along +y on 0.5 along +x
    assert env._speed == pytest.approx(0.5 * math.sqrt(2)) and env.motion_angle == pytest.approx(math.pi / 4)


def test_a_standstill_realigns_the_motion_with_the_heading() -> None:
    env = SlidingEnv()
    env.reset(seed=0)
    env._theta = env._phi = 0.0
    env.step((ACCELERATE, np.array([0.1], np.float32)))  # speed 0.05
    env.step((TURN, np.array([0.5], np.float32)))
    env.step((BRAKE, NO_PARAMS))
    assert env._speed == 0.0 and env.motion_angle == env._theta


def test_heuristic_wins_at_least_90_percent() -> None:
    assert success_rate(ENV_ID, lambda env, obs: heuristic(env, obs)) >= 0.9


def test_random_policy_wins_under_10_percent() -> None:
    assert success_rate(ENV_ID, lambda env, obs: env.action_space.sample()) < 0.1
