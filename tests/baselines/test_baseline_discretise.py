"""The discretised tree of DQN, and the two-level check every baseline makes."""

import contextual
import numpy as np
import pytest

import hierac
from hierac.baselines import DQNAgent, DQNConfig, discretise
from hierac.baselines.discretise import grid_values


@pytest.mark.parametrize(
    ("name", "count"), [("catching_point", 16), ("moving", 23), ("chase_attack", 30), ("half_field_football", 104)]
)
def test_bundled_trees_give_the_papers_action_counts(name, count):
    tree = hierac.load_tree(name)
    assert len(discretise(tree)) == count
    assert len(DQNAgent(tree, 4, DQNConfig()).actions) == count  # the config's defaults give the same


def test_football_grid_is_six_powers_by_eight_directions():
    actions = discretise(hierac.load_tree("half_field_football"))
    assert np.bincount(actions.option).tolist() == [48, 8, 48]  # dash, turn, kick
    assert actions.names[0] == "dash(power=8.33, direction=-158)"


def test_sizes_by_name_and_by_node_and_the_default():
    tree = hierac.load_tree(contextual.TWO_LEVEL_TREE)  # a(p), b(q, r): not a bundled tree
    assert len(discretise(tree)) == 11 + 11 * 11  # the default everywhere
    assert len(discretise(tree, {"p": 3, "q": 2, "r": 1})) == 3 + 2
    assert len(discretise(tree, {"p": 3, "b.q": 4, "q": 2}, default=5)) == 3 + 4 * 5
    football = hierac.load_tree("half_field_football")
    assert len(discretise(football, {"turn.direction": 36})) == 48 + 36 + 48  # overrides beat the paper's


def test_rows_fill_every_options_params_and_reach_the_env_in_bounds():
    tree = hierac.load_tree(contextual.TWO_LEVEL_TREE)
    actions = discretise(tree, {"p": 3, "q": 2, "r": 2}, spacing="endpoints")
    assert actions.option.tolist() == [0, 0, 0, 1, 1, 1, 1]
    assert actions.params.shape == (7, 3)
    np.testing.assert_array_equal(actions.params[:3], [[-1, 0, 0], [0, 0, 0], [1, 0, 0]])  # others mid-range
    np.testing.assert_array_equal(actions.params[3:], [[0, -1, -1], [0, -1, 1], [0, 1, -1], [0, 1, 1]])
    env = contextual.TwoLevelConcat()
    codec = hierac.make_codec(tree, env.action_space)
    for d, c in zip(actions.option[:, None], actions.params):
        assert env.action_space.contains(codec.encode(d, c))


def test_centres_give_distinct_angles_and_endpoints_reach_the_bounds():
    centres = grid_values(8)
    np.testing.assert_allclose(centres, np.arange(-7, 8, 2) / 8)  # 45 degrees apart on a circle, no repeat
    np.testing.assert_array_equal(grid_values(6, "endpoints")[[0, -1]], [-1, 1])
    assert grid_values(1).tolist() == [0.0]


@pytest.mark.parametrize("algo", ["dqn", "pdqn", "mpdqn", "paddpg"])
def test_a_three_level_tree_is_refused_before_any_step(algo):
    steps = []

    class Counting(contextual.ThreeLevelOneOf):
        def step(self, action):
            steps.append(action)
            return super().step(action)

    with pytest.raises(ValueError, match=r"two-level tree .*'three_level' has a discrete node 'move'"):
        hierac.train(contextual.THREE_LEVEL_TREE, Counting, algo=algo, total_steps=100, verbose=0)
    assert steps == []
    with pytest.raises(ValueError, match="two-level"):
        discretise(hierac.load_tree(contextual.THREE_LEVEL_TREE))
