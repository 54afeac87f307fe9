"""Reproduce the paper's results table: every algorithm on every task, over seeds, evaluated greedily.

    python -m hierac.table --quick              # the whole pipeline in a few minutes (a smoke test)
    python -m hierac.table                      # the full table (hours on 2 cores; resumable)
    python -m hierac.table --tasks moving --algos hppo pdqn --seeds 5 --steps 500000

Each cell (task, algorithm, seed) trains with ``hierac.train(..., algo=...)`` for the same env-step budget,
evaluates the final policy greedily over ``--episodes`` episodes and is written to
``<out>/cells/<task>/<algo>_seed<k>.json`` the moment it finishes; a rerun skips finished cells, so an
interrupted run resumes where it stopped. Cells run in ``--jobs`` local processes or, with ``--ray [ADDRESS]``,
as Ray tasks on a local instance or a cluster (:mod:`hierac.cells`). Then ``<out>/table.md`` (success rate,
its SD over seeds, mean episode reward, with the paper's figures beside them) and one ``<out>/<task>.png`` of
success rate and episode reward against env steps per algorithm are written from all finished cells.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hierac.api import train
from hierac.cells import Cell, CellsFailed, add_arguments, command_line, load_results, options, run_cells
from hierac.tree import ActionTree, load_tree

ALGOS = ("hppo", "pdqn", "mpdqn", "paddpg", "dqn")
LABELS = {"hppo": "H-PPO", "pdqn": "P-DQN", "mpdqn": "MP-DQN", "paddpg": "PA-DDPG", "dqn": "DQN"}


@dataclass(frozen=True)
class Task:
    """One task of the table: env, tree, budget, H-PPO settings and the paper's success rates (%)."""

    env: str
    tree: str | dict[str, Any]  # a bundled tree (hierac.bundled_trees()), or a tree as a dict
    steps: int  # env steps per cell in the full table
    hppo: dict[str, Any] = field(default_factory=dict)  # HPPOConfig fields
    paper: dict[str, float] = field(default_factory=dict)
    conditioning: str = "none"  # the tree's default head conditioning: "none" (the paper's) or "parent"
    stop_at_success: float | None = None  # stop a cell early at this training success rate (H-PPO only)

    def load_tree(self) -> ActionTree:
        tree = load_tree(self.tree)
        if self.conditioning == tree.conditioning:
            return tree
        return load_tree({**tree.to_dict(), "conditioning": self.conditioning})


# Every baseline cell: 32 envs and one gradient step (of the paper's 32 transitions) per vector step, so each
# transition is replayed about once on average.
BASELINE_TABLE = {"n_envs": 32, "train_freq": 32}


TASKS: dict[str, Task] = {  # H-PPO trains HPPOConfig() on the bundled trees
    "catching_point": Task("hierac_envs/CatchingPoint-v0", "catching_point", 1_000_000,
                           paper={"hppo": 96.32, "pdqn": 82.52, "dqn": 6.13}),
    "moving": Task("hierac_envs/Moving-v0", "moving", 2_000_000, paper={"hppo": 90.45, "pdqn": 1.56, "dqn": 0.00}),
    "chase_attack": Task("hierac_envs/ChaseAttack-v0", "chase_attack", 1_000_000,
                         paper={"hppo": 99.98, "pdqn": 99.85, "dqn": 99.91}),
    "half_field_football": Task("hierac_envs/HalfFieldFootball-v0", "half_field_football", 3_000_000,
                                paper={"hppo": 95.39, "pdqn": 76.31, "dqn": 0.00}),
}  # fmt: skip

EPILOG = "examples:\n  hierac table --quick\n  hierac table --tasks moving chase_attack --seeds 3 --jobs 2"
QUICK = {"steps": 4096, "seeds": 1, "episodes": 20}


