"""hierac tune on a tiny budget: the study on disk, best.yaml, resume, failed trials (needs Optuna)."""

import json

import pytest

from hierac.config import HPPOConfig, load_config
from hierac.tree import load_tree
from hierac.tuning import CHECKPOINTS, run_trial, tune

optuna = pytest.importorskip("optuna")
pytestmark = pytest.mark.ray


def load_study(out):
    return optuna.load_study(study_name="hierac-tune", storage=f"sqlite:///{out / 'study.db'}")


MOVING = ("moving", "hierac_envs/Moving-v0")
TINY = {"steps": 1024, "episodes": 2, "config": {"n_envs": 4, "n_steps": 128}}


def test_tune_writes_the_study_and_best_yaml_and_resumes(tmp_path, capsys):
    space = {"learning_rate": {"low": 1.0e-4, "high": 1.0e-3, "log": True}}
    best = tune(*MOVING, trials=2, out=tmp_path, space=space, **TINY)
    study = load_study(tmp_path)
    assert [t.state.name for t in study.trials] == ["COMPLETE", "COMPLETE"]
    assert study.trials[0].params == {"learning_rate": HPPOConfig().learning_rate}  # the base config comes first
    assert load_config(tmp_path / "best.yaml").learning_rate == best["learning_rate"]
    assert best["learning_rate"] == study.best_params["learning_rate"]
    assert (tmp_path / "trials.png").stat().st_size > 0
    assert "| 0 | complete |" in (tmp_path / "summary.md").read_text()
    capsys.readouterr()
    tune(*MOVING, trials=3, out=tmp_path, space=space, **TINY)  # one more trial, the first two are kept
    assert len(load_study(tmp_path).trials) == 3
    assert "[trial 2, 3/3]" in capsys.readouterr().out
    with pytest.raises(ValueError, match=r"other settings \(steps\)"):
        tune(*MOVING, trials=4, out=tmp_path, space=space, **{**TINY, "steps": 2048})


def test_failing_trials_are_recorded_with_their_error_and_the_study_goes_on(tmp_path):
    # 1000 minibatches of a 512-transition batch: the config refuses; a log-std of 1000 with no cap on the std:
    # the loss is not finite
    default = HPPOConfig().init_log_std  # the base config's values are choices, so trial 0 is that config
    space = {"n_minibatches": {"choices": [4, 1000]}, "init_log_std": {"choices": [default, 1000.0]}}
    uncapped = {**TINY, "config": {**TINY["config"], "max_std": None}}
    tune(*MOVING, trials=4, out=tmp_path, space=space, seed=1, **uncapped)  # seed 1: the sampler picks each kind
    study = load_study(tmp_path)
    assert len(study.trials) == 4
    kinds = [(t.params["n_minibatches"], t.params["init_log_std"]) for t in study.trials]
    assert kinds[0] == (4, default) and (4, 1000.0) in kinds and kinds[-1][0] == 1000
    for trial in study.trials:
        if trial.params["n_minibatches"] == 1000:
            assert trial.state.name == "FAIL" and "smaller than n_minibatches" in trial.user_attrs["error"]
        elif trial.params["init_log_std"] == 1000.0:
            assert trial.state.name == "FAIL" and "NonFiniteError" in trial.user_attrs["error"]
        else:
            assert trial.state.name == "COMPLETE"


def test_a_trial_below_the_completed_ones_is_pruned_and_its_result_is_json():
    reference = [(1e9, dict.fromkeys(range(1, CHECKPOINTS + 1), 1e9))] * 4  # four completed, far better trials
    result = run_trial(load_tree("moving"), "hierac_envs/Moving-v0", {"n_envs": 4, "n_steps": 128}, steps=2048,
                       seed=0, episodes=2, metric="return", reference=reference)  # fmt: skip
    assert result["pruned"] is True and "value" not in result and result["steps"] < 2048
    assert json.loads(json.dumps(result))["pruned"] is True
