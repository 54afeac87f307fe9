"""The baselines' contract: dispatch, configs, env kinds and conventions, masks, episode ends, saving, errors."""

import contextual
import gymnasium as gym
import numpy as np
import pytest
import torch
from baseline_envs import COUNTER_TREE, Counter, MaskedTwoLevel, TwoLevelTuple
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import hierac
from hierac import NonFiniteError
from hierac.baselines import BASELINES, CONFIGS, DQNConfig, PDQNConfig
from hierac.baselines.dqn import DQNAgent, DQNLearner
from hierac.baselines.loop import OffPolicyTrainer
from hierac.baselines.paddpg import invert_gradients
from hierac.baselines.pdqn import MPDQNAgent, PDQNAgent, PDQNLearner
from hierac.config import load_config

ALGOS = ["dqn", "pdqn", "mpdqn", "paddpg"]
TINY = dict(hidden_sizes=(32, 32), learning_starts=100, log_interval=100)  # for contract tests, not learning
GRID = {"grid_sizes": {"p": 5, "q": 5, "r": 1}}


def _tiny(algo, **more):
    return {**TINY, **(GRID if algo == "dqn" else {}), **more}


def _train(algo, env=contextual.TwoLevelConcat, steps=300, tree=contextual.TWO_LEVEL_TREE, **kwargs):
    config = kwargs.pop("config", _tiny(algo))
    return hierac.train(tree, env, algo=algo, total_steps=steps, seed=0, config=config, verbose=0, **kwargs)


def test_every_algorithm_is_registered_for_train_and_load():
    assert sorted(BASELINES) == sorted(ALGOS) == sorted(CONFIGS)
    assert all(algo in hierac.AGENTS for algo in ALGOS)


@pytest.fixture(scope="module", params=ALGOS)
def trained(request):
    """Each algorithm trained briefly through ``hierac.train`` (observation normalisation on, so it is saved)."""
    return _train(request.param, config=_tiny(request.param, norm_obs=True))


def test_train_dispatches_and_records_hppo_metrics(trained):
    assert isinstance(trained, hierac.BaseAgent) and trained.algo in ALGOS
    assert [m["steps"] for m in trained.history] == [100, 200, 300]
    for key in ("steps", "time", "sps", "episodes", "return_mean", "success_rate", "q_loss", "epsilon"):
        assert key in trained.history[-1]
    assert trained.history[-1]["episodes"] == 300  # one-step episodes
    assert trained.history[-1]["updates"] == 200  # one per env step after learning_starts


def test_on_update_returning_false_stops_and_torch_threads_are_restored():
    threads = torch.get_num_threads()
    seen = []
    agent = _train("pdqn", steps=1000, on_update=lambda m: seen.append(m["steps"]) or len(seen) < 2)
    assert seen == [100, 200] and len(agent.history) == 2
    assert torch.get_num_threads() == threads


def _comparable(history):
    return [{k: v for k, v in m.items() if k not in ("time", "sps")} for m in history]


def test_same_seed_gives_identical_metrics_and_another_seed_does_not():
    run = lambda seed: hierac.train(contextual.TWO_LEVEL_TREE, contextual.TwoLevelConcat, algo="mpdqn",  # noqa: E731
                                    total_steps=200, seed=seed, config=TINY, verbose=0).history  # fmt: skip
    first, second, other = run(3), run(3), run(4)
    assert _comparable(first) == _comparable(second)
    assert _comparable(first) != _comparable(other)


