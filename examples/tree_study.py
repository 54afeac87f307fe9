"""What general trees need beyond the paper, measured: two levels against three, action masks, conditioning.

    python examples/tree_study.py                   # every comparison, 3 seeds, 2 processes (about an hour here)
    python examples/tree_study.py --only masks --seeds 2 --jobs 1
    python examples/tree_study.py --steps 4096 --seeds 1 --episodes 10 --out /tmp/study   # a smoke test

Comparisons (H-PPO throughout, each variant over the same seeds and budget):

- ``levels``: HalfFieldFootball-v0 with its two-level tree against Football3Level-v0 with its three-level
  tree (action_trees/football_3level.yaml), both 1M env steps;
- ``masks``: Football3Level-v0 with its per-node mask (info["action_masks"]) against the same run with
  ``use_action_masks=False`` (the env then turns a ball action chosen without the ball into a no-op);
- ``conditioning_football`` and ``conditioning_moving``: the paper's parallel heads against
  ``conditioning: parent`` (each child head also sees the one-hot of its parent's choice), on Football3Level-v0
  (1M steps) and on Moving-v0 (up to 1.5M steps, stopping at the paper's 90.45% training success).

Each cell trains with ``hierac.train`` and evaluates the final policy greedily over 500 episodes; cells are
JSON files under ``results/study/cells/`` (a rerun skips finished ones). ``results/tree_study.md`` gets one
table per comparison (greedy success, mean episode reward, env steps and wall time until the training
success over the last 100 episodes first reached the comparison's threshold) and ``results/study_<name>.png``
the learning curves (training success rate and episode reward against env steps, mean and range over seeds).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from hierac.cells import add_arguments, load_results, options, run_cells
from hierac.plot import plot_groups
from hierac.table import Task, first_reach, table_cell
from hierac.tree import load_tree

ROOT = Path(__file__).resolve().parent.parent
# The study's cells ran with settings tuned before HPPOConfig() learnt these tasks, and keep them so that they
# reproduce (how they were chosen: results/tuning.md): the Gaussian std of those days (state-independent, from
# log-std 0, no cap), no entropy pull, (64, 64) networks, lr 1e-3 and a small entropy bonus to the end.
TUNED_WITH = {"state_std": False, "init_log_std": 0.0, "target_entropy": None, "max_std": None,
              "hidden_sizes": (64, 64), "ent_stop_frac": 1.0}  # fmt: skip
FOOTBALL = {"learning_rate": 1e-3, "ent_coef": 0.001, **TUNED_WITH}
MOVING = {"learning_rate": 1e-3, "ent_coef": {"accelerate": 0.02, "turn": 0.02}, **TUNED_WITH}


def gaussian_angles(tree: str | dict[str, Any]) -> dict[str, Any]:
    """``tree`` (as :func:`load_tree` takes it) with every periodic parameter a Gaussian (``not_periodic``): the
    football settings were found on trees whose directions were Gaussians, and the study's cells keep those."""
    data = load_tree(tree).to_dict()
    nodes = [data["root"]]
    while nodes:
        node = nodes.pop()
        if node is None:
            continue
        if "periodic" in node:
            node["not_periodic"] = node.pop("periodic")
        nodes.extend((node.get("options") or node.get("children") or {}).values())
    return data


FOOTBALL_TREE = gaussian_angles("football_3level")
RUNS = {
    "football_3level": Task("hierac_envs/Football3Level-v0", FOOTBALL_TREE, 1_000_000, FOOTBALL),
    "half_field_football": Task("hierac_envs/HalfFieldFootball-v0", gaussian_angles("half_field_football"), 1_000_000,
                                FOOTBALL),
    "football_3level_no_masks": Task("hierac_envs/Football3Level-v0", FOOTBALL_TREE, 1_000_000,
                                     {**FOOTBALL, "use_action_masks": False}),
    "football_3level_conditioned": Task("hierac_envs/Football3Level-v0", FOOTBALL_TREE, 1_000_000, FOOTBALL,
                                        conditioning="parent"),
    "moving": Task("hierac_envs/Moving-v0", "moving.yaml", 1_500_000, MOVING, stop_at_success=0.9045),
    "moving_conditioned": Task("hierac_envs/Moving-v0", "moving.yaml", 1_500_000, MOVING, conditioning="parent",
                               stop_at_success=0.9045),
}  # fmt: skip

