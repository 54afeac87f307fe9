"""HardMove-v0: HyAR's trajectories (fixtures) at n = 4, 6, 8, 10, its motions, rewards and the flat trees.

Fixture ``fixtures/hard_move.npz`` was recorded from HyAR's code in TJU-DRL-LAB/self-supervised-rl at
commit ece9562 (``RL_with_Action_Representation/HyAR/multiagent``: ``core.py``, ``environment.py``,
``scenarios/simple_move_4_direction_v1.py``), run under python 3.11 with numpy 2 and gymnasium 1.x standing
in for the old ``gym`` package (its ``spaces`` and ``Space``; registration a no-op). Procedure: build the
world and ``MultiAgentEnv`` as ``Raw_RL/main_hard_move_pdqn.py``'s ``make_env`` does, with the scenario
module's ``np.random`` replaced by ``gymnasium.utils.seeding.np_random(seed)[0]`` for the recorded resets;
then step it with HyAR's action code 8 (``[8, option, n, forces]``, the option's force set) from
``numpy.random.default_rng(300 + seed)``: with probability 0.75 the option whose motion points most nearly
at the target (``argmax(get_action_motions(n) @ obs[2:4])``) with a force uniform in [0.1, 0.8], else a
uniform option with a force uniform in [-1, 1] (forces rounded to float32); an episode ends, as in HyAR's
loop, on a reward above 4 (recorded as terminal) or after 30 steps. Runs 0-3: seeds 0-3 with n = 4, 6, 8, 10,
200 steps each. Recorded per row: the observation, the reward and the terminal flag.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from episodes import success_rate
from replay import load_runs, replay

from hierac_envs.hard_move import (
    HardMoveEnv,
    HardMoveFactoredEnv,
    factored_tree_yaml,
    flat_tree_yaml,
    heuristic,
    motions,
    tree_name,
)

RUNS = load_runs("hard_move")
TREES = Path(__file__).resolve().parents[2] / "action_trees"


def _action(index: int, param: np.ndarray) -> tuple[int, np.ndarray]:
    return index, param.astype(np.float32)


@pytest.mark.parametrize("run", sorted(RUNS))
def test_matches_hyar_trajectory(run: int) -> None:
    record = RUNS[run]
    env = HardMoveEnv(n_actuators=int(record["n_actuators"]))
    assert replay(env, record, _action) == len(record["reset"]) > 200


def test_fixtures_hold_wins_and_time_limits() -> None:
    wins = sum(int(r["terminal"].sum()) for r in RUNS.values())
    assert wins >= 5 and sorted(int(r["n_actuators"]) for r in RUNS.values()) == [4, 6, 8, 10]


def test_motions_of_four_actuators() -> None:
    table = motions(4)  # actuators at 0, 90, 180, 270 degrees; option bits: actuator 0 first
    assert table.shape == (16, 2) and np.abs(table).max() <= 1.0
    np.testing.assert_allclose(table[0b1000], [1 / np.sqrt(2), 0.0], atol=1e-12)  # (1, 0) over the norm of (1, 1)
    np.testing.assert_allclose(table[0b1100], [1 / np.sqrt(2), 1 / np.sqrt(2)], atol=1e-12)
    np.testing.assert_allclose(table[0b1010], [0.0, 0.0], atol=1e-12)  # opposite actuators cancel


def test_push_reward_and_win() -> None:
    env = HardMoveEnv()
    env.reset(seed=0)
    env._x, env._y, env._target_x, env._target_y = 0.0, 0.0, 0.5, 0.0
    obs, reward, terminated, _, _ = env.step((0b1000, np.array([1.0], np.float32)))  # the +x actuator alone
    vx = 2.0 * (1 / np.sqrt(2)) * 0.1
    assert obs[0] == pytest.approx(vx) and env._x == pytest.approx(vx * 0.1)
    assert reward == pytest.approx(-((0.5 - vx * 0.1) ** 2)) and not terminated
    env._x = 0.35
    _, reward, terminated, _, info = env.step((0, np.array([0.0], np.float32)))
    assert terminated and info["success"] and reward == pytest.approx(20.0 - (0.5 - env._x) ** 2)


@pytest.mark.parametrize("n", [4, 6, 8, 10])
def test_tree_files_are_the_generated_ones(n: int) -> None:
    flat = (TREES / f"{tree_name(n)}.yaml").read_text()
    assert flat == flat_tree_yaml(n) and len(yaml.safe_load(flat)["root"]["options"]) == 2**n
    factored = (TREES / f"{tree_name(n, factored=True)}.yaml").read_text()
    assert factored == factored_tree_yaml(n) and len(yaml.safe_load(factored)["root"]["children"]) == n


@pytest.mark.parametrize("n", [4, 10])
def test_factored_push_with_equal_forces_is_the_flat_push(n: int) -> None:
    rng = np.random.default_rng(n)
    flat, factored = HardMoveEnv(n_actuators=n), HardMoveFactoredEnv(n_actuators=n)
    flat.reset(seed=1)
    factored.reset(seed=1)
    for _ in range(40):
        option, force = int(rng.integers(2**n)), np.array([rng.uniform(-1, 1)], np.float32)
        bits = format(option, f"0{n}b")
        action = tuple((1, force) if bit == "1" else (0, np.zeros(0, np.float32)) for bit in bits)
        flat_step, factored_step = flat.step((option, force)), factored.step(action)
        np.testing.assert_allclose(flat_step[0], factored_step[0], atol=1e-6)
        assert flat_step[1] == pytest.approx(factored_step[1], abs=1e-9)


def test_factored_forces_differ_per_actuator() -> None:
    env = HardMoveFactoredEnv()
    env.reset(seed=0)
    idle = (0, np.zeros(0, np.float32))
    obs, *_ = env.step(((1, np.array([1.0], np.float32)), (1, np.array([-0.5], np.float32)), idle, idle))
    scale = 2.0 * 0.1 / np.sqrt(2)  # force * dt over the norm M of the largest combination, here |(1, 1)|
    np.testing.assert_allclose(obs[:2], [scale * 1.0, scale * -0.5], atol=1e-6)
    with pytest.raises(ValueError, match="actuator 1: choice must be 0 .idle. or 1 .push."):
        env.step((idle, (2, np.zeros(1, np.float32)), idle, idle))


@pytest.mark.parametrize(("env_id", "n"), [("hierac_envs/HardMove-v0", 4), ("hierac_envs/HardMove8-v0", 8)])
def test_ids_set_the_actuator_count(env_id: str, n: int) -> None:
    env = gym.make(env_id)
    assert env.unwrapped.n_actuators == n and len(env.action_space.spaces) == 2**n
    factored = gym.make(env_id.replace("HardMove", "HardMoveFactored"))
    assert factored.unwrapped.n_actuators == n and len(factored.action_space.spaces) == n


def test_bad_arguments_name_the_env() -> None:
    with pytest.raises(ValueError, match="HardMove-v0: n_actuators must be in 1..16"):
        HardMoveEnv(n_actuators=0)
    with pytest.raises(ValueError, match=r"option index must be in 0..15"):
        HardMoveEnv().step((16, np.zeros(1, np.float32)))


@pytest.mark.parametrize("env_id", ["hierac_envs/HardMove-v0", "hierac_envs/HardMove10-v0"])
def test_heuristic_wins_and_random_play_rarely(env_id: str) -> None:
    assert success_rate(env_id, heuristic) >= 0.95
    assert success_rate(env_id, lambda env, obs: env.action_space.sample()) <= 0.2
