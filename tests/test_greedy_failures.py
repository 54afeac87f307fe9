"""Where a greedy policy fails (benchmarks/greedy_failures.py): success by start state, with a forced first step."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

import hierac
import hierac_envs  # noqa: F401  (registers Goal-v0)

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "greedy_failures.py"


@pytest.fixture(scope="module")
def goal_agent(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("agent") / "goal.pt"
    config = {"n_envs": 2, "n_steps": 64}
    hierac.train("goal", "hierac_envs/Goal-v0", total_steps=256, seed=0, config=config, verbose=0).save(path)
    return path


def _by_start(agent: Path, *extra: str) -> tuple[str, list[tuple[int, str]]]:
    argv = [sys.executable, str(SCRIPT), str(agent), "hierac_envs/Goal-v0", "--episodes", "6", "--by-start", "1",
            "--bins", "2", *extra]  # fmt: skip
    result = subprocess.run(argv, capture_output=True, text=True, timeout=300, check=False)
    assert result.returncode == 0, result.stderr
    bins = re.findall(r"\]: (\d+) episodes, success ([\d.]+), first option (\w+)", result.stdout)
    failed = re.search(r"(\d+) of 6 greedy episodes failed", result.stdout)
    assert failed is not None, result.stdout
    # the bins' successes add up to the episodes that did not fail
    assert sum(round(int(n) * float(rate)) for n, rate, _ in bins) == 6 - int(failed.group(1))
    return result.stdout, [(int(n), option) for n, _, option in bins]


def test_success_by_start_covers_every_episode(goal_agent: Path) -> None:
    out, bins = _by_start(goal_agent)
    assert "root options over every greedy step" in out
    assert sum(n for n, _ in bins) == 6


def test_a_forced_first_shot_ends_every_episode_before_the_policy_acts(goal_agent: Path) -> None:
    # a shot lasts until the episode ends, so the greedy policy never takes a step
    out, bins = _by_start(goal_agent, "--first-action", "[1, [5.0]]")
    assert sum(n for n, _ in bins) == 6
    assert {option for _, option in bins} == {"shoot_goal_left"}
    assert "root options over every greedy step" not in out


def test_env_kwargs_make_the_env_the_episodes_run_in(tmp_path: Path) -> None:
    path = tmp_path / "moving.pt"
    config = {"n_envs": 2, "n_steps": 64}
    hierac.train("moving", "hierac_envs/Moving-v0", total_steps=256, seed=0, config=config, verbose=0).save(path)
    argv = [sys.executable, str(SCRIPT), str(path), "hierac_envs/Moving-v0", "--episodes", "4", "--env-kwargs",
            '{"max_steps": 3, "max_episode_steps": 3}']  # fmt: skip
    result = subprocess.run(argv, capture_output=True, text=True, timeout=300, check=False)
    assert result.returncode == 0, result.stderr
    lengths = [int(n) for n in re.findall(r"episode \d+: (\d+) steps", result.stdout)]
    assert len(lengths) == 4 and max(lengths) <= 3, result.stdout  # Moving's 200 steps would be longer