# comparison -> (threshold of training success for the learning-speed columns, {label: run})
COMPARISONS = {
    "levels": (0.9, {"HalfFieldFootball-v0, two levels": "half_field_football",
                     "Football3Level-v0, three levels": "football_3level"}),
    "masks": (0.9, {"Football3Level-v0, with masks": "football_3level",
                    "Football3Level-v0, use_action_masks=False": "football_3level_no_masks"}),
    "conditioning_football": (0.9, {"Football3Level-v0, parallel heads": "football_3level",
                                    "Football3Level-v0, conditioning: parent": "football_3level_conditioned"}),
    "conditioning_moving": (0.9, {"Moving-v0, parallel heads": "moving",
                                  "Moving-v0, conditioning: parent": "moving_conditioned"}),
}  # fmt: skip


def _row(label: str, cells: list[dict], threshold: float) -> str:
    success = [100 * c["eval"]["success_rate"] for c in cells]
    reached = [r for r in (first_reach(c["curve"], threshold) for c in cells) if r is not None]
    steps = f"{np.mean([r[0] for r in reached]):,.0f}" if reached else "not reached"
    seconds = f"{np.mean([r[1] for r in reached]):.0f} s" if reached else "–"
    per_seed = " / ".join(f"{s:.1f}" for s in success)
    return (
        f"| {label} | {np.mean(success):.2f} ± {np.std(success):.2f} ({per_seed}) "
        f"| {np.mean([c['eval']['mean_return'] for c in cells]):.3f} | {steps} ({len(reached)}/{len(cells)}) "
        f"| {seconds} | {np.mean([c['curve'][-1]['steps'] for c in cells]):,.0f} "
        f"| {np.mean([c['train_time'] for c in cells]) / 60:.1f} min |"
    )


def _describe(cell: dict) -> str:
    steps, seconds = cell["curve"][-1]["steps"], cell["train_time"]
    return f"greedy {cell['eval']['success_rate']:.1%} after {steps:,} steps, {seconds:.0f} s"


def write_report(out: Path, names: list[str], command: str, wall: float) -> Path:
    cells = load_results(out / "study")
    training = sum(c["train_time"] for c in cells) / 60
    lines = [
        "# Beyond the paper: levels, masks, conditioning", "",
        f"Produced by `{command}` on a 2-core machine ({wall / 60:.1f} min of wall time in the last invocation; "
        f"cells of earlier invocations are reused; {training:.0f} min of training over all cells). Greedy "
        f"success over {cells[0]['eval']['episodes']} episodes "
        "per seed, in %, mean ± SD "
        "over seeds (each seed in brackets); learning speed: the env steps and wall time until the training "
        "success rate over the last 100 episodes first reached the threshold (mean over the seeds that did).", "",
    ]  # fmt: skip
    for name in names:
        threshold, variants = COMPARISONS[name]
        lines += [f"## {name}", "", f"![{name}](study_{name}.png)", "",
                  f"| Variant | Greedy success % | Mean episode reward | Env steps to {threshold:.0%} training "
                  f"success (seeds) | Time to {threshold:.0%} | Env steps trained | Train time / seed |",
                  "|---|---|---|---|---|---|---|"]  # fmt: skip
        groups = {}
        for label, run in variants.items():
            group = [c for c in cells if c["task"] == run]
            if group:
                lines.append(_row(label, group, threshold))
                groups[label] = [c["curve"] for c in group]
        lines.append("")
        if groups:
            plot_groups(groups, out / f"study_{name}.png", title=name)
    path = out / "tree_study.md"
    path.write_text("\n".join(lines))
    return path


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", nargs="+", choices=list(COMPARISONS), default=list(COMPARISONS))
    parser.add_argument("--seeds", type=int, default=3, help="seeds 0..N-1 per variant (default 3)")
    add_arguments(parser, jobs=2)
    parser.add_argument("--episodes", type=int, default=500, help="greedy evaluation episodes (default 500)")
    parser.add_argument("--steps", type=int, help="env steps per cell (default: each run's budget; for smoke tests)")
    parser.add_argument("--out", type=Path, default=ROOT / "results", help="output folder (default results/)")
    args = parser.parse_args()
    runs = sorted({run for name in args.only for run in COMPARISONS[name][1].values()})
    todo = [table_cell(run, RUNS[run], "hppo", seed, args.steps or RUNS[run].steps, args.episodes)
            for seed in range(args.seeds) for run in runs]  # fmt: skip
    start = time.perf_counter()
    run_cells(todo, args.out / "study", describe=_describe, **options(args))
    command = "python examples/tree_study.py " + " ".join(sys.argv[1:])
    print(f"wrote {write_report(args.out, args.only, command.strip(), time.perf_counter() - start)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
