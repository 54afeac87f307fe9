"""The results-table runner: cells, resume, table.md and plots, on a tiny budget."""

import json

from hierac import table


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
