"""Bad input at scale: generated malformed trees, configs and action spaces. Every case either works or ends in a
ValueError (or a subclass) whose message names the place (a tree path, a config key, a node or the space),
never in an error from inside pydantic, numpy or torch. 600 cases in all (MAX_EXAMPLES), the same ones on
every run."""

import re

import numpy as np
from gymnasium import spaces
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hierac import HPPOConfig, TreeError, TreeSpaceMismatch, infer_tree, load_config, load_tree, make_codec
from hierac.config import check_node_keys

MAX_EXAMPLES = {"trees": 200, "configs": 200, "spaces": 200}
PROPERTY = settings(derandomize=True, database=None, deadline=None, suppress_health_check=[HealthCheck.too_slow])

names = st.text(alphabet="abxy_", max_size=3)
junk = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-3, 3),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(alphabet="ab1:-[", max_size=3),
)
bounds = st.one_of(junk, st.lists(st.one_of(junk, st.floats(-2, 2)), max_size=3))
optional_node_keys = {"name": st.one_of(names, junk), "conditioning": st.sampled_from(["none", "parent", "sideways"])}
continuous = st.fixed_dictionaries(
    {"kind": st.just("continuous"), "params": st.one_of(junk, st.dictionaries(names, bounds, max_size=3))},
    optional={**optional_node_keys, "periodic": st.lists(names, max_size=2), "bogus": junk},
)


def _inner(children: st.SearchStrategy) -> st.SearchStrategy:
    options = st.one_of(junk, st.dictionaries(names, st.one_of(st.none(), children), max_size=3))
    return st.one_of(
        st.fixed_dictionaries({"kind": st.sampled_from(["discrete", "choice"]), "options": options},
                              optional=optional_node_keys),  # fmt: skip
        st.fixed_dictionaries({"kind": st.just("product"), "children": options},
                              optional={**optional_node_keys, "space": st.sampled_from(["tuple", "dict", "set"])}),
    )  # fmt: skip


nodes = st.recursive(st.one_of(continuous, junk), _inner, max_leaves=6)
trees = st.fixed_dictionaries(
    {"name": st.one_of(names, junk), "root": nodes}, optional={"conditioning": junk, "extra": junk}
)
# a message line that names its place: the tree's own field, or a path from the root
PLACE = re.compile(r"^  (name|conditioning|extra|root|tree)(\.[^:]*)?: \S")


@settings(PROPERTY, max_examples=MAX_EXAMPLES["trees"])
@given(trees)
def test_a_malformed_tree_is_refused_naming_each_place(data):
    try:
        tree = load_tree(data)
    except TreeError as exc:
        head, *lines = str(exc).splitlines()
        assert head.startswith("invalid action tree (dict)"), exc
        assert lines and all(PLACE.match(line) for line in lines), exc
    else:
        assert load_tree(tree.to_dict()) == tree  # what loads is a real tree


FIELDS = sorted(HPPOConfig.model_fields)
configs = st.dictionaries(
    st.one_of(st.sampled_from(FIELDS), names),
    st.one_of(junk, st.lists(junk, max_size=2), st.dictionaries(names, junk, max_size=2), st.integers(-10, 300)),
    max_size=4,
)
MOVING_NODES = ["action", "accelerate", "turn"]


@settings(PROPERTY, max_examples=MAX_EXAMPLES["configs"])
@given(configs)
def test_a_malformed_config_is_refused_naming_each_key(data):
    try:
        config = load_config(data)
        check_node_keys(config, MOVING_NODES, "tree 'moving'")
    except ValueError as exc:
        message = str(exc)
        if message.startswith("invalid HPPOConfig (dict):"):
            lines = message.splitlines()[1:]
            assert lines and all(re.match(r"^  (config|\w+)(\.[^:]*)?: \S", line) for line in lines), message
            assert all(line.split(":")[0].strip().split(".")[0] in {*data, "config"} for line in lines), message
        else:  # a per-node setting naming a node the tree lacks
            assert re.match(r"^config key '\w+' names node\(s\) .* that tree 'moving' does not have", message), message


box_bounds = st.sampled_from([(-1.0, 1.0), (0.0, 5.0), (-np.inf, np.inf), (0.0, np.inf)])
shapes = st.sampled_from([(), (0,), (1,), (2,), (2, 2)])
leaf_spaces = st.one_of(
    st.builds(spaces.Discrete, st.integers(1, 4), start=st.integers(-2, 2)),
    st.builds(
        lambda b, shape, dtype: spaces.Box(b[0], b[1], shape, dtype),
        box_bounds,
        shapes,
        st.sampled_from([np.float32, np.float64]),
    ),  # fmt: skip
    st.builds(spaces.MultiDiscrete, st.lists(st.integers(1, 3), min_size=1, max_size=3)),
    st.builds(spaces.MultiBinary, st.integers(1, 3)),
    st.builds(spaces.Text, st.integers(1, 3)),
)
action_spaces = st.recursive(
    leaf_spaces,
    lambda inner: st.one_of(
        st.builds(spaces.Tuple, st.lists(inner, min_size=0, max_size=3)),
        st.builds(spaces.Dict, st.dictionaries(st.text(alphabet="abc", min_size=1, max_size=2), inner, max_size=3)),
        st.builds(spaces.OneOf, st.lists(inner, min_size=1, max_size=3)),
    ),
    max_leaves=5,
)
MOVING = load_tree("moving")


@settings(PROPERTY, max_examples=MAX_EXAMPLES["spaces"])
@given(action_spaces)
def test_an_action_space_either_fits_or_is_refused_naming_the_node_or_space(space):
    for tree in (None, MOVING):
        try:
            make_codec(infer_tree(space) if tree is None else tree, space)
        except TreeSpaceMismatch as exc:
            assert re.search(r"node '\w+' \(root|action space|cannot infer a tree", str(exc)), exc
