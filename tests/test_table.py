"""The results-table runner: cells, resume, table.md and plots, on a tiny budget."""

import json
import os
import signal

from processes import alive, has_loaded, needs_proc, spawned_workers, start_driver, wait_for

from hierac import suite, table
from hierac.tree import load_tree


def test_quick_pipeline_writes_cells_table_and_plots_and_resumes(tmp_path, capsys):
    argv = ["--quick", "--tasks", "moving", "--algos", "hppo", "dqn", "--steps", "512", "--episodes", "2",
            "--out", str(tmp_path)]  # fmt: skip
    assert table.main(argv) == 0
    cells = sorted(p.name for p in (tmp_path / "cells" / "moving").iterdir())
    assert cells == ["dqn_seed0.json", "hppo_seed0.json"]
    cell = json.loads((tmp_path / "cells" / "moving" / "hppo_seed0.json").read_text())
    assert cell["eval"]["episodes"] == 2 and cell["eval_stochastic"]["episodes"] == 2
    assert cell["curve"][-1]["steps"] >= 512
    assert cell["config"]["learning_rate"] > 0  # every field is recorded, whatever the defaults become
    baseline = json.loads((tmp_path / "cells" / "moving" / "dqn_seed0.json").read_text())
    assert baseline["config"]["n_envs"] == table.BASELINE_TABLE["n_envs"] and "train_freq" in baseline["config"]
    text = (tmp_path / "table.md").read_text()
    assert "| moving | H-PPO |" in text and "| moving | DQN |" in text and "90.45" in text
    assert (tmp_path / "moving.png").stat().st_size > 0
    capsys.readouterr()
    assert table.main(argv) == 0  # a rerun finds every cell done
    assert "2 cells, 2 already done, 0 to run" in capsys.readouterr().out


@needs_proc
def test_a_killed_table_run_leaves_no_worker_running(tmp_path):
    argv = ["-m", "hierac.table", "--tasks", "moving", "--algos", "hppo", "dqn", "--steps", "100000000",
            "--jobs", "2", "--out", str(tmp_path / "out")]  # fmt: skip
    driver = start_driver(argv, tmp_path)
    try:
        wait_for(lambda: len(spawned_workers(driver.pid)) == 2, 300, "the table's two workers")
        workers = spawned_workers(driver.pid)
        wait_for(lambda: all(has_loaded(pid, "libtorch") for pid in workers), 300, "the workers to load torch")
        os.kill(driver.pid, signal.SIGTERM)  # kill's default signal, to the driver alone
        driver.wait(30)
        wait_for(lambda: not any(alive(pid) for pid in workers), 10, f"workers {workers} to end")
    finally:
        driver.kill()
        driver.communicate()


def test_the_table_trains_the_defaults_on_the_shipped_trees_as_the_suite_does():
    for name, task in table.TASKS.items():
        assert task.hppo == {} and task.load_tree() == load_tree(name)
        assert suite.SUITE[name].load_tree() == task.load_tree() and suite.SUITE[name].steps == task.steps
