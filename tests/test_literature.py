"""The benchmarks' runner (benchmarks/literature.py): cells, report with the published figures, plots, resume."""

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "literature.py"


def _run(out: Path) -> str:
    argv = [sys.executable, str(SCRIPT), "--tasks", "hard_move", "--algos", "hppo", "pdqn", "--seeds", "1",
            "--steps", "1024", "--episodes", "2", "--out", str(out)]  # fmt: skip
    result = subprocess.run(argv, capture_output=True, text=True, timeout=300, check=False)
    assert result.returncode == 0, result.stderr
    return result.stdout


def test_tiny_sweep_writes_cells_report_and_plot_and_resumes(tmp_path):
    out = tmp_path / "benchmarks"
    assert "2 cells, 0 already done, 2 to run" in _run(out)
    assert sorted(p.name for p in (out / "cells" / "hard_move").iterdir()) == ["hppo_seed0.json", "pdqn_seed0.json"]
    report = (tmp_path / "benchmarks.md").read_text()
    assert "| hard_move | hppo | 1 | 1,024 |" in report and "| hard_move | pdqn | 1 | 1,024 |" in report
    assert "HyAR-TD3 0.93" in report and "CHDP 94.2%" in report  # the published figures beside the cells
    rows = {line.split(" | ")[1]: line for line in report.splitlines() if line.startswith("| hard_move |")}
    assert rows["hppo"].endswith("| HPPOConfig() |") and rows["pdqn"].endswith("| – |")  # what each trained with
    assert (out / "hard_move.png").stat().st_size > 0
    assert "2 cells, 2 already done, 0 to run" in _run(out)
