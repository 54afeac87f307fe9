"""The cell runner on a local Ray instance of 2 CPUs: the same results as the local pool, retries, failures."""

import os

import pytest

from hierac.cells import Cell, CellsFailed, run_cells
from hierac.table import TASKS, table_cell

ray = pytest.importorskip("ray")
pytestmark = pytest.mark.ray


@pytest.fixture(scope="module")
def local_ray():
    ray.init(address="local", num_cpus=2, include_dashboard=False)
    yield
    ray.shutdown()


def without_times(cell: dict) -> dict:
    """A table cell without its wall-clock figures, which differ from run to run."""
    curve = [{k: v for k, v in point.items() if k != "time"} for point in cell["curve"]]
    return {**{k: v for k, v in cell.items() if k != "train_time"}, "curve": curve}


def test_table_cells_on_ray_equal_those_of_the_local_pool(local_ray, tmp_path):
    cells = [table_cell("moving", TASKS["moving"], algo, 0, 512, 2) for algo in ("hppo", "dqn")]
    pool = run_cells(cells, tmp_path / "pool", jobs=2)
    on_ray = run_cells(cells, tmp_path / "ray", ray=True)
    assert [without_times(c) for c in on_ray] == [without_times(c) for c in pool]
    assert (tmp_path / "ray" / "cells" / "moving" / "dqn_seed0.json").exists()


def test_failed_cells_on_ray_are_retried_then_reported(local_ray, tmp_path):
    bad_algo = table_cell("moving", TASKS["moving"], "no_such_algo", 0, 512, 2)
    cells = [bad_algo, Cell(("crash",), os._exit, {"status": 3})]  # the second ends its Ray worker
    with pytest.raises(CellsFailed) as info:
        run_cells(cells, tmp_path, ray=True, retries=1)
    failures = info.value.failures
    assert sorted(failures) == ["crash", "moving/no_such_algo_seed0"]
    assert all(len(errors) == 2 for errors in failures.values())
    assert "unknown algo 'no_such_algo'" in failures["moving/no_such_algo_seed0"][-1]
    assert "WorkerCrashedError" in failures["crash"][-1]


def test_tune_runs_its_trials_as_ray_tasks(local_ray, tmp_path):
    pytest.importorskip("optuna")
    from hierac.tuning import tune

    space = {"learning_rate": {"low": 1.0e-4, "high": 1.0e-3, "log": True}}
    best = tune("moving", "hierac_envs/Moving-v0", trials=2, steps=1024, episodes=2, out=tmp_path, space=space,
                config={"n_envs": 4, "n_steps": 128}, jobs=2, ray=True)  # fmt: skip
    assert best is not None and (tmp_path / "best.yaml").exists()
    assert "| 1 | complete |" in (tmp_path / "summary.md").read_text()
