"""HalfFieldFootball-v0: action space, RoboCup-like mechanics on real pymunk, rules, reward, heuristic, render."""

from __future__ import annotations

import importlib.util
import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.error import DependencyNotInstalled

import hierac_envs  # noqa: F401  (registers the ids)
from hierac_envs._canvas import AGENT_RGB, TARGET_RGB
from hierac_envs._football_physics import (
    BALL_DECAY,
    BALL_RADIUS,
    GOAL_HALF_WIDTH,
    GOAL_LINE_X,
    KICK_POWER_RATE,
    PLAYER_DECAY,
    PLAYER_RADIUS,
    POST_RADIUS,
)
from hierac_envs.football import (
    BALL_TO_GOAL_REWARD,
    GOAL_REWARD,
    KICKABLE_BONUS,
    UNTOUCHED_LIMIT,
    HalfFieldFootballEnv,
    heuristic,
    heuristic_3level,
)

ENV_ID = "hierac_envs/HalfFieldFootball-v0"
ENV_ID_3LEVEL = "hierac_envs/Football3Level-v0"  # its success rates are measured here too, by the same loop
N_EPISODES = 200
TOUCHING = PLAYER_RADIUS + BALL_RADIUS + 0.05  # centre distance of a ball just in front of the player


def dash(power: float, direction: float) -> tuple[int, np.ndarray]:
    return 0, np.array([power, direction], np.float32)


def turn(direction: float) -> tuple[int, np.ndarray]:
    return 1, np.array([direction], np.float32)


def kick(power: float, direction: float) -> tuple[int, np.ndarray]:
    return 2, np.array([power, direction], np.float32)


def placed(player_xy, heading_deg, ball_xy, ball_velocity=(0.0, 0.0), env=None):
    """An unwrapped env with the bodies where a test wants them."""
    env = env or HalfFieldFootballEnv()
    options = {"player_xy": player_xy, "heading_deg": heading_deg, "ball_xy": ball_xy, "ball_velocity": ball_velocity}
    obs, info = env.reset(seed=0, options=options)
    return env, obs, info


def world(env: HalfFieldFootballEnv) -> tuple[float, float, float, float, float, float, float]:
    """player x, y, heading (deg), ball x, y, ball vx, vy (m/step)."""
    p = env._physics
    return p.px, p.py, math.degrees(p.heading), p.bx, p.by, p.bvx, p.bvy


def win_rate(env_id: str, policy) -> float:
    """Success rate over seeds 0..199 through ``gymnasium.make`` (the env's docstring quotes these)."""
    env = gym.make(env_id)
    wins = 0
    for seed in range(N_EPISODES):
        obs, info = env.reset(seed=seed)
        env.action_space.seed(seed)
        terminated = truncated = False
        while not (terminated or truncated):
            obs, _, terminated, truncated, info = env.step(policy(env, obs))
        wins += info["success"]
    env.close()
    return wins / N_EPISODES


def test_action_space_is_the_trees_nested_one_of() -> None:
    box2 = spaces.Box(np.array([0.0, -180.0], np.float32), np.array([100.0, 180.0], np.float32), dtype=np.float32)
    box1 = spaces.Box(np.array([-180.0], np.float32), np.array([180.0], np.float32), dtype=np.float32)
    assert gym.make(ENV_ID).action_space == spaces.OneOf([box2, box1, box2])


def test_dash_moves_along_the_body_relative_direction_without_turning() -> None:
    env, _, _ = placed((20.0, 0.0), 90.0, (40.0, 20.0))  # facing +y
    moved = []
    for _ in range(12):
        x0 = world(env)[0]
        obs, *_ = env.step(dash(100.0, -90.0))  # 90 deg to the right of the body: world +x
        moved.append(world(env)[0] - x0)
    # rcssserver: v += 0.006 * power, move v, v *= 0.4, so the moves are 0.6, 0.84, 0.936, ... -> 1 m/step
    expected = [0.6 * sum(PLAYER_DECAY**k for k in range(n + 1)) for n in range(12)]
    np.testing.assert_allclose(moved, expected, atol=1e-9)
    px, py, heading, *_ = world(env)
    assert py == pytest.approx(0.0, abs=1e-9) and heading == pytest.approx(90.0)
    np.testing.assert_allclose(obs[2:4], [expected[-1] * PLAYER_DECAY / 0.4, 0.0], atol=1e-6)  # decayed velocity


