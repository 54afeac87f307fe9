"""API checks over every registered ``hierac_envs`` task: checker, determinism, info, vectorisation, render.

Render protocol that every env follows (so one test covers all five): the agent is drawn last, in
``hierac_envs._canvas.AGENT_RGB``; the unwrapped env exposes ``canvas`` (its ``_canvas.Canvas``) and
``agent_xy`` (the agent's world position), so ``canvas.world_to_px(agent_xy)`` is the agent's pixel.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import yaml
from gymnasium import spaces
from gymnasium.error import DependencyNotInstalled
from gymnasium.utils.env_checker import check_env
from gymnasium.utils.passive_env_checker import env_render_passive_checker

import hierac_envs  # noqa: F401  (registers the ids)
from hierac import load_tree
from hierac_envs._canvas import AGENT_RGB

TREES = Path(__file__).resolve().parents[2] / "action_trees"

# (id, module, action tree file)
TASKS = [
    ("hierac_envs/CatchingPoint-v0", "hierac_envs.catching_point", "catching_point.yaml"),
    ("hierac_envs/Moving-v0", "hierac_envs.moving", "moving.yaml"),
    ("hierac_envs/Sliding-v0", "hierac_envs.moving", "sliding.yaml"),
    ("hierac_envs/ChaseAttack-v0", "hierac_envs.chase_attack", "chase_attack.yaml"),
    ("hierac_envs/HalfFieldFootball-v0", "hierac_envs.football", "half_field_football.yaml"),
    ("hierac_envs/Football3Level-v0", "hierac_envs.football", "football_3level.yaml"),
    ("hierac_envs/Platform-v0", "hierac_envs.platform", "platform.yaml"),
    ("hierac_envs/Goal-v0", "hierac_envs.goal", "goal.yaml"),
    ("hierac_envs/HardGoal-v0", "hierac_envs.goal", "hard_goal.yaml"),
    ("hierac_envs/GoalFeatures-v0", "hierac_envs.goal", "goal.yaml"),
    ("hierac_envs/HardGoalFeatures-v0", "hierac_envs.goal", "hard_goal.yaml"),
    ("hierac_envs/HardMove-v0", "hierac_envs.hard_move", "hard_move.yaml"),
    ("hierac_envs/HardMove10-v0", "hierac_envs.hard_move", "hard_move_10.yaml"),
    ("hierac_envs/HardMoveFactored-v0", "hierac_envs.hard_move", "hard_move_factored.yaml"),
    ("hierac_envs/HardMoveFactored10-v0", "hierac_envs.hard_move", "hard_move_factored_10.yaml"),
]


def _params(with_tree: bool = False) -> list[Any]:
    return [
        pytest.param(*((env_id, tree) if with_tree else (env_id,)), id=env_id[12:]) for env_id, _module, tree in TASKS
    ]


ENV_IDS = _params()
ENV_IDS_AND_TREES = _params(with_tree=True)
HAS_PYGAME = importlib.util.find_spec("pygame") is not None


def space_from_yaml_node(node: dict[str, Any] | None) -> spaces.Space:
    """The canonical space of an action-tree node (DESIGN.md §4), built straight from the YAML."""
    if node is None:
        return spaces.Box(low=0.0, high=0.0, shape=(0,), dtype=np.float32)
    if node["kind"] == "continuous":
        lows, highs = zip(*node["params"].values(), strict=True)
        return spaces.Box(low=np.array(lows, np.float32), high=np.array(highs, np.float32), dtype=np.float32)
    if node["kind"] == "product":  # the default space of a product node: a Tuple of its children's
        return spaces.Tuple(tuple(space_from_yaml_node(child) for child in node["children"].values()))
    options = node["options"]
    if all(child is None for child in options.values()):
        return spaces.Discrete(len(options))
    return spaces.OneOf(tuple(space_from_yaml_node(child) for child in options.values()))


@pytest.mark.parametrize(("env_id", "tree_file"), ENV_IDS_AND_TREES)
def test_action_space_is_the_trees_space(env_id: str, tree_file: str) -> None:
    tree = yaml.safe_load((TREES / tree_file).read_text())
    assert gym.make(env_id).action_space == space_from_yaml_node(tree["root"])


@pytest.mark.parametrize(("env_id", "tree_file"), ENV_IDS_AND_TREES)
def test_action_space_matches_hierac_tree(env_id: str, tree_file: str) -> None:
    assert gym.make(env_id).action_space == load_tree(TREES / tree_file).to_space()


# The render modes are checked below: check_env would also build render_mode="human", which needs pygame
# (gymnasium's own test suite skips the render check in check_env the same way).
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_check_env_unwrapped(env_id: str) -> None:
    check_env(gym.make(env_id).unwrapped, skip_render_check=True)


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.filterwarnings("ignore:.*is different from the unwrapped version")
def test_check_env_made(env_id: str) -> None:
    check_env(gym.make(env_id), skip_render_check=True)


def _rollout(env_id: str, seed: int, steps: int) -> list[tuple[Any, ...]]:
    env = gym.make(env_id)
    env.action_space.seed(seed)
    records: list[tuple[Any, ...]] = [env.reset(seed=seed)]
    for _ in range(steps):
        step = env.step(env.action_space.sample())
        records.append(step)
        if step[2] or step[3]:
            records.append(env.reset())
    env.close()
    return records


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_same_seed_same_trajectory(env_id: str) -> None:
    first, second = _rollout(env_id, seed=123, steps=400), _rollout(env_id, seed=123, steps=400)
    np.testing.assert_equal(first, second)
    other = _rollout(env_id, seed=124, steps=400)
    assert not np.array_equal(first[0][0], other[0][0]), "a different seed should give a different start"


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_info_success_on_reset_and_every_step(env_id: str) -> None:
    env = gym.make(env_id)
    env.action_space.seed(0)
    _, info = env.reset(seed=0)
    assert info["success"] is False
    for _ in range(300):
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        assert type(info["success"]) is bool
        assert not info["success"] or terminated, "success is only reported on the terminating step"
        if terminated or truncated:
            _, info = env.reset()
            assert info["success"] is False


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_option_index_may_be_python_or_numpy_int(env_id: str) -> None:
    env = gym.make(env_id)
    env.action_space.seed(0)
    env.reset(seed=0)
    for as_int in (int, np.int64, np.int32):
        if isinstance(env.action_space, spaces.Tuple):  # a product root of OneOf children: each child's index
            actions = [tuple((as_int(option), params) for option, params in env.action_space.sample())]
        else:
            actions = [(as_int(option), subspace.sample()) for option, subspace in enumerate(env.action_space.spaces)]
        for action in actions:
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()


@pytest.mark.parametrize("mode", ["sync", "async"])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_make_vec_steps(env_id: str, mode: str) -> None:
    envs = gym.make_vec(env_id, num_envs=2, vectorization_mode=mode)
    try:
        envs.action_space.seed(0)
        obs, infos = envs.reset(seed=0)
        assert envs.observation_space.contains(obs)
        assert "success" in infos
        for _ in range(5):
            obs, rewards, terminated, truncated, infos = envs.step(envs.action_space.sample())
            assert envs.observation_space.contains(obs)
            assert rewards.shape[0] == terminated.shape[0] == truncated.shape[0] == 2
            assert "success" in infos
    finally:
        envs.close()


def _agent_pixel(env: gym.Env) -> tuple[int, int]:
    unwrapped = env.unwrapped
    assert hasattr(unwrapped, "canvas") and hasattr(unwrapped, "agent_xy"), (
        f"{env.spec.id if env.spec else env}: the render test needs `canvas` (a _canvas.Canvas) and `agent_xy` "
        "on the unwrapped env, see the docstring of tests/envs/test_registry.py"
    )
    return unwrapped.canvas.world_to_px(unwrapped.agent_xy)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_rgb_array_frame_shows_the_agent(env_id: str) -> None:
    env = gym.make(env_id, render_mode="rgb_array")
    env_render_passive_checker(env.unwrapped)
    env.action_space.seed(0)
    env.reset(seed=0)
    previous = None
    for _ in range(10):
        frame = env.render()
        assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
        packed = (frame[..., 0].astype(np.uint32) << 16) | (frame[..., 1].astype(np.uint32) << 8) | frame[..., 2]
        assert len(np.unique(packed)) >= 4, "the frame is (nearly) blank"
        col, row = _agent_pixel(env)
        assert tuple(frame[row, col]) == AGENT_RGB, f"no agent colour at the agent's pixel (col {col}, row {row})"
        assert previous is None or not np.shares_memory(frame, previous), "frames must be copies"
        previous = frame
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:  # the terminal position may be off the field (Moving)
            env.reset()


@pytest.mark.skipif(HAS_PYGAME, reason="pygame is installed, so human rendering is available")
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_human_render_without_pygame_raises(env_id: str) -> None:
    with pytest.raises(DependencyNotInstalled, match="pygame"):
        env = gym.make(env_id, render_mode="human")
        env.reset(seed=0)
        env.render()