def test_save_and_load_give_the_same_greedy_actions(trained, tmp_path):
    path = trained.save(tmp_path / "agent.pt")
    state = torch.load(path, weights_only=True)  # plain types and tensors only
    assert state["algo"] == trained.algo
    loaded = hierac.load_agent(path)
    assert type(loaded) is type(trained) and loaded.config == trained.config
    np.testing.assert_array_equal(loaded.obs_rms.mean, trained.obs_rms.mean)
    assert trained.obs_rms.count > 300  # the statistics were updated in training
    env = contextual.TwoLevelConcat()
    for seed in range(20):
        obs, info = env.reset(seed=seed)
        a, b = trained.act(obs, info), loaded.act(obs, info)
        assert env.action_space.contains(b)
        assert repr(a) == repr(b)
    evaluate = lambda a: a.evaluate(contextual.TwoLevelConcat, episodes=30, seed=0)  # noqa: E731
    assert evaluate(trained) == evaluate(loaded)


@pytest.mark.parametrize("algo", ["dqn", "paddpg"])
def test_tuple_convention_env_trains_and_acts_with_several_envs(algo):
    agent = _train(algo, env=TwoLevelTuple, config=_tiny(algo, n_envs=3))
    assert agent.codec_name == "tuple"
    assert agent.history[-1]["steps"] == 300 and agent.history[-1]["episodes"] == 300
    env = TwoLevelTuple()
    obs, info = env.reset(seed=0)
    action = agent.act(obs, info)
    assert env.action_space.contains(action)
    assert agent.evaluate(TwoLevelTuple, episodes=20, seed=0)["episodes"] == 20


@pytest.mark.parametrize("algo", ALGOS)
def test_masked_options_are_never_chosen(algo):
    # epsilon 1 -> 0.05 over the first 10% of training: random and greedy actions both meet masks, and the env
    # raises on a masked one
    agent = _train(algo, env=MaskedTwoLevel, steps=200, config=_tiny(algo, learning_starts=50))
    agent.evaluate(MaskedTwoLevel, episodes=100, seed=0)
    agent.evaluate(MaskedTwoLevel, episodes=100, seed=0, deterministic=False)


@pytest.mark.parametrize("algo", ["dqn", "pdqn"])
def test_next_step_vector_env_drops_the_reset_transitions(algo):
    envs = SyncVectorEnv([MaskedTwoLevel] * 2, autoreset_mode=AutoresetMode.NEXT_STEP)
    agent_cls, learner_cls = (DQNAgent, DQNLearner) if algo == "dqn" else (PDQNAgent, PDQNLearner)
    trainer = OffPolicyTrainer(agent_cls, learner_cls, contextual.TWO_LEVEL_TREE, envs, seed=0,
                               config=_tiny(algo, n_envs=2))  # fmt: skip
    for _ in range(10):
        trainer.step(epsilon=1.0)
    # one-step episodes: every other step is gymnasium's reset step
    assert trainer.loop.steps == 10 and len(trainer.buffer) == 10 and trainer.loop.stats.episodes == 10
    assert trainer.buffer.terminated[:10].all()


@pytest.mark.parametrize("mode", [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP])
@pytest.mark.parametrize("terminate", [False, True])
def test_episode_ends_store_the_final_state_and_bootstrap_only_truncations(mode, terminate):
    envs = SyncVectorEnv([lambda: Counter(terminate)], autoreset_mode=mode)
    trainer = OffPolicyTrainer(PDQNAgent, PDQNLearner, COUNTER_TREE, envs, seed=0, config=TINY)
    calls = 0
    while trainer.loop.stats.episodes < 2:
        trainer.step(epsilon=0.5)
        calls += 1
    n = len(trainer.buffer)
    assert n == trainer.loop.steps == 6  # two episodes of 3
    assert calls == (7 if mode == AutoresetMode.NEXT_STEP else 6)  # NEXT_STEP: and a reset step, not stored
    buffer = trainer.buffer
    np.testing.assert_array_equal(buffer.obs[:n, 0], [0, 1, 2, 0, 1, 2])
    np.testing.assert_array_equal(buffer.next_obs[:n, 0], [1, 2, 3, 1, 2, 3])  # the final state, not the reset
    np.testing.assert_array_equal(buffer.terminated[:n], [0, 0, terminate] * 2)
    assert trainer.loop.stats.summary()["return_mean"] == 3.0


