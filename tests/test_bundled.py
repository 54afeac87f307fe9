"""Bundled trees: found by name or env id, through the API and the command line, equal to action_trees/."""

from pathlib import Path

import gymnasium as gym
import pytest

import hierac_envs  # noqa: F401  (registers the ids)
from hierac import TreeError, bundled_trees, load_tree
from hierac.bundled import bundled_tree_name
from hierac.cli import main

TREES = Path(__file__).resolve().parents[1] / "action_trees"
ENV_IDS = sorted(env_id for env_id in gym.registry if env_id.startswith("hierac_envs/"))


def test_the_bundled_trees_are_the_repos_action_trees():
    assert bundled_trees() == sorted(path.stem for path in TREES.glob("*.yaml"))
    for name in bundled_trees():
        assert load_tree(name) == load_tree(TREES / f"{name}.yaml")


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_every_bundled_env_has_a_bundled_tree_that_fits_it(env_id):
    name = bundled_tree_name(env_id)
    assert name is not None, f"no bundled tree for {env_id}: add action_trees/<its name in snake_case>.yaml"
    assert load_tree(env_id) == load_tree(name)
    assert load_tree(env_id).to_space() == gym.make(env_id).action_space


def test_an_env_id_matches_ignoring_case_underscores_and_version():
    assert bundled_tree_name("hierac_envs/Football3Level-v0") == "football_3level"
    assert bundled_tree_name("hierac_envs/HalfFieldFootball-v7") == "half_field_football"
    assert bundled_tree_name("some_module:Moving-v1") == "moving"
    assert bundled_tree_name("CartPole-v1") is None


def test_an_unknown_name_lists_the_bundled_trees():
    with pytest.raises(TreeError, match=r"bundled tree \(catching_point, .*moving"):
        load_tree("movign")
    with pytest.raises(FileNotFoundError, match="bundled trees: catching_point, "):
        load_tree("no_such_tree.yaml")


def test_the_command_line_takes_a_bundled_tree_by_name_or_env_id(capsys, tmp_path):
    assert main(["tree", "hierac_envs/Football3Level-v0", "--png", str(tmp_path / "t.png")]) == 0
    assert "football_3level: 3 levels" in capsys.readouterr().out
    assert (tmp_path / "t.png").stat().st_size > 0
    assert main(["tree", "movign"]) == 2
    assert "bundled trees: catching_point" in capsys.readouterr().err
