"""The defaults suite: cells per (config label, task, seed), resume, defaults.md and defaults.png."""

import json
import shlex

import pytest

from hierac import suite


def test_quick_suite_writes_cells_report_and_plot_and_resumes(tmp_path, capsys):
    argv = ["--quick", "--tasks", "aim", "deep_tree", "--steps", "512", "--episodes", "4", "--out", str(tmp_path)]
    assert suite.main(argv) == 0
    assert sorted(p.name for p in (tmp_path / "cells" / "defaults").iterdir()) == ["aim", "deep_tree"]
    cell = json.loads((tmp_path / "cells" / "defaults" / "aim" / "seed0.json").read_text())
    assert cell["label"] == "defaults" and cell["eval"]["episodes"] == 4 and cell["curve"][-1]["steps"] >= 512
    assert cell["config"]["learning_rate"] > 0  # every field is recorded, whatever the defaults become
    set_argv = [*argv, "--set", '{"init_log_std": -1.5}', "--label", "std0.22"]
    assert suite.main(set_argv) == 0
    text = (tmp_path / "defaults.md").read_text()
    written_by = text.split("Written by `", 1)[1].split("`", 1)[0]
    assert shlex.split(written_by) == ["python", "-m", "hierac.suite", *set_argv]  # a shell reads it back
    assert "| aim | defaults |" in text and "| deep_tree | std0.22 |" in text
    assert "- `defaults`: HPPOConfig()" in text and "- `std0.22`: HPPOConfig(init_log_std=-1.5)" in text
    assert (tmp_path / "defaults.png").stat().st_size > 0
    capsys.readouterr()
    assert suite.main(argv) == 0  # a rerun finds every cell done
    assert "2 cells, 2 already done, 0 to run" in capsys.readouterr().out


def test_a_bad_config_is_refused_before_any_cell(tmp_path):
    with pytest.raises(SystemExit):
        suite.main(["--quick", "--tasks", "aim", "--set", '{"learning_rat": 1}', "--out", str(tmp_path)])
    assert not (tmp_path / "cells").exists()


def test_the_suite_is_a_command_of_the_cli(capsys):
    from hierac import cli

    assert cli.main(["suite", "--help"]) == 0
    out = capsys.readouterr().out
    assert "examples:" in out and "hierac suite --quick" in out


def test_a_cell_saved_before_a_config_field_existed_counts_as_the_same_config(tmp_path):
    # a pull with no ceiling, as every cell written before entropy_ceiling existed trained
    argv = ["--quick", "--tasks", "aim", "--seeds", "2", "--steps", "512", "--episodes", "2", "--out", str(tmp_path),
            "--set", '{"entropy_ceiling": null}', "--label", "pull"]  # fmt: skip
    assert suite.main(argv) == 0
    old = tmp_path / "cells" / "pull" / "aim" / "seed1.json"
    cell = json.loads(old.read_text())
    del cell["config"]["entropy_ceiling"]  # as the cells written before the field was added
    old.write_text(json.dumps(cell))
    assert suite.main(argv) == 0
    text = (tmp_path / "defaults.md").read_text()
    assert text.count("- `pull`: HPPOConfig(entropy_ceiling=None)") == 1 and "ran with 2 configurations" not in text
