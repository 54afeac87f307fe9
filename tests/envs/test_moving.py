"""Moving-v0: gym-hybrid's trajectories (fixtures, recorded as :mod:`hybrid_fixtures` says: 6 wins and 13 exits
from the field in 1,301 rows), its ACCELERATE / TURN / BRAKE formulas, rewards, episode ends and the baselines."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from episodes import success_rate
from hybrid_fixtures import action, placer
from replay import load_runs, replay

import hierac_envs.moving as mv
from hierac_envs.moving import ACCELERATE, BRAKE, TURN, MovingEnv, heuristic, stopping_distance

ENV_ID = "hierac_envs/Moving-v0"
NO_PARAMS = np.zeros(0, np.float32)
RUNS = load_runs("moving")


@pytest.mark.parametrize("run", sorted(RUNS))
def test_matches_gym_hybrid_trajectory(run: int) -> None:
    record = RUNS[run]
    assert replay(MovingEnv(), record, action, placer(record)) == len(record["reward"])


def placed(xy: tuple[float, float], theta: float, speed: float, target: tuple[float, float]) -> MovingEnv:
    env = MovingEnv()
    env.reset(seed=0)
    env._x, env._y = xy
    env._theta, env._speed = theta, speed
    env._target_x, env._target_y = target
    env._distance = math.dist(xy, target)
    return env


@pytest.mark.parametrize(("power", "applied"), [(0.6, 0.6), (1.5, 1.0), (-0.3, 0.0)])
def test_accelerate_adds_half_the_power_then_moves(power: float, applied: float) -> None:
    env = placed((0.0, 0.0), theta=0.3, speed=0.2, target=(0.5, 0.5))
    obs, reward, terminated, _, _ = env.step((ACCELERATE, np.array([power], np.float32)))
    speed = 0.2 + 0.5 * float(np.float32(applied))
    assert env._speed == pytest.approx(speed)
    assert env.agent_xy == pytest.approx((0.005 * speed * math.cos(0.3), 0.005 * speed * math.sin(0.3)))
    assert obs[2] == pytest.approx(speed) and not terminated


@pytest.mark.parametrize(("direction", "applied"), [(0.5, 0.5), (-1.0, -1.0), (3.0, 1.0)])
def test_turn_rotates_by_a_quarter_turn_per_unit_and_moves_along_the_new_heading(direction, applied) -> None:
    env = placed((0.0, 0.0), theta=6.0, speed=2.0, target=(0.5, 0.5))
    obs, *_ = env.step((TURN, np.array([direction], np.float32)))
    theta = (6.0 + math.pi / 2 * float(np.float32(applied))) % (2 * math.pi)
    assert env._theta == pytest.approx(theta) and 0.0 <= env._theta < 2 * math.pi
    assert env.agent_xy == pytest.approx((0.01 * math.cos(theta), 0.01 * math.sin(theta)))
    assert obs[3:5] == pytest.approx((math.cos(theta), math.sin(theta)), abs=1e-6)


@pytest.mark.parametrize(("speed", "after"), [(1.0, 0.9), (0.1, 0.0), (0.0999, 0.0), (0.05, 0.0), (0.0, 0.0)])
def test_brake_subtracts_a_tenth_and_stops_below_a_tenth(speed: float, after: float) -> None:
    env = placed((0.0, 0.0), theta=0.0, speed=speed, target=(0.5, 0.5))
    env.step((BRAKE, NO_PARAMS))
    assert env._speed == pytest.approx(after, abs=1e-12)
    assert after > 0.0 or env._speed == 0.0, "below 0.1 a BRAKE stops exactly (the win needs speed == 0)"
    assert env.agent_xy == pytest.approx((0.005 * after, 0.0))


def test_step_reward_is_the_distance_gained_minus_the_penalty() -> None:
    env = placed((0.0, 0.0), theta=0.0, speed=4.0, target=(0.5, 0.0))
    _, reward, *_ = env.step((ACCELERATE, np.zeros(1, np.float32)))
    assert reward == pytest.approx(0.02 - 0.001)


def test_stopping_in_the_target_area_wins() -> None:
    env = placed((0.0, 0.0), theta=0.0, speed=0.05, target=(0.08, 0.0))
    _, reward, terminated, truncated, info = env.step((BRAKE, NO_PARAMS))
    assert terminated and not truncated and info["success"] is True
    assert reward == pytest.approx(0.0 - 0.001 + 1.0)


def test_moving_through_the_target_area_does_not_win() -> None:
    env = placed((0.0, 0.0), theta=0.0, speed=0.3, target=(0.02, 0.0))
    obs, _, terminated, _, info = env.step((BRAKE, NO_PARAMS))
    assert not terminated and not info["success"] and obs[8] == 1.0  # in the area, but still moving


def test_leaving_the_field_ends_the_episode_with_minus_one() -> None:
    env = placed((0.999, 0.0), theta=0.0, speed=1.0, target=(0.0, 0.0))
    obs, reward, terminated, truncated, info = env.step((TURN, np.zeros(1, np.float32)))
    assert env.agent_xy[0] > 1.0
    assert terminated and not truncated and not info["success"] and reward == -1.0
    assert env.observation_space.contains(obs)


def test_the_200th_step_gives_minus_one_and_terminates() -> None:
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    env.unwrapped._target_x, env.unwrapped._target_y = 0.9, 0.9
    env.unwrapped._x, env.unwrapped._y = -0.9, -0.9  # far from the target, standing still
    env.unwrapped._distance = math.dist((-0.9, -0.9), (0.9, 0.9))
    for step in range(1, 201):
        obs, reward, terminated, truncated, _ = env.step((TURN, np.array([0.1], np.float32)))
        assert terminated == (step == 200)  # the time limit is part of the task: no bootstrap past it
        assert truncated == (step == 200)  # the registration's TimeLimit, on the same step
        assert reward == pytest.approx(-1.0 if step == 200 else -0.001)
        assert obs[9] == pytest.approx(step / 200)


def test_start_state_matches_gym_hybrid() -> None:
    env = gym.make(ENV_ID)
    for seed in range(300):
        obs, _ = env.reset(seed=seed)
        assert np.all(np.abs(obs[0:2]) <= 1.0) and np.all(np.abs(obs[5:7]) <= 0.9)
        assert obs[2] == 0.0 and obs[9] == 0.0 and 0.0 <= env.unwrapped._theta < 2 * math.pi


def test_observations_stay_in_bounds_under_random_play() -> None:
    env = gym.make(ENV_ID)
    env.action_space.seed(0)
    env.reset(seed=0)
    for _ in range(5000):
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        if terminated or truncated:
            env.reset()


def test_flat_out_acceleration_stays_in_bounds() -> None:
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    env.unwrapped._x = env.unwrapped._y = 0.0
    terminated = truncated = False
    while not (terminated or truncated):
        obs, _, terminated, truncated, _ = env.step((ACCELERATE, np.ones(1, np.float32)))
        assert env.observation_space.contains(obs)


def test_stopping_distance_matches_the_brake_dynamics() -> None:
    env = placed((0.0, 0.0), theta=0.0, speed=2.35, target=(0.9, 0.9))
    while env._speed > 0.0:
        env.step((BRAKE, NO_PARAMS))
    assert env.agent_xy[0] == pytest.approx(stopping_distance(2.35))


def test_invalid_option_index_raises() -> None:
    env = placed((0.0, 0.0), theta=0.0, speed=0.0, target=(0.5, 0.5))
    with pytest.raises(ValueError, match="BRAKE"):
        env.step((3, NO_PARAMS))


def test_heuristic_wins_at_least_90_percent() -> None:
    assert success_rate(ENV_ID, lambda env, obs: heuristic(env.unwrapped, obs)) >= 0.9


def test_random_policy_wins_under_10_percent() -> None:
    assert success_rate(ENV_ID, lambda env, obs: env.action_space.sample()) < 0.1


def test_constants_are_gym_hybrids() -> None:
    assert (mv.MAX_ACCELERATION, mv.MAX_TURN, mv.BRAKE_VALUE, mv.DELTA_T) == (0.5, math.pi / 2, 0.1, 0.005)
    assert (mv.TARGET_RADIUS, mv.STEP_PENALTY, mv.FIELD_HALF) == (0.1, 0.001, 1.0)
