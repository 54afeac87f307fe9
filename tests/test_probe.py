"""The probe of one cell (benchmarks/probe.py): a suite task by name, its curve, entropies and per-node KL."""

import re
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "probe.py"


def test_a_probe_of_a_synthetic_task_prints_success_entropies_and_each_nodes_kl():
    argv = [sys.executable, str(SCRIPT), "deep_tree", "--steps", "2048", "--episodes", "4", "--set", '{"n_steps": 64}']
    result = subprocess.run(argv, capture_output=True, text=True, timeout=300, check=False)
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert re.search(r"deep_tree seed 0 \{'n_steps': 64\}: \d+ s, greedy [01]\.\d{3}, stochastic", out)
    # every head node of the tree gets its KL line, over the 2048 / (8 * 64) = 4 updates
    kl_lines = re.findall(
        r"approx_kl/(\w+): median ([\d.]+), 90th percentile ([\d.]+), max ([\d.]+) .* over 4 updates", out
    )
    assert len(kl_lines) == out.count("entropy/") > 1
    assert all(float(median) <= float(top) for _, median, _, top in kl_lines)


def test_env_kwargs_reach_the_tasks_env():
    argv = [sys.executable, str(SCRIPT), "moving", "--steps", "1024", "--env-kwargs", '{"max_steps": 0}']
    result = subprocess.run(argv, capture_output=True, text=True, timeout=300, check=False)
    assert result.returncode != 0
    assert "max_steps must be positive, got 0" in result.stderr  # MovingEnv's own check of the kwarg
