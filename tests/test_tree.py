"""Action trees: loading, validation errors with paths, YAML round trips, the networkx view."""

import types
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import hierac
from hierac import ActionTree, TreeError, load_tree

TREES = sorted((Path(__file__).parent.parent / "action_trees").glob("*.yaml"))

MOVING = """
name: moving
root:
  kind: discrete
  name: action
  options:
    accelerate: {kind: continuous, params: {power: [0.0, 1.0]}}
    turn:       {kind: continuous, params: {direction: [-1.0, 1.0]}}
    brake:      null
"""


def test_every_bundled_tree_loads_and_round_trips_through_yaml(tmp_path):
    assert len(TREES) >= 5  # the paper's tasks, then the benchmarks
    for path in TREES:
        tree = load_tree(path)
        assert load_tree(tree.to_yaml()) == tree
        tree.save(tmp_path / path.name)
        assert load_tree(tmp_path / path.name) == tree
        assert load_tree(tree.to_dict()) == tree


def test_path_text_and_dict_give_the_same_tree(tmp_path):
    (tmp_path / "moving.yaml").write_text(MOVING)
    from_text = load_tree(MOVING)
    assert load_tree(tmp_path / "moving.yaml") == from_text
    assert load_tree(str(tmp_path / "moving.yaml")) == from_text
    assert load_tree(yaml.safe_load(MOVING)) == from_text


def test_nodes_are_in_pre_order_with_default_names():
    tree = load_tree(MOVING)
    assert [n.name for n in tree.nodes] == ["action", "accelerate", "turn"]
    assert [n.parent for n in tree.nodes] == [None, 0, 0]
    assert [n.option for n in tree.nodes] == [None, 0, 1]
    assert tree.nodes[2].path == "root.options.turn"
    assert tree.depth == 2


def test_to_space_is_nested_oneof():
    tree = load_tree(Path(__file__).parent.parent / "action_trees/football_3level.yaml")
    box2 = gym.spaces.Box(np.array([0, -180], np.float32), np.array([100, 180], np.float32))
    box1 = gym.spaces.Box(-180.0, 180.0, (1,), np.float32)
    expected = gym.spaces.OneOf([gym.spaces.OneOf([box2, box1]), gym.spaces.OneOf([box2, gym.spaces.Discrete(3)])])
    assert tree.to_space() == expected
    assert load_tree(MOVING).to_space().spaces[2].shape == (0,)
    assert tree.depth == 3


@pytest.mark.parametrize(
    ("text", "where", "what"),
    [
        ("root: {kind: discrete, options: {}}", "root.options", "must not be empty"),
        ("root: {kind: continuous, params: {}}", "root.params", "must not be empty"),
        ("root: {kind: continuous, params: {p: [1, 0]}}", "root.params.p", "low < high"),
        ("root: {kind: continuous, params: {p: [0, .inf]}}", "root.params.p", "finite"),
        ("root: {kind: continuous, params: {p: [0, .nan]}}", "root.params.p", "finite"),
        ("root: {kind: continuous, params: {p: [0]}}", "root.params.p", "expected [low, high]"),
        ("root: {kind: continuous, params: {p: [0, 1, 2]}}", "root.params.p", "at most 2"),
        ("root: {kind: continuous, params: {p: 3}}", "root.params.p", "expected [low, high]"),
        ("root: {kind: discret, options: {a: null}}", "root", "unknown node kind 'discret'"),
        ("root: {options: {a: null}}", "root", "missing 'kind'"),
        ("root: {kind: discrete, optons: {a: null}}", "root.optons", "unknown key 'optons'"),
        (
            "root: {kind: discrete, options: {kick: {kind: continuous, params: {power: [5, 5]}}}}",
            "root.options.kick.params.power",
            "low < high",
        ),
        (
            "root: {kind: discrete, options: {kick: {kind: continuous, params: {p: [0, 1]}, periodic: [q]}}}",
            "root.options.kick",
            "periodic names ['q'] are not parameters of this node",
        ),
        (
            "root: {kind: continuous, params: {p: [0, 1]}, not_periodic: [q]}",
            "root",
            "not_periodic names ['q'] are not parameters of this node",
        ),
        (
            "root: {kind: continuous, params: {p: [0, 1]}, periodic: [p], not_periodic: [p]}",
            "root",
            "parameters ['p'] are in both periodic and not_periodic",
        ),
        (
            "root: {kind: discrete, options: {continuous: {kind: continuous, params: {p: [0, 1]}, colour: red}}}",
            "root.options.continuous.colour",
            "unknown key",
        ),
    ],
)
def test_malformed_trees_name_the_path_and_what_was_expected(text, where, what):
    with pytest.raises(TreeError) as info:
        load_tree("name: t\n" + text)
    message = str(info.value)
    assert f"  {where}: " in message
    assert what in message


