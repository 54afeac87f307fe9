"""Judge an H-PPO configuration: train it on every bundled task and on small synthetic ones, over seeds.

    python -m hierac.suite --quick                          # the whole pipeline in a minute (a smoke test)
    python -m hierac.suite --seeds 3 --jobs 2               # HPPOConfig() on every task at its budget
    python -m hierac.suite --tasks aim throw --set '{"init_log_std": -0.7}' --label std0.5

Each cell (configuration label, task, seed) trains the task's tree as shipped with the configuration
(``HPPOConfig()`` unless ``--config`` or ``--set`` says otherwise) and only the task's ``total_steps``, then
evaluates the final policy greedily and sampled over ``--episodes`` episodes. Cells are stored as
``<out>/cells/<label>/<task>/seed<k>.json`` by :mod:`hierac.cells` the moment they finish, so a rerun resumes.
Then ``<out>/defaults.md`` (per task and label: greedy and sampled success, steps and time until the
training success first reached the task's target, the configuration) and ``<out>/defaults.png`` (training
success against env steps, one panel per task, one curve per label) are written from every finished cell.

The bundled tasks' targets are the paper's H-PPO success rates (95% for Football3Level and Sliding, which the
paper does not have); the synthetic tasks of :mod:`hierac.synthetic` have a target of 95%.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

import hierac.synthetic as synthetic
from hierac.cells import Cell, CellsFailed, add_arguments, command_line, load_results, options, run_cells
from hierac.config import config_changes, load_config
from hierac.table import TASKS as TABLE_TASKS
from hierac.table import Task, first_reach, run_cell

SYNTHETIC_TARGET = 95.0  # % success a default should reach on each synthetic task
SUITE: dict[str, Task] = {
    # the table's tasks: the bundled tree of that name, the table's budget
    **{name: Task(t.env, name, t.steps, paper={"hppo": t.paper["hppo"]}) for name, t in TABLE_TASKS.items()},
    "football_3level": Task("hierac_envs/Football3Level-v0", "football_3level", 1_000_000, paper={"hppo": 95.0}),
    # gym-hybrid's other task with Moving's tree and budget: of the paper's kind, and no setting was tuned on it
    "sliding": Task("hierac_envs/Sliding-v0", "sliding", 2_000_000, paper={"hppo": 95.0}),
    "aim": Task("hierac_synthetic/Aim-v0", synthetic.TREES["aim"], 60_000, paper={"hppo": SYNTHETIC_TARGET}),
    "deep_tree": Task("hierac_synthetic/DeepTree-v0", synthetic.TREES["deep_tree"], 100_000,
                      paper={"hppo": SYNTHETIC_TARGET}),
    "throw": Task("hierac_synthetic/Throw-v0", synthetic.TREES["throw"], 200_000, paper={"hppo": SYNTHETIC_TARGET}),
}  # fmt: skip
QUICK = {"steps": 2048, "seeds": 1, "episodes": 10}
EPILOG = "examples:\n  hierac suite --quick\n  hierac suite --seeds 3 --jobs 2 --config my_config.yaml"


def suite_cell(label: str, task_name: str, seed: int, steps: int, episodes: int, config: dict[str, Any]) -> Cell:
    """The cell of one (configuration label, task, seed), stored as ``cells/<label>/<task>/seed<seed>.json``."""
    task = SUITE[task_name]
    task = Task(task.env, task.tree, task.steps, hppo=config, paper=task.paper)
    kwargs = {"task_name": task_name, "task": task, "algo": "hppo", "seed": seed, "steps": steps, "episodes": episodes}
    return Cell((label, task_name, f"seed{seed}"), _labelled_cell, {"label": label, **kwargs})


def _labelled_cell(label: str, **kwargs: Any) -> dict[str, Any]:
    """:func:`hierac.table.run_cell`'s result with the configuration's label."""
    return {"label": label, **run_cell(**kwargs)}


def describe(cell: dict[str, Any]) -> str:
    """A finished cell in one line: greedy and sampled success, training time."""
    greedy, sampled = cell["eval"]["success_rate"], cell["eval_stochastic"]["success_rate"]
    return f"greedy {100 * greedy:.1f}%, sampled {100 * sampled:.1f}%, {cell['train_time']:.0f} s"


def _row(task_name: str, label: str, group: list[dict[str, Any]]) -> str:
    """One line of the table: the mean and SD over the group's seeds."""
    target = SUITE[task_name].paper["hppo"]
    greedy = [100 * c["eval"]["success_rate"] for c in group]
    sampled = [100 * c["eval_stochastic"]["success_rate"] for c in group]
    reached = [r for r in (first_reach(c["curve"], target / 100) for c in group) if r]
    speed = f"– (0/{len(group)}) | –"
    if reached:
        steps, seconds = np.mean(reached, axis=0)
        speed = f"{steps:,.0f} ({len(reached)}/{len(group)}) | {seconds:.0f} s"
    budget = f"{group[0]['steps']:,}"
    return (f"| {task_name} | {label} | {np.mean(greedy):.2f} ± {np.std(greedy):.2f} | {np.mean(sampled):.2f} "
            f"| {target:.2f} | {len(group)} | {budget} | {np.mean([c['train_time'] for c in group]) / 60:.1f} min "
            f"| {speed} |")  # fmt: skip


