"""hierac.train end to end: learning on contextual tasks, determinism, env kinds, errors, save and load."""

import contextual
import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import hierac
from hierac import NonFiniteError, TreeSpaceMismatch

# fast settings for one-step contextual tasks (measured: >= 90% greedy success well within a CPU minute)
FAST = dict(n_envs=8, n_steps=64, learning_rate=2e-3, n_epochs=8)


@pytest.mark.parametrize(
    ("env", "tree", "steps"),
    [(contextual.TwoLevelConcat, contextual.TWO_LEVEL_TREE, 60_000),
     (contextual.ThreeLevelOneOf, contextual.THREE_LEVEL_TREE, 40_000)],
)  # fmt: skip
def test_learns_contextual_tasks_to_90_percent_greedy_success(env, tree, steps):
    # HPPOConfig() as shipped: lr 2e-3 with 8 epochs a rollout collapses the Gaussians under the entropy floor
    agent = hierac.train(tree, env, total_steps=steps, seed=0, verbose=0)
    stats = agent.evaluate(env, episodes=500, seed=1)
    assert stats["episodes"] == 500
    assert stats["success_rate"] >= 0.9, stats
    assert agent.history[-1]["steps"] >= steps


def _comparable(history):
    return [{k: v for k, v in m.items() if k not in ("time", "sps")} for m in history]


def test_same_seed_gives_identical_metrics_and_another_seed_does_not():
    run = lambda seed: hierac.train(contextual.THREE_LEVEL_TREE, contextual.ThreeLevelOneOf,  # noqa: E731
                                    total_steps=2048, seed=seed, config=FAST, verbose=0).history  # fmt: skip
    first, second, other = run(3), run(3), run(4)
    assert len(first) == 4
    assert _comparable(first) == _comparable(second)
    assert _comparable(first) != _comparable(other)


class _NaNAfter(gym.Wrapper):
    """CartPole whose observations turn NaN after a few steps."""

    def __init__(self, after=5):
        super().__init__(gym.make("CartPole-v1"))
        self.after, self.count = after, 0

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.count += 1
        if self.count > self.after:
            obs = np.full_like(obs, np.nan)
        return obs, reward, terminated, truncated, info


class _NaNFinal(contextual.TwoLevelConcat):
    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        obs[1] = np.nan
        return obs, reward, terminated, truncated, info


@pytest.mark.parametrize("env", [_NaNAfter, _NaNFinal])
def test_nan_observation_is_reported_not_trained_on(env):
    tree = None if env is _NaNAfter else contextual.TWO_LEVEL_TREE
    with pytest.raises(NonFiniteError, match=r"non-finite (final )?observation at step \d+") as info:
        hierac.train(tree, env, total_steps=1000, seed=0, verbose=0)
    assert env.__name__ in str(info.value)


def test_tree_that_does_not_fit_fails_before_any_step():
    steps = []

    class Counting(contextual.ThreeLevelOneOf):
        def step(self, action):
            steps.append(action)
            return super().step(action)

    with pytest.raises(TreeSpaceMismatch, match="node 'action'"):
        hierac.train(contextual.TWO_LEVEL_TREE, Counting, total_steps=1000, verbose=0)
    assert steps == []


@pytest.mark.parametrize("key", ["ent_coef", "late_ent_coef"])
def test_a_per_node_setting_naming_an_unknown_node_is_refused(key):
    with pytest.raises(ValueError, match=rf"config key '{key}' names node\(s\) \['acton'\] that tree 'two_level'"):
        hierac.train(contextual.TWO_LEVEL_TREE, contextual.TwoLevelConcat, total_steps=64, verbose=0,
                     config={key: {"acton": 0.5}})  # fmt: skip


def test_every_kind_of_env_argument_trains():
    config = dict(n_envs=2, n_steps=16)
    env = gym.make("CartPole-v1")
    for arg in ("CartPole-v1", lambda: gym.make("CartPole-v1"), env):
        agent = hierac.train(None, arg, total_steps=64, seed=0, config=config, verbose=0)
        assert agent.history[-1]["steps"] == 64
    async_agent = hierac.train(None, "CartPole-v1", total_steps=64, seed=0, verbose=0,
                               config={**config, "vectorization": "async"})  # fmt: skip
    assert async_agent.history[-1]["steps"] == 64


