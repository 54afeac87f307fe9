"""Search spaces of hierac tune: the default one, and bad ones refused naming the field (no Optuna needed)."""

import pytest
import yaml

from hierac.config import HPPOConfig
from hierac.tuning_space import DEFAULT_SPACE, base_point, load_space


def test_the_default_space_holds_every_default():
    space = load_space(None)
    assert base_point(space, HPPOConfig()).keys() == DEFAULT_SPACE.keys()
    assert yaml.safe_load(yaml.safe_dump(DEFAULT_SPACE)) == DEFAULT_SPACE


@pytest.mark.parametrize(
    ("space", "message"),
    [
        ({"learning_rat": {"low": 0.1, "high": 1.0}}, "learning_rat: not an HPPOConfig field"),
        ({"gamma": {"low": 0.99}}, "gamma: expected {choices"),
        ({"gamma": {"low": 0.99, "high": 0.9}}, "gamma: low and high must be numbers with low < high"),
        ({"learning_rate": {"low": "1e-4", "high": 0.1}}, "low and high must be numbers"),
        ({"ent_coef": {"low": 0.0, "high": 0.1, "log": True}}, "true needs low > 0"),
        ({"n_steps": {"choices": []}}, "n_steps: choices must be a non-empty list"),
    ],
)
def test_bad_search_spaces_are_refused_naming_the_field(space, message):
    with pytest.raises(ValueError, match=message.replace("{", r"\{").replace("(", r"\(")):
        load_space(space)


def test_the_tune_command_has_help_and_refuses_a_bad_space_in_one_line(tmp_path, capsys):
    from hierac.cli import main

    assert main(["tune", "--help"]) == 0
    assert "usage: hierac tune" in capsys.readouterr().out
    space = tmp_path / "space.yaml"
    space.write_text("gamma: {low: 0.99}\n")
    argv = ["tune", "moving", "hierac_envs/Moving-v0", "--trials", "2", "--steps", "1024", "--space", str(space)]
    assert main([*argv, "--out", str(tmp_path / "study")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: search space: gamma: expected {choices") and err.count("\n") == 1
