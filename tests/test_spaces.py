"""The gymnasium bridge: codec round trips per convention, mismatch errors, inferred trees, masks."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from hierac import TreeSpaceMismatch, infer_tree, load_tree, make_codec
from hierac.spaces import ConcatCodec, OneOfCodec, TupleCodec

MOVING = load_tree("""
name: moving
root:
  kind: discrete
  options:
    accelerate: {kind: continuous, params: {power: [0.0, 1.0]}}
    turn: {kind: continuous, params: {direction: [-1.0, 1.0]}}
    brake: null
""")

THREE = load_tree("""
name: three
root:
  kind: discrete
  options:
    move:
      kind: discrete
      options:
        dash: {kind: continuous, params: {power: [0, 100], direction: [-180, 180]}}
        turn: {kind: continuous, params: {direction: [-180, 180]}}
    wait: null
    shoot: {kind: discrete, options: {left: null, centre: null, right: null}}
""")

TUPLE_SPACE = spaces.Tuple(
    (
        spaces.Discrete(3),
        spaces.Tuple(
            (spaces.Box(0.0, 1.0, (1,), np.float32), spaces.Box(-1.0, 1.0, (1,), np.float32), spaces.Box(0, 0, (0,)))
        ),
    )
)
CONCAT_SPACE = spaces.Tuple(
    (spaces.Discrete(3), spaces.Box(np.array([0, -1], np.float32), np.array([1, 1], np.float32)))
)


def _equal(a, b):
    if isinstance(a, tuple):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    return np.allclose(a, b, atol=1e-4)


@pytest.mark.parametrize(
    ("tree", "space", "cls"),
    [(MOVING, MOVING.to_space(), OneOfCodec), (THREE, THREE.to_space(), OneOfCodec),
     (MOVING, TUPLE_SPACE, TupleCodec), (MOVING, CONCAT_SPACE, ConcatCodec)],
)  # fmt: skip
def test_codec_is_chosen_by_shape_and_round_trips(tree, space, cls):
    codec = make_codec(tree, space)
    assert type(codec) is cls
    assert cls.space_for(tree) == space
    space.seed(0)
    for _ in range(50):
        action = space.sample()
        discrete, continuous = codec.decode(action)
        assert np.all(np.abs(continuous) <= 1.0 + 1e-6)
        again = codec.encode(discrete, continuous)
        assert space.contains(again)
        if cls is OneOfCodec:
            assert _equal(again, action)
        else:  # the chosen option and every option's parameters survive
            assert again[0] == action[0] and _equal(again[1], action[1])


def test_encode_rescales_and_clips_raw_samples():
    codec = make_codec(MOVING, MOVING.to_space())
    # accelerate with a raw sample far outside [-1, 1]: clipped to the upper bound 1.0
    action = codec.encode(np.array([0]), np.array([7.0, 0.0], np.float32))
    assert action[0] == 0 and action[1][0] == pytest.approx(1.0)
    action = codec.encode(np.array([1]), np.array([0.0, 0.0], np.float32))
    assert action[0] == 1 and action[1][0] == pytest.approx(0.0)  # the middle of [-1, 1]
    action = codec.encode(np.array([2]), np.array([0.3, 0.5], np.float32))
    assert action[0] == 2 and action[1].shape == (0,)


def test_encode_batch_gives_what_a_vector_env_accepts():
    env = gym.vector.SyncVectorEnv([lambda: _Echo(TUPLE_SPACE)] * 3)
    codec = make_codec(MOVING, env.single_action_space)
    actions = codec.encode_batch(np.array([[0], [1], [2]]), np.zeros((3, 2), np.float32))
    env.reset(seed=0)
    _, _, _, _, info = env.step(actions)
    assert list(info["choice"]) == [0, 1, 2]


class _Echo(gym.Env):
    observation_space = spaces.Box(0, 1, (1,), np.float32)

    def __init__(self, action_space):
        self.action_space = action_space

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(1, np.float32), {}

    def step(self, action):
        assert self.action_space.contains(action), action
        return np.zeros(1, np.float32), 0.0, False, False, {"choice": int(action[0])}


def test_mismatch_names_the_node_and_both_shapes():
    wrong_box = spaces.OneOf([spaces.Box(0.0, 2.0, (1,), np.float32), spaces.Box(-1.0, 1.0, (1,), np.float32),
                              spaces.Box(0, 0, (0,))])  # fmt: skip
    with pytest.raises(TreeSpaceMismatch, match=r"node 'accelerate' \(root.options.accelerate, continuous\)") as e:
        make_codec(MOVING, wrong_box)
    assert "Box(0.0, 1.0, (1,), float32)" in str(e.value) and "Box(0.0, 2.0, (1,), float32)" in str(e.value)
    with pytest.raises(TreeSpaceMismatch, match=r"node 'action' .* the tree gives OneOf\(.*\), the env has OneOf"):
        make_codec(MOVING, spaces.OneOf([spaces.Box(0, 1, (1,))] * 2))
    with pytest.raises(TreeSpaceMismatch, match="option 'brake' .* parameterless"):
        make_codec(MOVING, spaces.OneOf([spaces.Box(0.0, 1.0, (1,), np.float32),
                                         spaces.Box(-1.0, 1.0, (1,), np.float32), spaces.Discrete(2)]))  # fmt: skip
    with pytest.raises(TreeSpaceMismatch, match="not two-level"):
        make_codec(THREE, TUPLE_SPACE)
    for codec in (TupleCodec, ConcatCodec):  # the space of a convention for a tree it cannot encode
        with pytest.raises(TreeSpaceMismatch, match=f"tree '{THREE.name}' is not two-level"):
            codec.space_for(THREE)
    with pytest.raises(TreeSpaceMismatch, match="concatenated in option order"):
        make_codec(MOVING, spaces.Tuple((spaces.Discrete(3), spaces.Box(-1, 1, (3,), np.float32))))
    with pytest.raises(TreeSpaceMismatch, match=r"node 'action' .* the env has MultiBinary\(3\)"):
        make_codec(MOVING, spaces.MultiBinary(3))


def test_inferred_trees_fit_their_spaces():
    for space in (THREE.to_space(), TUPLE_SPACE, spaces.Discrete(4), spaces.Box(-2, 2, (3,), np.float32)):
        tree = infer_tree(space)
        codec = make_codec(tree, space)
        assert codec.space_for(tree) == space
    tree = infer_tree(THREE.to_space())
    assert [n.name for n in tree.nodes] == ["action", "action_0", "action_0_0", "action_0_1", "action_2"]
    assert infer_tree(CONCAT_SPACE).root.kind == "product"  # a plain Tuple: the discrete choice and all parameters
    with pytest.raises(TreeSpaceMismatch, match="finite"):
        infer_tree(spaces.Box(-np.inf, np.inf, (2,)))
    with pytest.raises(TreeSpaceMismatch, match=r"'action': parameter p1 \(flat index 1\) has low 2 and high 2"):
        infer_tree(spaces.Box(np.array([0.0, 2.0], np.float32), np.array([1.0, 2.0], np.float32)))


def test_an_unbounded_box_takes_a_tree_with_finite_ranges_inside_it():
    space = spaces.Box(np.array([-np.inf, 0.0], np.float32), np.array([np.inf, np.inf], np.float32))
    with pytest.raises(TreeSpaceMismatch, match="pass a tree whose continuous node gives each unbounded parameter"):
        infer_tree(space)
    tree = load_tree({"name": "ranges", "root": {"kind": "continuous", "params": {"a": [-2.0, 2.0], "b": [0.0, 3.0]}}})
    codec = make_codec(tree, space)
    action = codec.encode_batch(np.zeros((2, 0), np.int64), np.array([[-5.0, -5.0], [5.0, 5.0]], np.float32))
    np.testing.assert_allclose(action, [[-2.0, 0.0], [2.0, 3.0]])  # clipped into the tree's ranges
    below = load_tree({"name": "below", "root": {"kind": "continuous", "params": {"a": [-2.0, 2.0], "b": [-1.0, 3.0]}}})
    with pytest.raises(TreeSpaceMismatch, match=r"node 'action' \(root, continuous\) of tree 'below'"):
        make_codec(below, space)  # the env's finite bound 0 must be the tree's
