"""Run folders, checkpoints and resume, callbacks, early stopping."""

import csv
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import contextual
import pytest
import torch

import hierac

CONFIG = dict(n_envs=4, n_steps=32)  # 128 steps per update
TESTS = Path(__file__).parent


def _updates(run: Path) -> list[int]:
    with (run / "metrics.csv").open() as f:
        return [int(row["update"]) for row in csv.DictReader(f)]


def test_run_folder_holds_tree_config_metrics_checkpoint_and_agent(tmp_path):
    run = tmp_path / "run"
    agent = hierac.train(contextual.THREE_LEVEL_TREE, contextual.ThreeLevelOneOf, total_steps=128 * 5, seed=0,
                         config=CONFIG, verbose=0, run_dir=run, checkpoint_every=2)  # fmt: skip
    assert sorted(p.name for p in run.iterdir() if p.name != "tensorboard") == [
        "agent.pt", "checkpoint.pt", "config.yaml", "metrics.csv", "run.json", "tree.yaml"]  # fmt: skip
    assert hierac.load_tree(run / "tree.yaml") == agent.tree
    assert hierac.load_config(run / "config.yaml") == agent.config
    assert _updates(run) == [1, 2, 3, 4, 5]
    state = torch.load(run / "checkpoint.pt", weights_only=True)
    assert state["update"] == 5 and state["steps"] == 640
    loaded = hierac.load_agent(run / "agent.pt")
    obs, info = contextual.ThreeLevelOneOf().reset(seed=0)
    assert repr(loaded.act(obs, info)) == repr(agent.act(obs, info))
    with pytest.raises(FileExistsError, match="already holds a run"):
        hierac.train(contextual.THREE_LEVEL_TREE, contextual.ThreeLevelOneOf, total_steps=128, config=CONFIG,
                     verbose=0, run_dir=run)  # fmt: skip


def test_resume_continues_to_the_requested_steps(tmp_path):
    run = tmp_path / "run"
    hierac.train(contextual.THREE_LEVEL_TREE, contextual.ThreeLevelOneOf, total_steps=128 * 3, seed=1,
                 config=CONFIG, verbose=0, run_dir=run)  # fmt: skip
    agent = hierac.train(None, contextual.ThreeLevelOneOf, total_steps=128 * 6, verbose=0, resume=run)
    assert [m["update"] for m in agent.history] == [1, 2, 3, 4, 5, 6]
    assert agent.history[-1]["steps"] == 128 * 6
    assert _updates(run) == [1, 2, 3, 4, 5, 6]


KILLED_RUN = """
import contextual, hierac
hierac.train(contextual.THREE_LEVEL_TREE, contextual.ThreeLevelOneOf, total_steps=128 * 100_000, seed=0,
             config=dict(n_envs=4, n_steps=32), verbose=0, run_dir={run!r}, checkpoint_every=1)
"""


def test_a_run_killed_with_sigkill_resumes_and_finishes(tmp_path):
    run = tmp_path / "run"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(TESTS), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen([sys.executable, "-c", textwrap.dedent(KILLED_RUN.format(run=str(run)))], env=env)
    try:
        deadline = time.time() + 120
        while time.time() < deadline and not ((run / "metrics.csv").exists() and len(_updates(run)) >= 4):
            time.sleep(0.2)
        assert proc.poll() is None, "the training process ended before it could be killed"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    done = torch.load(run / "checkpoint.pt", weights_only=True)["update"]  # intact after the kill
    assert done >= 3
    total = 128 * (done + 3)
    agent = hierac.train(None, contextual.ThreeLevelOneOf, total_steps=total, verbose=0, resume=run)
    assert agent.history[-1]["steps"] == total
    assert _updates(run) == list(range(1, done + 4))  # rows written after the checkpoint were dropped
    assert not list(run.glob("*.tmp")) and not list(run.glob(".*.tmp"))


def test_callbacks_and_early_stop():
    episodes, updates = [], []
    agent = hierac.train(contextual.TWO_LEVEL_TREE, contextual.TwoLevelConcat, total_steps=128 * 4, seed=0,
                         config=CONFIG, verbose=0, on_episode=episodes.append,
                         on_update=lambda m: updates.append(m["update"]) or m["update"] < 2)  # fmt: skip
    assert updates == [1, 2] and len(agent.history) == 2
    assert len(episodes) == 256  # one-step episodes
    assert set(episodes[0]) == {"env", "return", "length", "success", "steps"} and episodes[0]["length"] == 1
    # the success rate over 100 episodes is >= 0 from the first update on: stops after one
    stopped = hierac.train(contextual.TWO_LEVEL_TREE, contextual.TwoLevelConcat, total_steps=128 * 4, seed=0,
                           config=CONFIG, verbose=0, stop_at_success=0.0)  # fmt: skip
    assert len(stopped.history) == 1
