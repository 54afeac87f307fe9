"""Goal-v0 and HardGoal-v0: gym-goal's trajectories (fixtures), HyAR's shot bands, the episode's ends.

Fixtures ``fixtures/goal.npz`` and ``fixtures/hard_goal.npz`` were recorded from cycraig/gym-goal at commit
8e142be (``gym_goal/envs/goal_env.py``, ``config.py``, ``util.py``; HyAR's copy in TJU-DRL-LAB/
self-supervised-rl is the same code), run under python 3.11 with numpy 2 and gymnasium 1.x standing in for
the old ``gym`` package (its ``spaces``; ``Env`` as a plain base class; ``seeding.np_random`` returning
gymnasium's generator with ``random_sample`` as its ``random``; pygame unused). Procedure: build
``GoalEnv()``, set its ``np_random`` to that generator for ``seed``, call ``reset()`` and step it with
actions from ``numpy.random.default_rng(200 + seed)``, resetting after each terminal step. Runs 0-2
(seeds 0-2, 200 steps): KICK-TO with probability 0.75 (x uniform in [-1, 17], so the aimed-at point (x, x)
is mostly on the pitch, y uniform in [-16, 16]; both rounded to float32), else a shot, for ``goal.npz``
with y uniform in [-7.5, 7.5] (some clipped), for ``hard_goal.npz`` one of HyAR's ten with p uniform in
[-1.05, 1.05], clipped to [-1, 1] and mapped as HyAR's ``pad_action`` and ``ScaledParameterisedActionWrapper``
do (in float64) before gym-goal's shot option gets y. Run 3 (seed 3, 230 steps): KICK-TO only, x uniform in
[0, 3]. Recorded per row: the 14 state features and the frame counter, the reward and the terminal flag.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from episodes import success_rate
from replay import load_runs, replay

from hierac_envs._goal_physics import GOAL_HALF_WIDTH, MAX_TIME
from hierac_envs.goal import SHOT_BANDS, SHOT_X, GoalEnv, HardGoalEnv, added_features, heuristic

RUNS = {"goal": load_runs("goal"), "hard_goal": load_runs("hard_goal")}
ENVS = {"goal": GoalEnv, "hard_goal": HardGoalEnv}


def _action(index: int, param: np.ndarray) -> tuple[int, np.ndarray]:
    return index, (param if index == 0 else param[:1]).astype(np.float32)


@pytest.mark.parametrize(("task", "run"), [(task, run) for task, runs in RUNS.items() for run in sorted(runs)])
def test_matches_gym_goal_trajectory(task: str, run: int) -> None:
    assert replay(ENVS[task](), RUNS[task][run], _action) > 250


def test_fixtures_hold_goals_long_actions_and_long_episodes() -> None:
    for runs in RUNS.values():
        rewards = np.concatenate([r["reward"] for r in runs.values()])
        frames = np.concatenate([r["frames"] for r in runs.values()])
        assert (rewards == 50).sum() >= 3 and (rewards < 0).sum() > 100 and frames.max() >= 200


@pytest.mark.parametrize(
    ("index", "p", "y"),
    [(1, 1.0, -7.01), (1, -1.0, -0.6 * 7.01), (5, 0.0, 0.8 * 7.01), (8, -0.7, 0.2 * 7.01), (10, 1.0, 0.6 * 7.01)],
)
def test_hard_goal_shots_aim_into_their_band(index: int, p: float, y: float) -> None:
    env = HardGoalEnv()
    env.reset(seed=0)
    tx, ty, shot = env._target(index, np.array([p], np.float32))
    assert (tx, shot) == (SHOT_X, True) and ty == pytest.approx(y, abs=1e-6)
    lo, hi = SHOT_BANDS[(index - 1) % 5]
    assert lo * GOAL_HALF_WIDTH - 1e-9 <= ty <= hi * GOAL_HALF_WIDTH + 1e-9


def test_kick_to_aims_at_x_x_as_gym_goal_does() -> None:
    env = GoalEnv()
    env.reset(seed=0)
    assert env._target(0, np.array([12.0, -5.0], np.float32)) == (12.0, 12.0, False)


def test_the_hundredth_step_ends_the_episode_without_acting() -> None:
    env = GoalEnv()
    env.reset(seed=0)
    env._time = MAX_TIME - 1
    before = env.sim.state()
    (state, frames), reward, terminated, _, info = env.step((0, np.array([1.0, 0.0], np.float32)))
    assert terminated and frames == 0 and info["frames"] == 0 and not info["success"]
    assert env.sim.state() == before and reward == pytest.approx(-env.sim.goal_distance())


def test_option_index_is_checked() -> None:
    with pytest.raises(ValueError, match="HardGoal-v0: option index must be in 0..10"):
        HardGoalEnv().step((11, np.zeros(1, np.float32)))


@pytest.mark.parametrize("env_id", ["hierac_envs/Goal-v0", "hierac_envs/HardGoal-v0"])
def test_random_play_rarely_scores(env_id: str) -> None:
    env = gym.make(env_id)
    env.action_space.seed(0)
    wins = 0
    for seed in range(100):
        env.reset(seed=seed)
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(env.action_space.sample())
            done = terminated or truncated
        wins += info["success"]
    assert wins <= 5


@pytest.mark.parametrize("env_id", ["hierac_envs/Goal-v0", "hierac_envs/HardGoal-v0"])
def test_heuristic_scores_about_half_the_time(env_id: str) -> None:
    assert 0.4 <= success_rate(env_id, heuristic, episodes=100) <= 0.7


@pytest.mark.parametrize("y", [-6.5, -1.5, 1.5, 5.25, 7.01])
def test_hard_goal_shot_at_inverts_the_bands(y: float) -> None:
    env = HardGoalEnv()
    env.reset(seed=0)
    index, param = env.shot_at(y)
    assert env._target(index, param)[1] == pytest.approx(y, abs=1e-5)


def test_hard_goal_has_no_shot_between_its_bands() -> None:
    with pytest.raises(ValueError, match="no shot aims at y = 0.5"):
        HardGoalEnv().shot_at(0.5)


def _state(keeper: tuple[float, float], ball: tuple[float, float]) -> np.ndarray:
    state = np.zeros(14)
    state[[5, 6]], state[[10, 11]] = keeper, ball
    return state


@pytest.mark.parametrize(
    ("keeper", "ball", "expected"),
    [
        # the line y = 15 - x through the keeper (15, 0) and the ball (10, 5) meets the goal line at y = -5
        ((15.0, 0.0), (10.0, 5.0), (-(0.5**0.5), 0.5**0.5, -5.0)),
        ((15.0, 0.0), (10.0, -10.0), (-(0.2**0.5), -(0.8**0.5), 10.0)),  # past the post, under the clip 14.02
        ((15.0, 0.0), (12.0, -12.0), (-3 / 153**0.5, -12 / 153**0.5, 14.02)),  # y = 20 there: clipped
        ((15.0, 0.0), (10.0, 10.0), (-(0.2**0.5), 0.8**0.5, -7.01)),  # y = -10: clipped at -7.01
        ((10.0, 0.0), (10.0, 3.0), (0.0, 1.0, -7.01)),  # one x: a post, as MP-DQN's keeper_projection
        ((10.0, 3.0), (10.0, 0.0), (0.0, -1.0, 7.01)),
        ((10.0, 3.0), (10.0, 3.0), (0.0, 0.0, 7.01)),  # the ball on the keeper: no direction
    ],
)
def test_added_features_are_the_published_wrappers(
    keeper: tuple[float, float], ball: tuple[float, float], expected: tuple[float, float, float]
) -> None:
    assert added_features(_state(keeper, ball)) == pytest.approx(expected)


@pytest.mark.parametrize("env", ["Goal", "HardGoal"])
def test_features_extend_the_faithful_observation(env: str) -> None:
    plain, featured = gym.make(f"hierac_envs/{env}-v0"), gym.make(f"hierac_envs/{env}Features-v0")
    plain.action_space.seed(0)
    observations = [(plain.reset(seed=7)[0], featured.reset(seed=7)[0])]
    for _ in range(3):
        action = plain.action_space.sample()
        observations.append((plain.step(action)[0], featured.step(action)[0]))
    for (state, frames), (extended, extended_frames) in observations:
        assert extended.shape == (17,) and frames == extended_frames
        np.testing.assert_array_equal(extended[:14], state)
        assert extended[14:] == pytest.approx(added_features(state.astype(np.float64)), abs=1e-5)
