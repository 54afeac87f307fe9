"""Football3Level-v0: the three-level action space, the action mask, SHOOT, and the rules shared with
HalfFieldFootball-v0."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import hierac_envs  # noqa: F401  (registers the ids)
from hierac_envs._football_physics import BALL_RADIUS, GOAL_LINE_X, PLAYER_RADIUS
from hierac_envs.football import (
    SHOOT_TARGETS_Y,
    Football3LevelEnv,
    HalfFieldFootballEnv,
    heuristic,
    heuristic_3level,
)

ENV_ID = "hierac_envs/Football3Level-v0"
TOUCHING = PLAYER_RADIUS + BALL_RADIUS + 0.05
LEFT, CENTRE, RIGHT = range(3)


def dash(power: float, direction: float):
    return 0, (0, np.array([power, direction], np.float32))


def turn(direction: float):
    return 0, (1, np.array([direction], np.float32))


def kick(power: float, direction: float):
    return 1, (0, np.array([power, direction], np.float32))


def shoot(where: int):
    return 1, (1, where)


def placed(player_xy, heading_deg, ball_xy, ball_velocity=(0.0, 0.0)):
    env = Football3LevelEnv()
    options = {"player_xy": player_xy, "heading_deg": heading_deg, "ball_xy": ball_xy, "ball_velocity": ball_velocity}
    obs, info = env.reset(seed=0, options=options)
    return env, obs, info


def state(env) -> tuple[float, ...]:
    p = env._physics
    return p.px, p.py, p.heading, p.bx, p.by, p.bvx, p.bvy


def test_action_space_is_the_trees_nested_one_of() -> None:
    def box(low, high):
        return spaces.Box(np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32)

    move = spaces.OneOf([box([0.0, -180.0], [100.0, 180.0]), box([-180.0], [180.0])])
    ball = spaces.OneOf([box([0.0, -180.0], [100.0, 180.0]), spaces.Discrete(3)])
    assert gym.make(ENV_ID).action_space == spaces.OneOf([move, ball])


def test_mask_on_reset_and_every_step_follows_kickable() -> None:
    env = gym.make(ENV_ID)
    obs, info = env.reset(seed=0)
    seen = set()
    for _ in range(400):
        mask = info["action_masks"]["action"]
        assert mask.dtype == np.bool_ and mask.shape == (2,) and mask[0]
        assert bool(mask[1]) == (obs[16] == 1.0)
        seen.add(bool(mask[1]))
        obs, _, terminated, truncated, info = env.step(heuristic_3level(env, obs))
        if terminated or truncated:
            obs, info = env.reset()
    assert seen == {True, False}, "the heuristic should meet both a masked and an unmasked ball branch"


def test_ball_branch_masked_when_far_unmasked_when_kickable() -> None:
    _, _, info = placed((20.0, 0.0), 0.0, (25.0, 0.0))
    assert info["action_masks"]["action"].tolist() == [True, False]
    _, _, info = placed((25.0 - TOUCHING, 0.0), 0.0, (25.0, 0.0))
    assert info["action_masks"]["action"].tolist() == [True, True]


@pytest.mark.parametrize("action", [kick(100.0, 0.0), shoot(LEFT), shoot(CENTRE)], ids=["kick", "shoot-left", "shoot"])
def test_masked_ball_branch_does_nothing(action) -> None:
    # a moving player and ball, not kickable: the ball action is a wait, exactly like DASH(0)
    args = ((20.0, 0.0), 30.0, (21.5, 0.0), (0.5, 0.2))
    masked, _, _ = placed(*args)
    waiting, _, _ = placed(*args)
    _, _, _, _, info = masked.step(dash(50.0, 0.0))
    waiting.step(dash(50.0, 0.0))
    assert not info["action_masks"]["action"][1]
    out_masked = masked.step(action)
    out_waiting = waiting.step(dash(0.0, 0.0))
    assert state(masked) == state(waiting)
    np.testing.assert_array_equal(out_masked[0], out_waiting[0])
    assert out_masked[1:4] == out_waiting[1:4]


@pytest.mark.parametrize(("where", "target_y"), list(enumerate(SHOOT_TARGETS_Y)), ids=["left", "centre", "right"])
def test_shoot_sends_the_ball_at_that_part_of_the_goal(where: int, target_y: float) -> None:
    # left is +y: the attacker faces the goal (+x) and y is up
    env, _, _ = placed((35.0 - TOUCHING, -3.0), 0.0, (35.0, -3.0))
    _, _, terminated, _, _ = env.step(shoot(where))
    _, _, _, bx, by, bvx, bvy = state(env)
    assert math.atan2(bvy, bvx) == pytest.approx(math.atan2(target_y - by, GOAL_LINE_X - bx), abs=1e-6)
    for _ in range(30):
        if terminated:
            break
        _, _, terminated, _, info = env.step(turn(0.0))
    assert terminated and info["success"] is True


def test_shoot_allows_for_the_balls_own_velocity() -> None:
    # the ball rolls across the player's front; the shot still leaves straight at the left target
    env, _, _ = placed((30.0 - TOUCHING, 0.0), 0.0, (30.0, 0.0), ball_velocity=(0.0, -0.6))
    env.step(shoot(LEFT))
    _, _, _, bx, by, bvx, bvy = state(env)
    assert math.atan2(bvy, bvx) == pytest.approx(math.atan2(SHOOT_TARGETS_Y[LEFT] - by, GOAL_LINE_X - bx), abs=1e-6)


def test_same_rules_and_physics_as_the_flat_env() -> None:
    # the same moves in both trees give the same trajectory, rewards and ends
    flat, three = HalfFieldFootballEnv(), Football3LevelEnv()
    obs_flat, _ = flat.reset(seed=5)
    obs_three, _ = three.reset(seed=5)
    for _ in range(500):
        action = heuristic(flat, obs_flat)
        option, params = action
        translated = (0, (option, params)) if option < 2 else (1, (0, params))
        obs_flat, r_flat, t_flat, _, i_flat = flat.step(action)
        obs_three, r_three, t_three, _, i_three = three.step(translated)
        np.testing.assert_array_equal(obs_flat, obs_three)
        assert (r_flat, t_flat, i_flat["success"]) == (r_three, t_three, i_three["success"])
        if t_flat:
            break
    assert i_flat["success"]


def test_invalid_actions_are_reported() -> None:
    env, _, _ = placed((25.0 - TOUCHING, 0.0), 0.0, (25.0, 0.0))
    with pytest.raises(ValueError, match="SHOOT"):
        env.step(shoot(3))
    with pytest.raises(ValueError, match="action must be"):
        env.step((2, (0, np.zeros(2, np.float32))))


def test_heuristic_never_sends_a_masked_action() -> None:
    # its success rate (with the random policy's) is measured in test_football.py
    env = gym.make(ENV_ID)
    for seed in range(20):
        obs, info = env.reset(seed=seed)
        terminated = truncated = False
        while not (terminated or truncated):
            action = heuristic_3level(env, obs)
            assert info["action_masks"]["action"][action[0]]
            obs, _, terminated, truncated, info = env.step(action)
        assert info["success"]
