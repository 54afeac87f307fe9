"""Every gymnasium action space: inferred trees, codec round trips, mismatches naming the node, and the spaces no
tree fits."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import hierac
from hierac import TreeSpaceMismatch, infer_tree, load_tree, make_codec

BOX = spaces.Box(-2.0, 2.0, (2,), np.float32)
SPACES = {
    "discrete": spaces.Discrete(4),
    "discrete_start": spaces.Discrete(3, start=-1),
    "box": BOX,
    "box_2d_float64": spaces.Box(-1.0, 1.0, (2, 3), np.float64),
    "multidiscrete": spaces.MultiDiscrete([3, 2, 5]),
    "multidiscrete_2d": spaces.MultiDiscrete([[2, 3], [4, 2]]),
    "multibinary": spaces.MultiBinary(4),
    "tuple": spaces.Tuple((spaces.Discrete(2), BOX, spaces.MultiBinary(2))),
    "dict": spaces.Dict({"steer": spaces.Box(-1.0, 1.0, (1,), np.float32), "gear": spaces.Discrete(5)}),
    "oneof": spaces.OneOf([BOX, spaces.Box(0.0, 0.0, (0,), np.float32), spaces.Discrete(3)]),
    "nested": spaces.Dict(
        {
            "arm": spaces.OneOf([spaces.Dict({"x": BOX, "grip": spaces.MultiBinary(1)}), spaces.Box(0, 0, (0,))]),
            "wheels": spaces.Tuple((spaces.Discrete(2), spaces.MultiDiscrete([3, 3]))),
        }
    ),  # fmt: skip
}


@pytest.mark.parametrize("name", sorted(SPACES))
def test_inferred_trees_fit_and_round_trip_every_action_space(name):
    space = SPACES[name]
    tree = infer_tree(space, name=name)
    assert load_tree(tree.to_yaml()) == tree
    codec = make_codec(tree, space)
    space.seed(0)
    for _ in range(30):
        action = space.sample()
        again = codec.encode(*codec.decode(action))
        assert space.contains(again), (action, again)
        (discrete, continuous), (discrete_again, continuous_again) = codec.decode(action), codec.decode(again)
        assert np.array_equal(discrete, discrete_again)
        np.testing.assert_allclose(continuous, continuous_again, atol=1e-5)
    rows = [codec.decode(space.sample()) for _ in range(3)]
    batch = codec.encode_batch(np.stack([d for d, _ in rows]), np.stack([c for _, c in rows]))
    assert gym.vector.utils.batch_space(space, 3).contains(batch)


def test_canonical_spaces_come_back_exactly():
    for name in ("discrete", "box", "multidiscrete", "multibinary", "tuple", "dict", "oneof", "nested"):
        assert infer_tree(SPACES[name]).to_space() == SPACES[name], name


def test_inferred_names_follow_dict_keys_and_stay_unique():
    tree = infer_tree(SPACES["nested"])
    names = [n.name for n in tree.nodes]
    assert names[:3] == ["action", "arm", "arm_0"] and "wheels" in names and len(set(names)) == len(names)
    clash = spaces.Dict({"action": spaces.Discrete(2), "b": spaces.Dict({"action": spaces.Discrete(3)})})
    assert [n.name for n in infer_tree(clash).nodes] == ["action", "action_action", "b", "b_action"]


def test_a_given_tree_is_checked_naming_the_node_and_both_spaces():
    tree = infer_tree(SPACES["dict"])
    wrong = spaces.Dict({"steer": spaces.Box(-1.0, 1.0, (1,), np.float32), "gear": spaces.Discrete(4)})
    with pytest.raises(
        TreeSpaceMismatch, match=r"node 'gear' \(root.children.gear, discrete\).*Discrete\(5\).*Discrete\(4\)"
    ):
        make_codec(tree, wrong)
    with pytest.raises(TreeSpaceMismatch, match=r"node 'action' \(root, product\).*MultiDiscrete\(\[3 2\]\)"):
        make_codec(infer_tree(SPACES["multidiscrete"]), spaces.MultiDiscrete([3, 2]))
    missing_key = spaces.Dict({"steer": spaces.Box(-1.0, 1.0, (1,), np.float32), "brake": spaces.Discrete(5)})
    with pytest.raises(TreeSpaceMismatch, match=r"node 'action' \(root, product\).*'brake'"):
        make_codec(tree, missing_key)


@pytest.mark.parametrize(
    "space",
    [spaces.Text(5), spaces.Graph(BOX, None), spaces.Sequence(spaces.Discrete(2)),
     spaces.Dict({"a": spaces.Discrete(2), "say": spaces.Text(3)})],
)  # fmt: skip
def test_text_graph_and_sequence_spaces_get_a_clear_error(space):
    with pytest.raises(TreeSpaceMismatch, match=r"(Text|Graph|Sequence) spaces have no fixed size"):
        infer_tree(space)
    with pytest.raises(TreeSpaceMismatch, match=r"(Text|Graph|Sequence) spaces have no fixed size"):
        make_codec(infer_tree(spaces.Discrete(2)), space)


class _WrongActionEnv(gym.Env):
    observation_space = spaces.Box(0.0, 1.0, (1,), np.float32)
    action_space = spaces.Sequence(spaces.Discrete(2))


def test_training_on_an_unsupported_space_fails_before_any_step():
    with pytest.raises(TreeSpaceMismatch, match=r"Sequence spaces have no fixed size"):
        hierac.train(None, _WrongActionEnv, total_steps=10, verbose=0)
