"""ChaseAttack-v0: RUSH, the runner's flight and walls, ATTACK hit conditions, lives, respawns, baselines."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from episodes import success_rate

import hierac_envs.chase_attack as ca
from hierac_envs.chase_attack import ATTACK, RUSH, ChaseAttackEnv, heuristic

ENV_ID = "hierac_envs/ChaseAttack-v0"


def act(option: int, direction: float) -> tuple[int, np.ndarray]:
    return option, np.array([direction], np.float32)


def placed(agent: tuple[float, float], runner: tuple[float, float], seed: int = 0) -> ChaseAttackEnv:
    env = ChaseAttackEnv()
    env.reset(seed=seed)
    env._agent_x, env._agent_y = agent
    env._runner_x, env._runner_y = runner
    env._distance = math.dist(agent, runner)
    return env


def test_rush_moves_the_agent_exactly_the_rush_distance() -> None:
    env = placed(agent=(0.0, 0.0), runner=(0.9, 0.9))
    obs, *_ = env.step(act(RUSH, 2.0))
    d = float(np.float32(2.0))
    assert env.agent_xy == pytest.approx((0.06 * math.cos(d), 0.06 * math.sin(d)), abs=1e-12)
    assert obs[0:2] == pytest.approx(env.agent_xy, abs=1e-6)


def test_rush_is_stopped_by_the_walls() -> None:
    env = placed(agent=(-0.98, 0.0), runner=(0.9, 0.9))
    env.step(act(RUSH, math.pi))
    assert env.agent_xy[0] == -1.0


def test_runner_flees_within_30_degrees_of_straight_away() -> None:
    env = placed(agent=(0.0, 0.0), runner=(0.3, 0.0))
    deviations = []
    for _ in range(300):
        env._agent_x, env._agent_y, env._runner_x, env._runner_y = 0.0, 0.0, 0.3, 0.0
        env._distance = 0.3
        env.step(act(RUSH, math.pi))  # the agent steps to (-0.06, 0)
        away = math.atan2(0.0, 0.3 + 0.06)
        dx, dy = env._runner_x - 0.3, env._runner_y
        assert math.hypot(dx, dy) == pytest.approx(ca.RUNNER_DISTANCE)
        deviations.append(math.atan2(dy, dx) - away)
    assert max(np.abs(deviations)) <= math.radians(30) + 1e-9
    assert min(deviations) < math.radians(-25) and max(deviations) > math.radians(25), "uses the whole range"


def test_runner_slides_along_a_wall() -> None:
    env = placed(agent=(0.7, 0.0), runner=(1.0, 0.0))
    for _ in range(50):
        env._agent_x, env._agent_y, env._runner_x, env._runner_y = 0.7, 0.0, 1.0, 0.0
        env.step(act(ATTACK, math.pi))  # a harmless attack away from the runner: the agent stays put
        assert env._runner_x == 1.0 and abs(env._runner_y) <= ca.RUNNER_DISTANCE * math.sin(math.radians(30)) + 1e-12


def test_runner_never_leaves_the_field() -> None:
    env = gym.make(ENV_ID)
    env.action_space.seed(0)
    env.reset(seed=0)
    for _ in range(4000):
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs) and np.all(np.abs(obs[2:4]) <= 1.0)
        if terminated or truncated:
            env.reset()


@pytest.mark.parametrize(
    ("distance", "aim_error_deg", "hit"),
    [(0.24, 0.0, True), (0.24, 19.0, True), (0.24, -19.0, True), (0.24, 21.0, False), (0.24, -21.0, False),
     (0.26, 0.0, False), (0.25, 0.0, True)],
)  # fmt: skip
def test_attack_hits_only_within_range_and_angle(distance: float, aim_error_deg: float, hit: bool) -> None:
    bearing = 2.5
    runner = (0.1 + distance * math.cos(bearing), 0.1 + distance * math.sin(bearing))
    env = placed(agent=(0.1, 0.1), runner=runner)
    env._distance = distance  # exactly, not through rounding
    _, reward, terminated, _, info = env.step(act(ATTACK, bearing + math.radians(aim_error_deg)))
    assert info["hit"] is hit and not terminated
    assert info["lives"] == (ca.RUNNER_LIVES - 1 if hit else ca.RUNNER_LIVES)
    assert env.agent_xy == (0.1, 0.1), "ATTACK does not move the agent"
    if hit:
        assert reward == ca.HIT_REWARD
        assert info["distance"] >= ca.RESPAWN_MIN_DISTANCE


def test_attack_across_the_angle_wrap_hits() -> None:
    env = placed(agent=(0.0, 0.0), runner=(-0.2, 0.001))  # bearing just below pi
    assert env.step(act(ATTACK, -math.pi + 0.1))[4]["hit"]


def test_three_hits_win_and_each_respawn_is_far() -> None:
    env = placed(agent=(0.0, 0.0), runner=(0.2, 0.0))
    for hit in range(1, ca.RUNNER_LIVES + 1):
        _, reward, terminated, _, info = env.step(act(ATTACK, math.atan2(env._runner_y, env._runner_x)))
        assert info["hit"] and info["lives"] == ca.RUNNER_LIVES - hit
        assert terminated == info["success"] == (hit == ca.RUNNER_LIVES)
        assert reward == (ca.FINAL_HIT_REWARD if hit == ca.RUNNER_LIVES else ca.HIT_REWARD)
        if not terminated:
            assert math.dist(env.agent_xy, (env._runner_x, env._runner_y)) >= ca.RESPAWN_MIN_DISTANCE
            env._runner_x, env._runner_y = 0.0, -0.2  # bring it back in reach
            env._distance = 0.2
    assert ca.FINAL_HIT_REWARD > ca.HIT_REWARD


def test_respawns_are_at_least_08_away_and_in_the_field() -> None:
    env = placed(agent=(0.9, -0.9), runner=(0.9, -0.8))
    for _ in range(500):
        env._agent_x, env._agent_y = env.np_random.uniform(-1.0, 1.0, size=2)
        env._respawn_runner()
        assert env._distance >= ca.RESPAWN_MIN_DISTANCE and abs(env._runner_x) <= 1 and abs(env._runner_y) <= 1


def test_shaping_rewards_closing_in() -> None:
    env = placed(agent=(0.0, 0.0), runner=(0.8, 0.0))
    _, reward, *_ = env.step(act(RUSH, 0.0))
    assert reward == pytest.approx(0.8 - env._distance)
    assert reward > 0.0


def test_time_limit_truncates_at_200_steps_without_a_loss_state() -> None:
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    for step in range(1, 201):
        _, _, terminated, truncated, info = env.step(act(ATTACK, 0.0 if step % 2 else math.pi))
        assert not terminated and truncated == (step == 200)


def test_invalid_option_index_raises() -> None:
    env = placed(agent=(0.0, 0.0), runner=(0.5, 0.5))
    with pytest.raises(ValueError, match="RUSH"):
        env.step((5, np.zeros(1, np.float32)))


def test_heuristic_wins_at_least_90_percent() -> None:
    assert success_rate(ENV_ID, lambda env, obs: heuristic(env.unwrapped, obs)) >= 0.9


def test_random_policy_wins_under_10_percent() -> None:
    assert success_rate(ENV_ID, lambda env, obs: env.action_space.sample()) < 0.1
