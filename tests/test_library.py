"""The API's edges: a user's own codec through save and load, resuming with other settings, files that are not
agent files, arguments and env values checked where they enter."""

import re

import contextual
import numpy as np
import pytest
import torch

import hierac
from hierac import arguments
from hierac.config import config_changes
from hierac.spaces import ConcatCodec

TINY = {"n_envs": 2, "n_steps": 32, "n_epochs": 1}


class RenamedConcat(ConcatCodec):
    """A user's codec: the gym-hybrid convention under a name of its own."""

    name = "test_library.renamed_concat"


class OtherConcat(contextual.TwoLevelConcat):
    """Another env with the same spaces."""


def _train(env=contextual.TwoLevelConcat, **kwargs):
    kwargs = {"total_steps": 64, "seed": 0, "config": TINY, "verbose": 0, **kwargs}
    return hierac.train(contextual.TWO_LEVEL_TREE, env, **kwargs)


def test_a_custom_codec_survives_save_and_load(tmp_path):
    agent = _train(codec=RenamedConcat)
    loaded = hierac.load_agent(agent.save(tmp_path / "agent.pt"))
    assert type(loaded.codec) is RenamedConcat
    env = contextual.TwoLevelConcat()
    for seed in range(5):
        obs, info = env.reset(seed=seed)
        action = loaded.act(obs, info)
        assert env.action_space.contains(action) and repr(action) == repr(agent.act(obs, info))


def test_an_agent_saved_before_a_field_existed_loads_with_what_it_trained_with():
    agent = _train()
    state = agent.state_dict()
    for key in ("pull_measure", "ent_stop_frac", "late_ent_coef"):  # fields that came with changed defaults
        del state["config"][key]
    config = type(agent).from_state_dict(state).config
    assert (config.pull_measure, config.ent_stop_frac, config.late_ent_coef) == ("entropy", 1.0, 0.0)
    assert hierac.HPPOConfig().pull_measure == "least_option_log"


def test_a_saved_config_names_only_what_differs_from_today_and_the_bound_fields_only_with_their_penalty():
    fields = hierac.HPPOConfig().model_dump(mode="json")
    del fields["mean_bound_coef"], fields["mean_bound_margin"], fields["mean_bound_encoder"]  # before the penalty
    assert config_changes(fields) == "HPPOConfig()"
    fields["mean_bound_coef"] = 0.0
    assert config_changes(fields) == "HPPOConfig()"
    fields["mean_bound_coef"] = 1.0  # saved with the penalty, before its margin: from the bound, through the encoder
    assert config_changes(fields) == "HPPOConfig(mean_bound_coef=1.0, mean_bound_margin=0.0, mean_bound_encoder=True)"
    fields["mean_bound_margin"] = 1.0  # saved with the margin, before the encoder's part had a field
    assert config_changes(fields) == "HPPOConfig(mean_bound_coef=1.0, mean_bound_encoder=True)"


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
        ({"config": {**TINY, "learning_rate": 3e-3}}, r"config learning_rate: 0.001 in the run, 0.003 given"),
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


def test_resume_true_continues_the_run_dir_and_a_second_folder_is_refused(run, tmp_path):
    agent = hierac.train(None, contextual.TwoLevelConcat, total_steps=128, run_dir=run, resume=True, verbose=0)
    assert agent.history[-1]["steps"] == 128
    with pytest.raises(ValueError, match=r"resume=True continues the run in run_dir: pass run_dir="):
        hierac.train(None, contextual.TwoLevelConcat, total_steps=128, resume=True, verbose=0)
    with pytest.raises(ValueError, match=r"run_dir '.*other' and resume '.*run' are different folders"):
        hierac.train(None, contextual.TwoLevelConcat, total_steps=128, run_dir=tmp_path / "other", resume=run)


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


@pytest.mark.parametrize("value", [0, -5, 1.5, "1000", True, None, float("nan")])
def test_a_budget_that_is_not_a_whole_positive_number_is_refused_naming_it(value):
    with pytest.raises(ValueError, match=rf"total_steps must be a whole number >= 1, got {re.escape(repr(value))}"):
        _train(total_steps=value)