def write_report(cells: list[dict[str, Any]], out: Path, command: str) -> Path:
    """``defaults.md``: one row per (task, label) with its seeds' success and speed, then each label's config."""
    labels = sorted({c["label"] for c in cells})
    lines = [
        "# H-PPO configurations on the suite", "",
        f"Written by `{command}` from every finished cell in {out}/cells/ (also those of earlier invocations). "
        "Greedy and sampled success: the final policy over the evaluation episodes, mean ± SD over seeds in %. "
        "Steps and time to the target: until the training success over the last 100 episodes first reached "
        "it (mean over the seeds that did).", "",
        "| Task | Config | Greedy success | Sampled success | Target | Seeds | Env steps | Train time / seed "
        "| Env steps to the target (seeds) | Time to it |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]  # fmt: skip
    for task_name in SUITE:
        for label in labels:
            group = [c for c in cells if c["task"] == task_name and c["label"] == label]
            if group:
                lines.append(_row(task_name, label, group))
    lines += ["", f"Evaluation episodes per cell: {cells[0]['eval']['episodes'] if cells else '–'}.", ""]
    for label in labels:
        configs = {config_changes(c["config"]) for c in cells if c["label"] == label}
        lines += [f"- `{label}`: {config}" for config in sorted(configs)]
        if len(configs) > 1:
            lines.append(f"  (the cells of `{label}` ran with {len(configs)} configurations; rerun in a new --out)")
    path = out / "defaults.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def write_plot(cells: list[dict[str, Any]], out: Path) -> Path:
    """``defaults.png``: training success against env steps, one panel per task, one curve per label."""
    from hierac.plot import plot_panels

    panels = {
        task: {label: [c["curve"] for c in cells if c["task"] == task and c["label"] == label]
               for label in sorted({c["label"] for c in cells})}
        for task in SUITE if any(c["task"] == task for c in cells)
    }  # fmt: skip
    return plot_panels(panels, out / "defaults.png", {task: SUITE[task].paper["hppo"] / 100 for task in panels})


def _config(args: argparse.Namespace) -> tuple[str, dict[str, Any]]:
    """The label and every field of the configuration (so a cell records what it ran, whatever the defaults
    become); unknown keys or bad values fail here."""
    base = load_config(args.config).model_dump(exclude_defaults=True) if args.config else {}
    fields = load_config({**base, **args.set}).model_dump(mode="json")
    label = args.label or (Path(args.config).stem if args.config else "") + ("+set" if args.set else "")
    return label or "defaults", fields


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="hierac suite", description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EPILOG)  # fmt: skip
    parser.add_argument("--quick", action="store_true", help=f"smoke test: {QUICK} unless given explicitly")
    parser.add_argument("--tasks", nargs="+", choices=list(SUITE), default=list(SUITE), help="tasks to run")
    parser.add_argument("--seeds", type=int, help="seeds per task, 0..N-1 (default 3; quick: 1)")
    parser.add_argument("--steps", type=int, help="env steps per cell (default: each task's budget)")
    parser.add_argument("--episodes", type=int, help="evaluation episodes per cell (default 500)")
    parser.add_argument("--config", help="an HPPOConfig YAML file (default: HPPOConfig())")
    parser.add_argument("--set", type=json.loads, default={}, help="HPPOConfig fields on top, as JSON")
    parser.add_argument("--label", help="the configuration's name in the cells and the report (default: derived)")
    parser.add_argument("--out", type=Path, default=Path("results/suite"), help="output folder (default results/suite)")
    add_arguments(parser)
    args = parser.parse_args(argv)
    defaults = QUICK if args.quick else {"seeds": 3, "episodes": 500}
    seeds, episodes = args.seeds or defaults["seeds"], args.episodes or defaults["episodes"]
    if args.quick and args.out == Path("results/suite"):
        args.out = Path("results/quick_suite")
    try:
        label, config = _config(args)
    except (ValueError, FileNotFoundError) as exc:
        parser.error(str(exc))
    todo = [suite_cell(label, t, s, args.steps or (QUICK["steps"] if args.quick else SUITE[t].steps), episodes, config)
            for t in args.tasks for s in range(seeds)]  # fmt: skip
    start, failed = time.perf_counter(), None
    try:
        run_cells(todo, args.out, describe=describe, **options(args))
    except CellsFailed as exc:  # the report still shows every cell that finished
        failed = exc
    except KeyboardInterrupt:
        return 130
    results = [c for c in load_results(args.out) if "label" in c]
    command = command_line("python -m hierac.suite", argv)
    report, plot = write_report(results, args.out, command), write_plot(results, args.out)
    print(f"wrote {report} and {plot} ({(time.perf_counter() - start) / 60:.1f} min)")
    if failed is not None:
        print(f"error: {failed}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
