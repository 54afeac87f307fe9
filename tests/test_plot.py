"""Pictures: learning curves grouped over seeds, the tree drawing and the tree's text form."""

import csv
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import hierac
from hierac.plot import aggregate, draw_tree, format_tree, group_runs, plot_runs, run_label, tree_positions

TREES = Path(__file__).resolve().parents[1] / "action_trees"


def write_run(folder: Path, steps, success, returns) -> Path:
    """A run folder with a metrics.csv as the trainer writes it (NaN as an empty cell)."""
    folder.mkdir(parents=True)
    with (folder / "metrics.csv").open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["update", "steps", "time", "return_mean", "success_rate", "v_loss"])
        for i, (s, p, r) in enumerate(zip(steps, success, returns)):
            writer.writerow([i + 1, s, 0.1 * i, "" if np.isnan(r) else r, "" if np.isnan(p) else p, 0.5])
    return folder


@pytest.mark.parametrize(
    ("path", "label"),
    [("runs/moving_Moving_seed0", "moving_Moving"), ("runs/moving/seed3", "moving"), ("runs/cfg-seed12", "cfg"),
     ("runs/plain", "plain"), ("runs/a_seed1/metrics.csv", "a")],
)  # fmt: skip
def test_run_label_drops_the_seed(path, label):
    assert run_label(path) == label


def test_aggregate_counts_each_run_only_within_its_own_steps():
    short = (np.array([100.0, 200.0]), np.array([0.0, 1.0]))
    long = (np.array([100.0, 200.0, 300.0]), np.array([1.0, 1.0, 0.5]))
    curve = aggregate([short, long])
    assert curve["steps"].tolist() == [100, 200, 300]
    assert curve["mean"].tolist() == [0.5, 1.0, 0.5]
    assert curve["low"].tolist() == [0.0, 1.0, 0.5] and curve["high"].tolist() == [1.0, 1.0, 0.5]
    assert curve["n"].tolist() == [2, 2, 1]


def test_plot_runs_makes_one_curve_per_config_over_its_seeds(tmp_path):
    nan = float("nan")
    runs = [
        write_run(tmp_path / "runs" / "moving_seed0", [128, 256, 384], [nan, 0.2, 0.6], [nan, -1.0, 0.5]),
        write_run(tmp_path / "runs" / "moving_seed1", [128, 256, 384], [0.0, 0.4, 0.8], [-2.0, -0.5, 1.0]),
        write_run(tmp_path / "runs" / "football_seed0", [256, 512], [0.1, 0.3], [0.0, 2.0]),
    ]
    groups = group_runs(runs)
    assert {label: len(seeds) for label, seeds in groups.items()} == {"moving": 2, "football": 1}
    curve = aggregate([(np.array([r["steps"] for r in rows]), np.array([r["success_rate"] for r in rows]))
                       for rows in groups["moving"]])  # fmt: skip
    assert curve["high"].tolist() == [0.0, 0.4, 0.8]

    out = plot_runs(runs, tmp_path / "plots" / "curves.png")
    with Image.open(out) as image:
        assert image.format == "PNG" and image.width > 600
    relabelled = group_runs(runs, labels=["x", "y", "x"])
    assert {label: len(seeds) for label, seeds in relabelled.items()} == {"x": 2, "y": 1}


def test_plot_runs_errors_name_the_problem(tmp_path):
    with pytest.raises(FileNotFoundError, match="no metrics.csv in"):
        plot_runs([tmp_path / "missing"], tmp_path / "c.png")
    run = write_run(tmp_path / "a_seed0", [128], [0.5], [1.0])
    with pytest.raises(ValueError, match="2 labels for 1 runs"):
        plot_runs([run], tmp_path / "c.png", labels=["a", "b"])


def test_format_tree_shows_kinds_and_bounds_of_the_three_level_tree():
    text = format_tree(TREES / "football_3level.yaml")
    assert text.splitlines()[:3] == ["football_3level: 3 levels, 7 heads", "action: discrete", "├── move: discrete"]
    assert "│   ├── dash: continuous" in text
    assert "│   │   ├── power [0, 100]" in text
    assert "│   │   └── direction [-180, 180] periodic" in text  # a von Mises head; power is a Gaussian
    assert "    └── shoot: discrete leaf" in text
    assert text.endswith("        └── right")
    assert "└── brake: no parameters" in format_tree(TREES / "moving.yaml")


def test_tree_positions_are_top_down_with_parents_over_their_children():
    tree = hierac.load_tree(TREES / "football_3level.yaml")
    pos = tree_positions(tree)
    graph = tree.to_graph()
    assert set(pos) == set(graph)
    assert len(set(pos.values())) == len(pos)
    for parent, child in graph.edges:
        assert pos[child][1] == pos[parent][1] - 1
    children = [pos[c][0] for c in graph.successors("move")]
    assert min(children) <= pos["move"][0] <= max(children)


@pytest.mark.parametrize("name", ["moving", "football_3level"])
def test_draw_tree_writes_a_png(tmp_path, name):
    out = draw_tree(TREES / f"{name}.yaml", tmp_path / f"{name}.png")
    with Image.open(out) as image:
        assert image.format == "PNG" and image.width > 300 and image.height > 200
