"""Learning with product nodes and plain spaces: a factored tree against the flat one-of with 2^n options, a Dict
car task, a MultiDiscrete task (short seeded runs); CartPole and Pendulum to their usual thresholds (slow)."""

import functools

import factored
import pytest

import hierac

FAST = dict(n_envs=8, n_steps=64, learning_rate=2e-3, n_epochs=8)


def _train(tree, env, steps: int, seed: int = 0, config: dict | None = None) -> hierac.Agent:
    return hierac.train(tree, env, total_steps=steps, seed=seed, config=config or FAST, verbose=0)


def test_the_factored_tree_learns_where_the_flat_one_of_lags():
    """8 on/off actuators: a product of 8 two-way choices against one choice among 256 patterns, the same budget
    (this test, seed 0: 100% against 12.7% greedy success)."""
    success = {}
    for flat in (False, True):
        env = functools.partial(factored.Actuators, 8, flat, False)
        agent = _train(factored.actuator_tree(8, flat, forces=False), env, 6_000)
        success[flat] = agent.evaluate(env, episodes=300, seed=1)["success_rate"]
    assert success[False] >= 0.95, success
    assert success[True] <= 0.4, success


def test_a_dict_car_task_steers_throttles_and_shifts_at_once():
    """Seed 0: 98% greedy success."""
    agent = _train(None, factored.Car, 20_000)
    assert agent.tree.root.kind == "product"
    assert agent.evaluate(factored.Car, episodes=300, seed=1)["success_rate"] >= 0.9


def test_a_multidiscrete_task_learns():
    """Seed 0: 100% greedy success."""
    agent = _train(None, factored.Digits, 5_000)
    assert agent.evaluate(factored.Digits, episodes=300, seed=1)["success_rate"] >= 0.95


@pytest.mark.slow
def test_cartpole_reaches_475():
    agent = hierac.train(None, "CartPole-v1", total_steps=200_000, seed=0, verbose=0)
    assert agent.evaluate("CartPole-v1", episodes=20, seed=1)["mean_return"] >= 475


@pytest.mark.slow
def test_pendulum_reaches_minus_200():
    config = dict(n_envs=4, n_steps=1024, gae_lambda=0.95, gamma=0.9, n_epochs=10, learning_rate=1e-3,
                  n_minibatches=16, ent_coef=0.0, norm_reward=True)  # fmt: skip
    agent = hierac.train(None, "Pendulum-v1", total_steps=400_000, seed=0, config=config, verbose=0)
    assert agent.evaluate("Pendulum-v1", episodes=20, seed=1)["mean_return"] >= -200


@pytest.mark.slow
def test_with_forces_the_factored_tree_learns_and_the_flat_one_of_lags():
    """6 actuators each off or on with a force: a product against one choice among 64 patterns with their forces."""
    success = {}
    for flat in (False, True):
        env = functools.partial(factored.Actuators, 6, flat)
        agent = _train(factored.actuator_tree(6, flat), env, 200_000)
        success[flat] = agent.evaluate(env, episodes=300, seed=1)["success_rate"]
    assert success[False] >= 0.8 and success[True] <= success[False] - 0.3, success