def test_multi_pass_q_of_an_option_sees_only_its_own_parameters():
    tree = hierac.load_tree(contextual.TWO_LEVEL_TREE)
    obs, params = torch.randn(5, 3), torch.rand(5, 3) * 2 - 1
    changed = params.clone()
    changed[:, 1:] = 0.5  # option b's parameters (q, r)
    for cls, independent in ((MPDQNAgent, True), (PDQNAgent, False)):
        q_net = cls(tree, 3, PDQNConfig(hidden_sizes=(16,))).networks["q"]
        with torch.no_grad():
            before, after = q_net(obs, params), q_net(obs, changed)
        assert torch.equal(before[:, 0], after[:, 0]) is independent  # Q_a under a change of b's params
        assert not torch.equal(before[:, 1], after[:, 1])


def test_inverting_gradients_scale_by_the_room_left_and_turn_back_outside():
    grad = torch.tensor([1.0, 1.0, -1.0, 1.0])
    value = torch.tensor([0.0, 0.5, 0.5, 1.5])
    # up from 0: half the room; up from 0.5: a quarter; down from 0.5: three quarters; past the top: back down
    torch.testing.assert_close(invert_gradients(grad, value), torch.tensor([0.5, 0.25, -0.75, -0.25]))


def test_configs_from_dicts_yaml_and_models_and_clear_errors(tmp_path):
    path = tmp_path / "dqn.yaml"
    path.write_text("batch_size: 64\ngrid_sizes: {direction: 8}\n")
    assert load_config(path, DQNConfig) == DQNConfig(batch_size=64, grid_sizes={"direction": 8})
    assert load_config(None, DQNConfig) == DQNConfig()
    defaults = PDQNConfig()
    assert (defaults.buffer_size, defaults.batch_size, defaults.hidden_sizes) == (10_000, 32, (256, 256, 128, 64))
    with pytest.raises(ValueError, match=r"invalid DQNConfig \(dict\):\n  batch_szie: Extra inputs"):
        load_config({"batch_szie": 3}, DQNConfig)
    with pytest.raises(ValueError, match="expected a DQNConfig"):
        hierac.train(contextual.TWO_LEVEL_TREE, contextual.TwoLevelConcat, algo="dqn", total_steps=10,
                     config=PDQNConfig(), verbose=0)  # fmt: skip
    with pytest.raises(ValueError, match="batch_size = 64 is larger than buffer_size = 32"):
        PDQNConfig(batch_size=64, buffer_size=32)


def test_env_kinds_and_an_inferred_discrete_tree():
    for env in ("CartPole-v1", lambda: gym.make("CartPole-v1"), gym.make("CartPole-v1")):
        agent = _train("dqn", env=env, steps=200, tree=None, config=TINY)
        assert len(agent.actions) == 2 and agent.history[-1]["steps"] == 200
    with pytest.raises(ValueError, match="needs continuous parameters; tree 'CartPole-v1' has none"):
        _train("pdqn", env="CartPole-v1", tree=None)


class _NaNReward(contextual.TwoLevelConcat):
    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        return obs, float("nan"), terminated, truncated, info


class _NaNFinal(contextual.TwoLevelConcat):
    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        obs[1] = np.nan
        return obs, reward, terminated, truncated, info


@pytest.mark.parametrize(("env", "what"), [(_NaNReward, "reward"), (_NaNFinal, "final observation")])
def test_non_finite_rewards_and_observations_are_reported_not_trained_on(env, what):
    with pytest.raises(NonFiniteError, match=rf"non-finite {what} at step \d+"):
        _train("pdqn", env=env)


def test_tree_that_does_not_fit_fails_before_any_step():
    with pytest.raises(hierac.TreeSpaceMismatch):
        _train("dqn", tree=COUNTER_TREE)