def test_dash_power_and_decay() -> None:
    env, _, _ = placed((20.0, 0.0), 0.0, (40.0, 20.0))
    env.step(dash(50.0, 45.0))
    px, py, *_ = world(env)
    assert math.hypot(px - 20.0, py) == pytest.approx(0.3) and math.atan2(py, px - 20.0) == pytest.approx(math.pi / 4)
    env.step(turn(0.0))  # coasting: the player moves its decayed velocity and slows again
    assert math.hypot(world(env)[0] - 20.0, world(env)[1]) == pytest.approx(0.3 + 0.3 * PLAYER_DECAY)


def test_dash_parameters_are_clipped() -> None:
    a, _, _ = placed((20.0, 0.0), 0.0, (40.0, 20.0))
    b, _, _ = placed((20.0, 0.0), 0.0, (40.0, 20.0))
    a.step(dash(500.0, 400.0))
    b.step(dash(100.0, 180.0))
    assert world(a) == pytest.approx(world(b))


def test_turn_turns_the_body_and_wraps() -> None:
    env, _, _ = placed((20.0, 0.0), 170.0, (40.0, 20.0))
    obs, *_ = env.step(turn(30.0))
    assert world(env)[2] == pytest.approx(-160.0)
    np.testing.assert_allclose(obs[4:6], [math.cos(math.radians(-160)), math.sin(math.radians(-160))], atol=1e-6)
    assert world(env)[:2] == (20.0, 0.0)


def test_kick_does_nothing_unless_kickable() -> None:
    env, obs, _ = placed((20.0, 0.0), 0.0, (22.0, 0.0))  # gap 1.59 m > 0.7 m
    assert obs[16] == 0.0
    env.step(kick(100.0, 0.0))
    assert world(env)[3:] == (22.0, 0.0, 0.0, 0.0)


def test_kick_sends_the_ball_along_the_body_relative_direction_at_full_power() -> None:
    # ball touching, straight ahead of a player facing +y; kick 45 deg to the right: world 45 deg
    env, obs, _ = placed((20.0, 0.0), 90.0, (20.0, PLAYER_RADIUS + BALL_RADIUS + 1e-9))
    assert obs[16] == 1.0
    env.step(kick(100.0, -45.0))
    *_, bvx, bvy = world(env)
    assert math.hypot(bvx, bvy) == pytest.approx(100.0 * KICK_POWER_RATE * BALL_DECAY)  # 3 m/step, decayed
    assert math.degrees(math.atan2(bvy, bvx)) == pytest.approx(45.0)


def test_kick_power_falls_off_with_the_balls_angle_and_distance() -> None:
    # ball 90 deg to the left at half the kickable margin: 1 - 0.25 * 90/180 - 0.25 * 0.5 = 0.75
    gap = 0.35
    env, _, _ = placed((20.0, 0.0), 0.0, (20.0, PLAYER_RADIUS + BALL_RADIUS + gap))
    env.step(kick(60.0, 90.0))
    *_, bvx, bvy = world(env)
    assert math.hypot(bvx, bvy) == pytest.approx(60.0 * KICK_POWER_RATE * 0.75 * BALL_DECAY)
    assert math.degrees(math.atan2(bvy, bvx)) == pytest.approx(90.0)


@pytest.mark.parametrize("offset", np.linspace(-0.16, 0.16, 17))
def test_posts_deflect_full_power_shots(offset: float) -> None:
    # a 3 m/step shot at the upper post from 7.5 m: step ends at 48, 50.8, 53.5 m would skip a 0.06 m post
    y = GOAL_HALF_WIDTH + offset
    env, _, _ = placed((45.0 - TOUCHING, y), 0.0, (45.0, y))
    env.step(kick(100.0, 0.0))
    bvx0 = world(env)[5]
    closest = math.inf
    for _ in range(3):
        *_, bx, by, bvx, bvy = world(env)
        closest = min(closest, math.hypot(bx - GOAL_LINE_X, by - GOAL_HALF_WIDTH))
        _, _, terminated, _, _ = env.step(turn(0.0))
        if terminated:
            break
    *_, bx, by, bvx, bvy = world(env)
    assert closest >= BALL_RADIUS + POST_RADIUS - 0.005, "the ball overlapped the post"
    assert abs(bvy) > 0.05 or bvx < 0.0, f"the ball went through the post unchanged ({bvx0} -> {bvx}, {bvy})"
    if abs(offset) < 0.02:
        assert bvx < 0.0, "a head-on shot should bounce back"