def run_cell(task_name: str, task: Task, algo: str, seed: int, steps: int, episodes: int) -> dict[str, Any]:
    """Train and evaluate one cell (task, algorithm, seed): its config, training time, evaluations and curve."""
    hppo = algo == "hppo"
    config = task.hppo if hppo else BASELINE_TABLE
    start = time.perf_counter()
    agent = train(task.load_tree(), task.env, total_steps=steps, seed=seed, config=config, algo=algo, verbose=0,
                  stop_at_success=task.stop_at_success if hppo else None)  # fmt: skip
    train_time = time.perf_counter() - start
    stats = agent.evaluate(task.env, episodes=episodes, seed=10_000 + seed)
    # the policy as it trained (H-PPO: sampled; baselines: epsilon-greedy with epsilon_end), for comparison
    stochastic = agent.evaluate(task.env, episodes=episodes, seed=20_000 + seed, deterministic=False)
    keys = ("steps", "time", "episodes", "success_rate", "return_mean")
    curve = [{k: m.get(k, math.nan) for k in keys} for m in agent.history]
    # every field, so that a cell says what it trained with whatever the defaults become
    config_fields = agent.config.model_dump(mode="json")
    return {"task": task_name, "algo": algo, "seed": seed, "steps": steps, "config": config_fields,
            "train_time": train_time, "eval": stats, "eval_stochastic": stochastic, "curve": curve}  # fmt: skip


def table_cell(task_name: str, task: Task, algo: str, seed: int, steps: int, episodes: int) -> Cell:
    """The cell of :func:`run_cell`, stored as ``cells/<task>/<algo>_seed<seed>.json``."""
    kwargs = {"task_name": task_name, "task": task, "algo": algo, "seed": seed, "steps": steps, "episodes": episodes}
    return Cell((task_name, f"{algo}_seed{seed}"), run_cell, kwargs)


def describe(cell: dict[str, Any]) -> str:
    """A finished cell in one line: greedy success, reward, training time."""
    rate = cell["eval"]["success_rate"]
    return (f"success {_fmt(None if rate is None else 100 * rate)}%, reward {cell['eval']['mean_return']:.3f}, "
            f"{cell['train_time']:.0f} s")  # fmt: skip


def first_reach(curve: list[dict[str, float]], rate: float) -> tuple[float, float] | None:
    """``(env steps, seconds)`` at the first update where the training success rate over the last 100
    episodes reached ``rate`` (a fraction), or None if it never did."""
    for point in curve:
        if point.get("episodes", 100) >= 100 and point["success_rate"] >= rate:
            return point["steps"], point["time"]
    return None


def _fmt(value: float | None, spec: str = ".2f") -> str:
    return "–" if value is None or (isinstance(value, float) and math.isnan(value)) else format(value, spec)


