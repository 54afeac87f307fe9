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


def test_gaussian_angles_keeps_every_periodic_parameter_a_gaussian_at_any_depth():
    tree = table.gaussian_angles("football_3level")
    shipped = load_tree("football_3level")
    assert [n.path for n in load_tree(tree).nodes] == [n.path for n in shipped.nodes]
    angles = [(n.path, n.node.periodic, n.node.not_periodic) for n in load_tree(tree).nodes if n.kind == "continuous"]
    assert angles == [(path, (), ("direction",)) for path in
                      ("root.options.move.options.dash", "root.options.move.options.turn",
                       "root.options.ball.options.kick")]  # fmt: skip
    assert all(n.node.periodic == ("direction",) for n in shipped.nodes if n.kind == "continuous")
    product = {"name": "car", "root": {"kind": "product", "children": {
        "steer": {"kind": "continuous", "params": {"angle": [-180.0, 180.0]}, "periodic": ["angle"]},
        "gear": {"kind": "discrete", "options": {"low": None, "high": None}}}}}  # fmt: skip
    assert load_tree(table.gaussian_angles(product)).nodes[1].node.not_periodic == ("angle",)


def test_the_table_trains_the_tuned_trees_and_the_suite_the_shipped_ones():
    hff = table.TASKS["half_field_football"].load_tree()
    assert all(n.node.not_periodic == ("direction",) for n in hff.nodes if n.kind == "continuous")
    assert suite.SUITE["half_field_football"].load_tree() == load_tree("half_field_football")