@pytest.mark.parametrize(("argument", "value"), [("seed", -1), ("seed", "0"), ("seed", 0.5), ("checkpoint_every", 0)])
def test_bad_seeds_and_counts_are_refused_naming_them(argument, value):
    with pytest.raises(ValueError, match=rf"^{argument} must be"):
        _train(**{argument: value})
    with pytest.raises(ValueError, match=r"^stop_at_success must be None or a number in \[0, 1\]"):
        _train(stop_at_success=1.5)


def test_whole_numbers_written_as_floats_are_accepted():
    assert arguments.count("total_steps", 1e6) == 1_000_000 and arguments.seed("seed", np.int64(3)) == 3


def test_evaluate_refuses_bad_episode_counts_and_seeds():
    agent = _train()
    for kwargs, named in [({"episodes": 0}, "episodes"), ({"seed": -3}, "seed"), ({"n_envs": 0}, "n_envs")]:
        with pytest.raises(ValueError, match=rf"^{named} must be"):
            agent.evaluate(contextual.TwoLevelConcat, **kwargs)


def _misbehaving(reward=None, obs=None):
    """TwoLevelConcat whose third step returns ``reward`` and/or ``obs`` instead of its own."""

    class Misbehaving(contextual.TwoLevelConcat):
        steps = 0

        def step(self, action):
            out = list(super().step(action))
            Misbehaving.steps += 1
            if Misbehaving.steps == 3:
                out[0] = out[0] if obs is None else obs
                out[1] = out[1] if reward is None else reward
            return tuple(out)

    return Misbehaving


@pytest.mark.parametrize(
    ("env", "error", "message"),
    [
        (_misbehaving(reward="1"), hierac.EnvOutputError, r"env \d \('Misbehaving'\) returned the reward '1': not a"),
        (_misbehaving(reward=np.ones(2)), hierac.EnvOutputError, r"returned the reward array\(\[1., 1.\]\): not a"),
        (_misbehaving(reward=float("inf")), hierac.NonFiniteError, r"'Misbehaving' returned a non-finite reward"),
        (_misbehaving(obs=np.zeros(5, np.float32)), hierac.EnvOutputError, r"observation of shape \(5,\) and dtype"),
        (_misbehaving(obs=np.array(["a"] * 3)), hierac.EnvOutputError, r"observation of shape \(3,\) and dtype <U1"),
    ],
)
def test_env_values_outside_its_spaces_are_refused_naming_the_env(env, error, message):
    with pytest.raises(error, match=message):
        _train(env=env)


class _OldGymStep(contextual.TwoLevelConcat):
    """The old gym API's step: (obs, reward, done, info)."""

    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        return obs, reward, terminated or truncated, info


class _OldGymReset(contextual.TwoLevelConcat):
    """The old gym API's reset: the observation alone."""

    def reset(self, *, seed=None, options=None):
        return super().reset(seed=seed, options=options)[0]


@pytest.mark.parametrize(
    ("env", "message"),
    [(_OldGymStep, r"env 0 \('_OldGymStep'\) returned a tuple of 4 from step\(\); a gymnasium env returns \(obs, "
                   r"reward, terminated, truncated, info\)"),
     (_OldGymReset, r"env 0 \('_OldGymReset'\) returned a value of type ndarray from reset\(\); a gymnasium env "
                    r"returns \(obs, info\)\. An env written for the old gym API .* shimmy's")],
)  # fmt: skip
def test_an_env_of_the_old_gym_api_is_refused_naming_the_call_and_a_wrapper(env, message):
    with pytest.raises(hierac.EnvOutputError, match=message):
        _train(env=env)


def test_act_refuses_an_observation_of_another_size_or_not_finite():
    agent = _train()
    size = agent.observations.size
    with pytest.raises(ValueError, match=rf"of shape \({2 * size},\) \({2 * size} values\) where {size} values"):
        agent.act(np.zeros(2 * size, np.float32))  # reshaped, it would be a batch of two
    with pytest.raises(ValueError, match=rf"in a batch of shape \(3, {size + 1}\)"):
        agent.act_batch(np.zeros((3, size + 1), np.float32))
    obs = np.zeros(size, np.float32)
    obs[1] = np.nan
    with pytest.raises(hierac.NonFiniteError, match=r"not finite \(at \[row, value\] \[\[0, 1\]\]\)"):
        agent.act(obs)