def test_a_ball_shot_into_the_player_stops_on_it() -> None:
    # inelastic player-ball contact; the contact lasts several uneven substeps without blowing up
    env, _, _ = placed((30.0, 0.0), 180.0, (25.0, 0.0), ball_velocity=(3.0, 0.0))
    for _ in range(6):
        env.step(turn(0.0))
        px, _, _, bx, _, bvx, bvy = world(env)
        assert px - bx >= PLAYER_RADIUS + BALL_RADIUS - 0.005
    assert math.hypot(bvx, bvy) < 0.05


def test_running_into_the_ball_pushes_it_and_only_the_ball_scores() -> None:
    env, _, _ = placed((45.0, 0.0), 0.0, (30.0, 20.0))
    for _ in range(12):  # the player runs through the goal mouth, the ball stays put: no goal
        _, _, terminated, _, info = env.step(dash(100.0, 0.0))
        assert not terminated
    assert world(env)[0] > GOAL_LINE_X + 1.0
    env, _, _ = placed((50.0, 0.0), 0.0, (51.5, 0.0))
    for _ in range(4):  # dribbled in by running into it: the ball crosses the line, a goal
        _, reward, terminated, _, info = env.step(dash(100.0, 0.0))
        if terminated:
            break
    assert terminated and info["success"] is True and reward > GOAL_REWARD


def test_goal_ends_the_episode_with_success_and_five() -> None:
    env, _, _ = placed((50.0 - TOUCHING, 1.0), 0.0, (50.0, 1.0))
    _, reward, terminated, truncated, info = env.step(kick(100.0, 0.0))
    assert terminated and not truncated and info["success"] is True
    # no approach term (the ball started kickable); the ball's distance counts to its crossing point (52.5, 1)
    assert reward == pytest.approx(GOAL_REWARD + BALL_TO_GOAL_REWARD * (math.hypot(2.5, 1.0) - 1.0))


@pytest.mark.parametrize(
    ("ball_xy", "direction"),
    [((50.0, 10.0), 0.0), ((20.0, 33.5), 90.0), ((0.8, 0.0), 180.0), ((51.0, 7.5), 0.0)],
    ids=["wide-of-goal", "side-line", "half-way-line", "just-outside-post"],
)
def test_ball_leaving_the_pitch_ends_without_success(ball_xy, direction) -> None:
    rad = math.radians(direction)
    player = (ball_xy[0] - TOUCHING * math.cos(rad), ball_xy[1] - TOUCHING * math.sin(rad))
    env, _, _ = placed(player, direction, ball_xy)
    terminated = False
    for _ in range(3):
        _, _, terminated, _, info = env.step(kick(100.0, 0.0) if not terminated else turn(0.0))
        if terminated:
            break
    assert terminated and info["success"] is False


def test_untouched_for_100_steps_ends_the_episode() -> None:
    env, _, _ = placed((10.0, 0.0), 0.0, (30.0, 0.0))
    for step in range(1, UNTOUCHED_LIMIT + 1):
        obs, _, terminated, truncated, info = env.step(turn(5.0))
        assert terminated == (step == UNTOUCHED_LIMIT) and not truncated
    assert info["success"] is False and obs[17] == 1.0


def test_a_kick_restarts_the_untouched_count() -> None:
    env, _, _ = placed((30.0 - TOUCHING, 0.0), 0.0, (30.0, 0.0))
    for _ in range(UNTOUCHED_LIMIT - 1):
        env.step(turn(0.0))
    obs, _, terminated, _, _ = env.step(kick(10.0, 0.0))
    assert not terminated and obs[17] == 0.0


