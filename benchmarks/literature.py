"""H-PPO and the baselines on the field's standard benchmarks, beside the published figures; resumable.

    python benchmarks/literature.py --tasks hard_move hard_move_factored --algos hppo --seeds 1 --steps 100000
    python benchmarks/literature.py                 # every task and algorithm at the published budgets

Each cell (task, algorithm, seed) is the results table's (``hierac.table.table_cell``: train, then evaluate
greedily over ``--episodes`` episodes), run by ``hierac.cells.run_cells`` (``--jobs``, ``--ray``) and written
to ``<out>/cells/<task>/<algo>_seed<k>.json`` the moment it finishes; a rerun skips finished cells. Then
``<out>.md`` (``results/benchmarks.md``) is written from every finished cell, with the published figures
beside them, and ``<out>/<task>.png``: each task's training curves, one per algorithm. H-PPO runs with the
shipped defaults (``HPPOConfig()``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

from hierac.cells import CellsFailed, add_arguments, command_line, load_results, options, run_cells
from hierac.config import config_changes
from hierac.table import Task, describe, table_cell, write_plots

# Published end-of-training figures (success rate; Platform: episode return, at most 1), by source:
# MP-DQN (Bester et al. 2019, parameters started at hand-set values with --initialise-params, 20,000 episodes);
# HyAR Table 2 (Li et al., ICLR 2022, 5 runs): its HPPO, PDQN and HyAR-TD3 columns; CHDP (AAAI 2026). In HyAR's
# code (TJU-DRL-LAB/self-supervised-rl, commit ece9562) its PDQN starts at hand-set parameters too on Platform,
# Goal and Hard Goal (Raw_RL/main_*_pdqn.py, --initialise-params True), and HyAR-TD3 first trains its action
# representation on 20,000 episodes (Goal, Hard Goal; 5,000 on the others) of an untrained agent, outside the
# steps it reports (HyAR_RL/main_embedding_*.py). Every Goal and Hard Goal agent of both codes sees gym-goal's
# state with three features added (GoalObservationWrapper: the keeper-to-ball direction and the keeper's
# projection onto the goal line); hierac's cells see the env's state alone except in the *_features tasks.
PUBLISHED: dict[str, dict[str, str]] = {
    "platform": {"MP-DQN": "0.987", "HyAR: HPPO": "0.80", "HyAR: PDQN": "0.93", "HyAR-TD3": "0.98 ± 0.01",
                 "CHDP": "99.7%"},
    "goal": {"MP-DQN": "0.789", "HyAR: HPPO": "0.00", "HyAR: PDQN": "0.70", "HyAR-TD3": "0.78 ± 0.03",
             "CHDP": "80.9%"},
    "hard_goal": {"HyAR: HPPO": "0.00", "HyAR: PDQN": "0.00", "HyAR-TD3": "0.60 ± 0.07", "CHDP": "79.5%"},
    **{
        f"hard_move{kind}{suffix}": {"HyAR: HPPO": "≤ 0.09", "HyAR: PDQN": pdqn, "HyAR-TD3": td3, "CHDP": chdp}
        for suffix, pdqn, td3, chdp in (
            ("", "0.69", "0.93", "94.2%"), ("_6", "0.41", "0.92", "93.9%"),
            ("_8", "0.04", "0.89", "90.6%"), ("_10", "0.06", "0.75", "79.8%"),
        )
        for kind in ("", "_factored")
    },
}  # fmt: skip
# the published Goal agents saw the added features: their figures stand beside both rows
PUBLISHED |= {f"{name}_features": PUBLISHED[name] for name in ("goal", "hard_goal")}
# the published budgets: HyAR trains Platform and Goal for 2-3 x 10^5 env steps, Hard Move for 10^6
TASKS: dict[str, Task] = {
    "platform": Task("hierac_envs/Platform-v0", "platform", 300_000),
    "goal": Task("hierac_envs/Goal-v0", "goal", 300_000),
    "hard_goal": Task("hierac_envs/HardGoal-v0", "hard_goal", 300_000),
    # the same with the published agents' three added features (hierac_envs.goal.added_features)
    "goal_features": Task("hierac_envs/GoalFeatures-v0", "goal", 300_000),
    "hard_goal_features": Task("hierac_envs/HardGoalFeatures-v0", "hard_goal", 300_000),
    **{
        f"hard_move{kind}{'' if n == 4 else f'_{n}'}": Task(
            f"hierac_envs/HardMove{env_kind}{'' if n == 4 else n}-v0",
            f"hard_move{kind}{'' if n == 4 else f'_{n}'}",
            1_000_000,
        )
        for n in (4, 6, 8, 10)
        for kind, env_kind in (("", ""), ("_factored", "Factored"))
    },
}
ALGOS = ("hppo", "pdqn", "mpdqn")


def write_report(cells: list[dict[str, Any]], out: Path, command: str) -> Path:
    """``<out>.md``: per task and algorithm, greedy success (and return) over seeds, the published beside."""
    lines = [
        "# The field's standard benchmarks", "",
        f"Last command: `{command}`. Every finished cell in cells/ is shown: greedy evaluation of each seed's "
        "final policy, success rate in % (mean and SD over seeds) and mean episode return. Published figures "
        "(fractions unless marked %) are end-of-training success rates, Platform's its return. Their priors, "
        "from the published code: MP-DQN starts its parameter network at hand-set values, as HyAR's PDQN does on "
        "Platform, Goal and Hard Goal; HyAR-TD3 first trains its action representation on 20,000 episodes (Goal, "
        "Hard Goal; 5,000 on the others) that its steps do not count; every published Goal and Hard Goal agent "
        "sees three features added to the state (the keeper-to-ball direction, the keeper's projection onto the "
        "goal line), which hierac's cells see only in the rows goal_features and hard_goal_features "
        "(`hierac_envs/GoalFeatures-v0`, `HardGoalFeatures-v0`). CHDP's code was not checked. Config: what "
        "the H-PPO cells "
        "trained with, against today's `HPPOConfig()` (\"not recorded\": a cell written before cells recorded "
        "their config, with the defaults of its commit).", "",
        "| Task | Algorithm | Seeds | Env steps | Success | SD | Return | Published | Config |",
        "|---|---|---|---|---|---|---|---|---|",
    ]  # fmt: skip
    for name in TASKS:
        published = "; ".join(f"{source} {value}" for source, value in PUBLISHED[name].items())
        if "factored" in name:  # nobody has published the factored action: the flat one's figures
            published = f"(flat action) {published}"
        for algo in ALGOS:
            group = [c for c in cells if c["task"] == name and c["algo"] == algo]
            if not group:
                continue
            success = [100 * (c["eval"]["success_rate"] or 0.0) for c in group]
            returns = [c["eval"]["mean_return"] for c in group]
            lines.append(
                f"| {name} | {algo} | {len(group)} | {group[0]['steps']:,} | {np.mean(success):.1f} "
                f"| {np.std(success):.1f} | {np.mean(returns):.3f} | {published} | {_configs(group)} |"
            )
    path = out.with_suffix(".md")
    path.write_text("\n".join(lines) + "\n")
    return path


def _configs(group: list[dict[str, Any]]) -> str:
    """The H-PPO configs a group of cells trained with (``–`` for the baselines, run with the table's settings)."""
    if group[0]["algo"] != "hppo":
        return "–"
    return "; ".join(sorted({config_changes(c["config"]) if c["config"] else "not recorded" for c in group}))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", nargs="+", choices=list(TASKS), default=list(TASKS), help="tasks to run")
    parser.add_argument("--algos", nargs="+", choices=ALGOS, default=list(ALGOS), help="algorithms to run")
    parser.add_argument("--seeds", type=int, default=5, help="seeds per cell, 0..N-1 (default 5)")
    parser.add_argument("--steps", type=int, help="env steps per cell (default: each task's published budget)")
    parser.add_argument("--episodes", type=int, default=500, help="greedy evaluation episodes (default 500)")
    parser.add_argument("--out", type=Path, default=Path("results/benchmarks"), help="output folder")
    add_arguments(parser)
    args = parser.parse_args()
    cells = [
        table_cell(name, TASKS[name], algo, seed, args.steps or TASKS[name].steps, args.episodes)
        for name in args.tasks
        for algo in args.algos
        for seed in range(args.seeds)
    ]
    failed = None
    try:
        run_cells(cells, args.out, describe=describe, **options(args))
    except CellsFailed as error:  # the report still shows every cell that finished
        failed = error
    results = load_results(args.out)
    report = write_report(results, args.out, command_line(f"python {sys.argv[0]}"))
    print(f"wrote {report} and {len(write_plots(results, args.out))} plots in {args.out}")
    if failed is not None:
        raise SystemExit(str(failed))


if __name__ == "__main__":
    main()