def test_parameters_spanning_a_full_turn_are_found_unless_marked():
    params = {"rad": [-3.141592653589793, 3.141592653589793], "deg": [0, 360], "half": [-90, 90], "p": [0, 1]}
    node = load_tree({"name": "t", "root": {"kind": "continuous", "params": params}}).root
    assert node.unmarked_full_turns == ["rad", "deg"]
    marked = {"kind": "continuous", "params": params, "periodic": ["rad"], "not_periodic": ["deg"]}
    assert load_tree({"name": "t", "root": marked}).root.unmarked_full_turns == []
    for path in TREES:  # the bundled trees train without a SeamWarning
        assert all(not getattr(info.node, "unmarked_full_turns", []) for info in load_tree(path).nodes), path.name


def test_duplicate_names_name_both_paths():
    text = """
name: t
root:
  kind: discrete
  options:
    a: {kind: continuous, params: {p: [0, 1]}}
    b: {kind: continuous, name: a, params: {q: [0, 1]}}
"""
    with pytest.raises(TreeError, match=r"'a' is used twice, at root.options.a and at root.options.b"):
        load_tree(text)


def test_not_a_mapping_and_bad_yaml_and_missing_file(tmp_path):
    with pytest.raises(TreeError, match="expected a mapping"):
        load_tree("- 1\n- 2\n")
    with pytest.raises(TreeError, match="not valid YAML"):
        load_tree("name: [unclosed\nroot: 1\n")
    with pytest.raises(FileNotFoundError, match="nope.yaml"):
        load_tree(tmp_path / "nope.yaml")


def test_yaml_cannot_run_code(tmp_path):
    evil = "name: !!python/object/apply:os.system ['echo pwned > %s']\nroot: {kind: discrete, options: {a: null}}\n"
    target = tmp_path / "pwned"
    with pytest.raises(TreeError, match="not valid YAML"):
        load_tree(evil % target)
    assert not target.exists()


def test_graph_view_has_kinds_bounds_and_option_edges():
    graph = load_tree(MOVING).to_graph()
    assert graph.nodes["accelerate"]["kind"] == "continuous"
    assert graph.nodes["accelerate"]["params"] == {"power": (0.0, 1.0)}
    assert graph.edges["action", "turn"]["option"] == "turn"
    assert graph.nodes["action.brake"]["kind"] == "none"  # the parameterless option
    assert list(graph.successors("action")) == ["accelerate", "turn", "action.brake"]


def test_json_schema_describes_both_node_kinds():
    schema = ActionTree.model_json_schema()
    text = str(schema)
    assert "DiscreteNode" in text and "ContinuousNode" in text
    assert schema["additionalProperties"] is False


def test_public_names_are_exported_and_exist():
    for name in hierac.__all__:
        assert hasattr(hierac, name), name
    public = {n for n in dir(hierac) if not n.startswith("_")} - set(hierac.__all__)
    # what is not in __all__ is a submodule, never a stray public name
    assert all(isinstance(getattr(hierac, n), types.ModuleType) for n in public), public