def test_approach_reward_and_kickable_bonus() -> None:
    env, _, _ = placed((20.0, 0.0), 0.0, (22.0, 0.0))
    _, reward, *_ = env.step(dash(100.0, 0.0))  # 0.6 m closer; the gap is still 0.99 m
    assert reward == pytest.approx(0.1 * 0.6)
    _, reward, *_ = env.step(dash(0.0, 0.0))  # coasts 0.24 m: gap 0.75 m, still not kickable
    assert reward == pytest.approx(0.1 * 0.24)
    obs, reward, *_ = env.step(dash(0.0, 0.0))  # coasts 0.096 m: kickable
    assert obs[16] == 1.0 and reward == pytest.approx(0.1 * 0.096 + KICKABLE_BONUS)
    _, reward, *_ = env.step(dash(20.0, 180.0))  # walking away is no longer counted
    assert reward == 0.0


def test_observations_stay_in_the_space_at_the_walls() -> None:
    env = gym.make(ENV_ID)
    env.reset(seed=1, options={"player_xy": (50.0, 30.0)})
    for _ in range(120):  # into the corner behind the goal line, then along the walls
        obs, _, terminated, truncated, _ = env.step(dash(100.0, 45.0) if _ < 60 else dash(100.0, -150.0))
        assert env.observation_space.contains(obs)


def test_random_and_heuristic_observations_stay_in_the_space() -> None:
    env = gym.make(ENV_ID)
    env.action_space.seed(0)
    obs, _ = env.reset(seed=0)
    for i in range(3000):
        action = heuristic(env, obs) if (i // 300) % 2 else env.action_space.sample()
        obs, _, terminated, truncated, _ = env.step(action)
        assert obs.dtype == np.float32 and env.observation_space.contains(obs), obs
        if terminated or truncated:
            obs, _ = env.reset()


def test_reset_is_deterministic_after_contacts() -> None:
    # a reset env (pymunk contacts cached from the last episode) behaves like a fresh one
    def heuristic_run(env: gym.Env, seed: int) -> list[np.ndarray]:
        obs, _ = env.reset(seed=seed)
        trace = [obs]
        for _ in range(150):
            obs, _, terminated, truncated, _ = env.step(heuristic(env, obs))
            trace.append(obs)
            if terminated or truncated:
                break
        return trace

    used = gym.make(ENV_ID)
    heuristic_run(used, 3)
    np.testing.assert_array_equal(heuristic_run(used, 7), heuristic_run(gym.make(ENV_ID), 7))


def test_invalid_actions_are_reported() -> None:
    env, _, _ = placed((20.0, 0.0), 0.0, (30.0, 0.0))
    with pytest.raises(ValueError, match="option index"):
        env.step((3, np.zeros(2, np.float32)))
    with pytest.raises(ValueError, match="NaN"):
        env.step(dash(float("nan"), 0.0))


BOTH_ENVS = pytest.mark.parametrize(
    ("env_id", "policy"), [(ENV_ID, heuristic), (ENV_ID_3LEVEL, heuristic_3level)], ids=["flat", "3level"]
)


@BOTH_ENVS
def test_heuristic_wins_at_least_90_percent(env_id: str, policy) -> None:
    assert win_rate(env_id, policy) >= 0.9


@BOTH_ENVS
def test_random_policy_wins_under_10_percent(env_id: str, policy) -> None:
    assert win_rate(env_id, lambda env, obs: env.action_space.sample()) < 0.1


def test_rgb_array_frame_shows_pitch_player_and_ball() -> None:
    env = gym.make(ENV_ID, render_mode="rgb_array")
    env.reset(seed=0, options={"player_xy": (30.0, -5.0), "ball_xy": (31.0, -5.0)})
    env.step(kick(80.0, 10.0))
    frame = env.render()
    canvas = env.unwrapped.canvas
    assert frame.shape == (canvas.height, canvas.width, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) >= 6, "the frame is (nearly) blank"
    col, row = canvas.world_to_px(env.unwrapped.agent_xy)
    assert tuple(frame[row, col]) == AGENT_RGB
    col, row = canvas.world_to_px((env.unwrapped._physics.bx, env.unwrapped._physics.by))
    assert tuple(frame[row, col]) == TARGET_RGB


@pytest.mark.skipif(importlib.util.find_spec("pygame") is not None, reason="pygame is installed")
def test_human_mode_without_pygame_says_so() -> None:
    with pytest.raises(DependencyNotInstalled, match="pygame"):
        gym.make(ENV_ID, render_mode="human")
