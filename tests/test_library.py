"""The API's edges: a user's own codec through save and load, resuming with other settings, files that are not
agent files."""

import contextual
import pytest
import torch

import hierac
from hierac.spaces import ConcatCodec

TINY = {"n_envs": 2, "n_steps": 32, "n_epochs": 1}


class RenamedConcat(ConcatCodec):
    """A user's codec: the gym-hybrid convention under a name of its own."""

    name = "test_library.renamed_concat"


class OtherConcat(contextual.TwoLevelConcat):
    """Another env with the same spaces."""


def _train(**kwargs):
    kwargs = {"total_steps": 64, "seed": 0, "config": TINY, "verbose": 0, **kwargs}
    return hierac.train(contextual.TWO_LEVEL_TREE, contextual.TwoLevelConcat, **kwargs)


def test_a_custom_codec_survives_save_and_load(tmp_path):
    agent = _train(codec=RenamedConcat)
    loaded = hierac.load_agent(agent.save(tmp_path / "agent.pt"))
    assert type(loaded.codec) is RenamedConcat
    env = contextual.TwoLevelConcat()
    for seed in range(5):
        obs, info = env.reset(seed=seed)
        action = loaded.act(obs, info)
        assert env.action_space.contains(action) and repr(action) == repr(agent.act(obs, info))


def test_a_codec_without_its_own_name_is_refused_before_training():
    class Unnamed(ConcatCodec):
        pass

    with pytest.raises(ValueError, match=r"Unnamed has no name of its own"):
        _train(codec=Unnamed)
    with pytest.raises(ValueError, match=r"codec name .concat. of .*Clash is taken by ConcatCodec"):

        class Clash(ConcatCodec):
            name = "concat"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("lib") / "run"
    _train(run_dir=folder)
    return folder


@pytest.mark.parametrize(
    ("change", "named"),
    [
        ({"config": {**TINY, "learning_rate": 1e-3}}, r"config learning_rate: 0.0003 in the run, 0.001 given"),
        ({"env": OtherConcat}, r"env: 'TwoLevelConcat' in the run, 'OtherConcat' given"),
        ({"tree": contextual.TWO_LEVEL_TREE.replace("two_level", "other")}, r"tree name: 'two_level' in the run"),
        (
            {"tree": contextual.TWO_LEVEL_TREE.replace("[-2, 2]}}", "[-2, 2]}, conditioning: parent}")},
            r"tree node at root.options.b: .*'conditioning': None.* in the run, .*'conditioning': 'parent'",
        ),
    ],
)
def test_resume_with_another_tree_config_or_env_is_refused_naming_it(run, change, named):
    kwargs = {"tree": None, "env": contextual.TwoLevelConcat, "total_steps": 128, "verbose": 0, **change}
    with pytest.raises(hierac.ResumeMismatch, match=named):
        hierac.train(kwargs.pop("tree"), kwargs.pop("env"), resume=run, **kwargs)


def test_resume_with_the_runs_own_settings_continues(run):
    agent = hierac.train(None, contextual.TwoLevelConcat, total_steps=128, resume=run, config=TINY, verbose=0)
    assert agent.history[-1]["steps"] == 128


@pytest.mark.parametrize("content", [b"", b"name: moving\n", bytes(range(256)) * 4, "torch", "checkpoint"], ids=repr)
def test_a_file_that_is_not_an_agent_file_is_refused_naming_it(tmp_path, run, content):
    path = tmp_path / "agent.pt"
    if content == "torch":
        torch.save({"weights": torch.zeros(3)}, path)
    elif content == "checkpoint":
        path = run / "checkpoint.pt"
    else:
        path.write_bytes(content)
    with pytest.raises(ValueError, match=rf"{path} is not a hierac agent file"):
        hierac.load_agent(path)