def test_next_step_vector_env_drops_the_reset_transitions():
    """In NEXT_STEP mode every episode end costs one reset step; those must not count or train."""
    envs = SyncVectorEnv([contextual.TwoLevelConcat] * 2, autoreset_mode=AutoresetMode.NEXT_STEP)
    trainer = hierac.Trainer(contextual.TWO_LEVEL_TREE, envs, seed=0, config=dict(n_envs=2, n_steps=10))
    batch = trainer.collect()
    # one-step episodes: every other step is gymnasium's reset step
    assert batch.valid.reshape(10, 2)[:, 0].tolist() == [True, False] * 5
    assert trainer.loop.steps == 10 and trainer.loop.stats.episodes == 10
    diagnostics = hierac.hppo.update(trainer.policy, trainer.optimizer, batch, trainer.config)
    assert diagnostics["first_ratio_max_dev"] == 0.0


def test_observations_without_a_fixed_size_get_a_clear_error():
    class TextObs(contextual.TwoLevelConcat):
        def __init__(self):
            super().__init__()
            self.observation_space = spaces.Dict({"x": spaces.Box(0, 1, (2,)), "note": spaces.Text(5)})

    with pytest.raises(TypeError, match=r"observation\['note'\] is Text\(.*ObservationWrapper"):
        hierac.train(contextual.TWO_LEVEL_TREE, TextObs, total_steps=10, verbose=0)


def test_save_and_load_give_the_same_greedy_actions(tmp_path):
    agent = hierac.train(contextual.THREE_LEVEL_TREE, contextual.ThreeLevelOneOf, total_steps=2048, seed=0,
                         config=FAST, verbose=0)  # fmt: skip
    path = agent.save(tmp_path / "run" / "agent.pt")
    assert sorted(p.name for p in path.parent.iterdir()) == ["agent.pt"]  # no temporary file left
    state = torch.load(path, weights_only=True)  # loadable without running code
    assert state["format"] == "hierac-agent/1"
    loaded = hierac.load_agent(path)
    env = contextual.ThreeLevelOneOf()
    for seed in range(20):
        obs, info = env.reset(seed=seed)
        a, b = agent.act(obs, info), loaded.act(obs, info)
        assert env.action_space.contains(b)
        assert repr(a) == repr(b)
    assert agent.evaluate(contextual.ThreeLevelOneOf, episodes=50, seed=0) == loaded.evaluate(
        contextual.ThreeLevelOneOf, episodes=50, seed=0
    )
    with pytest.raises(FileNotFoundError):
        hierac.load_agent(tmp_path / "missing.pt")


def test_an_agent_saved_before_the_state_dependent_std_loads_with_its_log_std_parameter(tmp_path):
    agent = hierac.train(contextual.TWO_LEVEL_TREE, contextual.TwoLevelConcat, total_steps=256, seed=0, verbose=0,
                         config={**FAST, "state_std": False})  # fmt: skip
    state = agent.state_dict()
    del state["config"]["state_std"]  # as an agent file of that time holds it
    torch.save(state, tmp_path / "old.pt")
    loaded = hierac.load_agent(tmp_path / "old.pt")
    assert not loaded.config.state_std
    obs, info = contextual.TwoLevelConcat().reset(seed=0)
    assert repr(loaded.act(obs, info)) == repr(agent.act(obs, info))


def test_an_agent_saved_before_the_entropy_band_loads_with_the_settings_it_trained_with(tmp_path):
    agent = hierac.train(contextual.TWO_LEVEL_TREE, contextual.TwoLevelConcat, total_steps=256, seed=0, verbose=0,
                         config={**FAST, "entropy_ceiling": (1.0, 0.0)})  # fmt: skip
    assert hierac.load_agent(agent.save(tmp_path / "new.pt")).config.entropy_ceiling == (1.0, 0.0)
    state = agent.state_dict()
    del state["config"]["entropy_ceiling"]  # as an agent file of that time holds it: pulled toward the target
    torch.save(state, tmp_path / "old.pt")
    loaded = hierac.load_agent(tmp_path / "old.pt")
    assert loaded.config.entropy_ceiling is None and loaded.config.target_entropy == agent.config.target_entropy


def test_evaluate_without_success_info_and_stochastic():
    agent = hierac.train(None, "CartPole-v1", total_steps=256, seed=0, config=dict(n_envs=2, n_steps=64), verbose=0)
    stats = agent.evaluate("CartPole-v1", episodes=7, seed=0, deterministic=False)
    assert stats["episodes"] == 7 and stats["success_rate"] is None and stats["mean_length"] > 0
    # the seed also seeds the sampling: the same seed gives the same stochastic episodes, another seed not
    assert agent.evaluate("CartPole-v1", episodes=7, seed=0, deterministic=False) == stats
    assert agent.evaluate("CartPole-v1", episodes=7, seed=1, deterministic=False) != stats