def write_table(cells: list[dict[str, Any]], out: Path, command: str, wall: float) -> Path:
    """``table.md``: one row per (task, algorithm): mean success over seeds, its SD, mean episode reward."""
    training = sum(c["train_time"] for c in cells) / 60
    lines = [
        "# Results", "",
        f"Last command: `{command}` ({wall / 60:.1f} min of wall time). The table shows every finished cell "
        f"in cells/, also those of earlier invocations ({training:.0f} min of training over all cells). "
        f"Baselines train with {BASELINE_TABLE} (hierac.table.BASELINE_TABLE). Greedy evaluation of each "
        "seed's final policy (the mode of every head; DQN-style baselines: the argmax), success rate and SD "
        "in %; 'Stochastic' is the same policy acting as it trained (H-PPO sampling every head, the baselines "
        "epsilon-greedy). Learning speed: env steps and wall time until the training success over the last "
        "100 episodes first reached the paper's H-PPO "
        "rate (mean over the seeds that did).", "",
        "| Task | Algorithm | Success rate | SD | Mean episode reward | Paper success | Stochastic success "
        "| Seeds | Env steps | Train time / seed | Env steps to the paper's H-PPO rate (seeds) | Time to it |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]  # fmt: skip
    for task_name, task in TASKS.items():
        for algo in ALGOS:
            group = [c for c in cells if c["task"] == task_name and c["algo"] == algo]
            if not group:
                continue
            success = [100 * (c["eval"]["success_rate"] or 0.0) for c in group]
            reward = [c["eval"]["mean_return"] for c in group]
            stochastic = [100 * (c["eval_stochastic"]["success_rate"] or 0.0) for c in group if "eval_stochastic" in c]
            reached = [r for r in (first_reach(c["curve"], task.paper["hppo"] / 100) for c in group) if r]
            speed = f"– (0/{len(group)}) | –"
            if reached:
                steps, seconds = np.mean(reached, axis=0)
                speed = f"{steps:,.0f} ({len(reached)}/{len(group)}) | {seconds:.0f} s"
            lines.append(
                f"| {task_name} | {LABELS[algo]} | {np.mean(success):.2f} | {np.std(success):.2f} "
                f"| {np.mean(reward):.3f} | {_fmt(task.paper.get(algo))} "
                f"| {_fmt(np.mean(stochastic) if stochastic else None)} | {len(group)} "
                f"| {group[0]['steps']:,} | {np.mean([c['train_time'] for c in group]) / 60:.1f} min | {speed} |"
            )
    lines += ["", f"Episodes per evaluation: {cells[0]['eval']['episodes'] if cells else '–'}."]
    path = out / "table.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def write_plots(cells: list[dict[str, Any]], out: Path) -> list[Path]:
    """One PNG per task of ``cells`` (``<out>/<task>.png``): success rate and episode reward against env steps,
    one curve per algorithm (mean over its seeds). The benchmarks' report draws its cells with it too."""
    from hierac.plot import plot_groups

    paths = []
    for task_name in sorted({c["task"] for c in cells}):
        groups = {LABELS[a]: [c["curve"] for c in cells if c["task"] == task_name and c["algo"] == a] for a in ALGOS}
        groups = {label: runs for label, runs in groups.items() if runs}
        if groups:
            paths.append(plot_groups(groups, out / f"{task_name}.png", title=task_name))
    return paths


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="hierac table", description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog=EPILOG)  # fmt: skip
    parser.add_argument("--quick", action="store_true", help=f"smoke test: {QUICK} unless given explicitly")
    parser.add_argument("--tasks", nargs="+", choices=list(TASKS), default=list(TASKS), help="tasks to run")
    parser.add_argument("--algos", nargs="+", choices=ALGOS, default=list(ALGOS), help="algorithms to run")
    parser.add_argument("--seeds", type=int, help="seeds per cell, 0..N-1 (default 3; quick: 1)")
    parser.add_argument("--steps", type=int, help="env steps per cell (default: each task's budget)")
    parser.add_argument("--episodes", type=int, help="greedy evaluation episodes per cell (default 500)")
    add_arguments(parser)
    parser.add_argument("--out", type=Path, default=Path("results"), help="output folder (default results/)")
    args = parser.parse_args(argv)
    defaults = QUICK if args.quick else {"seeds": 3, "episodes": 500}
    seeds = args.seeds or defaults["seeds"]
    episodes = args.episodes or defaults["episodes"]
    if args.quick and args.out == Path("results"):
        args.out = Path("results/quick")
    todo = [table_cell(t, TASKS[t], a, s, args.steps or (QUICK["steps"] if args.quick else TASKS[t].steps), episodes)
            for t in args.tasks for a in args.algos for s in range(seeds)]  # fmt: skip
    start = time.perf_counter()
    failed = None
    try:
        run_cells(todo, args.out, describe=describe, **options(args))
    except CellsFailed as exc:  # the table still shows every cell that finished
        failed = exc
    except KeyboardInterrupt:
        return 130
    results = load_results(args.out)  # every finished cell, also those of other invocations
    command = command_line("python -m hierac.table", argv)
    table = write_table(results, args.out, command, time.perf_counter() - start)
    plots = write_plots(results, args.out)
    print(f"wrote {table} and {len(plots)} plots in {args.out}")
    if failed is not None:
        print(f"error: {failed}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
