"""The env loop's edges, through the public API: vector envs of any size, envs closed when construction fails,
``stop_at_success`` on an env without success info, evaluation's own sampling stream, masks in one form."""

import contextual
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import hierac
from hierac import HPPOConfig, NonFiniteError
from hierac.baselines.loop import OffPolicyTrainer
from hierac.baselines.pdqn import PDQNAgent, PDQNLearner

BASELINE = dict(hidden_sizes=(16,), learning_starts=20, log_interval=20)


@pytest.mark.parametrize("algo", ["hppo", "pdqn"])
def test_a_vector_env_of_any_size_decides_the_number_of_envs(algo):
    envs = SyncVectorEnv([contextual.TwoLevelConcat] * 3, autoreset_mode=AutoresetMode.SAME_STEP)
    config = dict(n_steps=8) if algo == "hppo" else BASELINE
    agent = hierac.train(contextual.TWO_LEVEL_TREE, envs, total_steps=48, seed=0, config=config, algo=algo, verbose=0)
    assert agent.config.n_envs == 3
    assert agent.history[-1]["steps"] >= 48
    with pytest.raises(ValueError, match=r"n_envs=4, but the vector env .* has num_envs=3"):
        hierac.train(contextual.TWO_LEVEL_TREE, envs, total_steps=48, config={**config, "n_envs": 4}, algo=algo)
    envs.close()


class _ClosedCount(contextual.TwoLevelConcat):
    """TwoLevelConcat whose first observation is NaN, so training fails while it is set up; counts closes."""

    closed = 0

    def reset(self, *, seed=None, options=None):
        obs, info = super().reset(seed=seed, options=options)
        return np.full_like(obs, np.nan), info

    def close(self):
        type(self).closed += 1


@pytest.mark.parametrize("make", [
    lambda: hierac.Trainer(contextual.TWO_LEVEL_TREE, _ClosedCount, config=dict(n_envs=2)),
    lambda: OffPolicyTrainer(PDQNAgent, PDQNLearner, contextual.TWO_LEVEL_TREE, _ClosedCount,
                             config={**BASELINE, "n_envs": 2}),
])  # fmt: skip
def test_envs_are_closed_when_training_fails_while_it_is_set_up(make):
    _ClosedCount.closed = 0
    with pytest.raises(NonFiniteError, match="non-finite observation"):
        make()
    assert _ClosedCount.closed == 2


def test_stop_at_success_on_an_env_without_success_info_fails_at_the_first_episode_end():
    updates, episodes = [], []
    with pytest.raises(ValueError, match=r"stop_at_success needs info\['success'\].*'CartPole-v1'"):
        hierac.train(None, "CartPole-v1", total_steps=10_000, seed=0, config=dict(n_envs=2, n_steps=256),
                     stop_at_success=0.9, on_update=updates.append, on_episode=episodes.append, verbose=0)  # fmt: skip
    assert updates == [] and episodes == []  # the first episode end, inside the first rollout


def test_evaluate_with_a_seed_leaves_the_agents_sampling_stream_alone():
    agent = hierac.Agent(hierac.load_tree(contextual.TWO_LEVEL_TREE), 3, HPPOConfig(), codec="concat")
    before = agent.rng.bit_generator.state
    first = agent.evaluate(contextual.TwoLevelConcat, episodes=6, seed=3, deterministic=False)
    assert agent.rng.bit_generator.state == before
    assert agent.evaluate(contextual.TwoLevelConcat, episodes=6, seed=3, deterministic=False) == first


@pytest.mark.parametrize("deterministic", [True, False])
def test_act_and_act_batch_take_masks_in_the_same_form(deterministic):
    agent = hierac.Agent(hierac.load_tree(contextual.TWO_LEVEL_TREE), 3, HPPOConfig())
    root = agent.tree.root.name
    obs = np.random.default_rng(0).uniform(-1, 1, (4, 3)).astype(np.float32)
    allowed = np.array([[True, False], [False, True], [False, True], [True, False]])
    discrete, _ = agent.act_batch(obs, {"action_masks": {root: allowed}}, deterministic)  # a vector env's info
    np.testing.assert_array_equal(discrete[:, 0], allowed.argmax(axis=1))
    for row, mask in zip(obs, allowed):  # one env's info, one row per node
        assert agent.act(row, {"action_masks": {root: mask}}, deterministic)[0] == mask.argmax()
    with pytest.raises(ValueError, match="masks out every option"):
        agent.act_batch(obs, {"action_masks": {root: np.zeros((4, 2), bool)}})


def test_a_set_of_nodes_takes_the_mode_there_and_samples_the_rest():
    agent = hierac.Agent(hierac.load_tree(contextual.TWO_LEVEL_TREE), 3, HPPOConfig(), codec="concat")
    obs = np.random.default_rng(0).uniform(-1, 1, (200, 3)).astype(np.float32)
    root = agent.tree.root.name
    greedy = agent.act_batch(obs, None, True)
    root_only = agent.act_batch(obs, None, {root})
    np.testing.assert_array_equal(root_only[0], greedy[0])  # the option: the mode
    assert np.abs(root_only[1] - greedy[1]).min(axis=0).max() > 0  # the parameters: samples
    leaves = agent.act_batch(obs, None, {"a", "b"})
    assert (leaves[0] != greedy[0]).any()  # an untrained root is near uniform: samples differ from the mode
    chose_b = leaves[0][:, 0] == 1
    np.testing.assert_allclose(leaves[1][chose_b, 1:], agent.act_batch(obs[chose_b], None, True)[1][:, 1:], 1e-5, 1e-7)
    for modes, whole in [({root, "a", "b"}, True), (set(), False)]:  # every node, or none: the whole policy
        assert agent.evaluate(contextual.TwoLevelConcat, episodes=6, seed=3, deterministic=modes) == agent.evaluate(
            contextual.TwoLevelConcat, episodes=6, seed=3, deterministic=whole
        )
    with pytest.raises(ValueError, match=r"names node\(s\) \['c'\] that 'two_level' does not have"):
        agent.evaluate(contextual.TwoLevelConcat, episodes=2, deterministic={root, "c"})
    baseline = PDQNAgent(agent.tree, 3, PDQNAgent.config_cls(), codec="concat")
    with pytest.raises(TypeError, match="pdqn acts greedily or not as a whole"):
        baseline.evaluate(contextual.TwoLevelConcat, episodes=2, deterministic={root})
