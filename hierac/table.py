"""Reproduce the paper's results table: every algorithm on every task, over seeds, evaluated greedily.

    python -m hierac.table --quick              # the whole pipeline in a few minutes (a smoke test)
    python -m hierac.table                      # the full table (hours on 2 cores; resumable)
    python -m hierac.table --tasks moving --algos hppo pdqn --seeds 5 --steps 500000

Each cell (task, algorithm, seed) trains with ``hierac.train(..., algo=...)`` for the same env-step budget,
evaluates the final policy greedily over ``--episodes`` episodes and is written to
``<out>/cells/<task>/<algo>_seed<k>.json`` the moment it finishes; a rerun skips finished cells, so an
interrupted run resumes where it stopped. Then ``<out>/table.md`` (success rate, its SD over seeds, mean
episode reward, with the paper's figures beside them) and one ``<out>/<task>.png`` of success rate and
episode reward against env steps per algorithm are written from all finished cells.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import hierac_envs  # noqa: F401  (registers the tasks, also in worker processes)
from hierac.train import train
from hierac.tree import ActionTree, load_tree

ALGOS = ("hppo", "pdqn", "mpdqn", "paddpg", "dqn")
LABELS = {"hppo": "H-PPO", "pdqn": "P-DQN", "mpdqn": "MP-DQN", "paddpg": "PA-DDPG", "dqn": "DQN"}
TREES = Path(__file__).resolve().parents[1] / "action_trees"


@dataclass(frozen=True)
class Task:
    """One task of the table: env, tree, budget, H-PPO settings and the paper's success rates (%)."""

    env: str
    tree: str  # file in action_trees/
    steps: int  # env steps per cell in the full table
    hppo: dict[str, Any] = field(default_factory=dict)  # HPPOConfig fields
    paper: dict[str, float] = field(default_factory=dict)
    conditioning: str = "none"  # the tree's default head conditioning: "none" (the paper's) or "parent"
    stop_at_success: float | None = None  # stop a cell early at this training success rate (H-PPO only)

    def load_tree(self) -> ActionTree:
        tree = load_tree(TREES / self.tree)
        if self.conditioning == tree.conditioning:
            return tree
        return load_tree({**tree.to_dict(), "conditioning": self.conditioning})


# H-PPO settings per task (the rest: HPPOConfig defaults), tuned on seed 0 (Moving: seed 2) by short sweeps;
# the session-3 probes (Moving, periodic directions, annealing) ran with benchmarks/probe.py.
# Moving, (64, 64) networks: at this 1.5M budget seed 0 ended at 96% training success, 96.6% stochastic but
# 54.0% greedy success; a one-off look pointed at the option argmax stalling where the policy mixes options.
# Annealing the entropy bonus raised seed 0 to 87.7% greedy. Seed 2 never took off with (64, 64) networks
# (1.0% greedy), nor with 16 envs, reward scaling, or an entropy bonus on the option head (0.01: 10.3%; 0.03
# annealed: 1.0%); (128, 128) networks with the bonus annealed won 88.7% greedy, but in a run whose sampler
# kept the Gaussian std at its initial 1 (a bug, fixed in the commit after the probe). With the fix, 1.5M
# steps: results/cells/moving. A one-off look at a rerun of seed 1 (83.2% greedy, 97.4% sampled) found its
# greedy failures stopped just outside the target, braking for ever, where the sampled policy nudges on.
# Session 4, to lift seed 1 (probes, 300 episodes, against 82.0% for a rerun of its cell): gamma 0.98 won
# 90.7% greedy, but as cells (the table command with it, discarded) 55.2 / 92.8 / 1.0%: seeds 0 and 2 took
# off late or not at all; n_epochs 8 won 90.7% but took off only after about 1.2M steps; 2M steps won 87.0%,
# but as cells 95.4 / 84.2 / 78.0%. So the cells keep these settings and 1.5M steps. probe.py with --episodes 500
# reproduces such a cell (checked: seed 2 with gamma 0.98, and with 2M steps).
# Session 5, as cells (500 episodes, greedy %, seeds 0 / 1 / 2, discarded; "x" = never took off, <2%):
# anneal_lr False x / 89.2 / x; critic (256, 256) 93.4 / x / 96.4; the entropy bonus annealed to 0 by half
# the run (ent_anneal_frac 0.5 at commit 77e2355) 95.4 / x / 94.6, with gamma 0.995 93.8 / 90.6 / x; gamma
# 0.995 75.4 / 94.8 / -; gamma 0.999 - / 12.2 / 21.8 (late takeoff, 87% sampled on seed 1); the bonus cut to
# 0 at half the run (ent_stop_frac 0.5; the first half is these cells' own) 83.2 / 86.6 / 95.8. Seed 1 with
# ent_anneal_frac 0.75, or 0.5 with an option-head bonus of 0.01: x. Seed 1 with the paper's (256, 256, 128,
# 64) networks (probe, 300 episodes): 38.3%, still learning. A run that never took off (anneal_lr False,
# seed 2; benchmarks/greedy_failures.py --episodes 40 --seed 7000) turns on 76% of its greedy steps and brakes
# on 4%. Whether a seed takes off, and its greedy rate once it has (75-96%), change with any of these
# settings, so none is kept.
# Session 6: the stall is where the option head stays mixed (sampled, it moves on; greedy, it brakes for ever).
# An entropy penalty on the option head from half the run on (late_ent_coef {action: -0.02}, ent_stop_frac
# 0.5; the first half is the run before) sharpens it, so that the policy trained on is the greedy one: with
# the env of that time (whose time limit truncated; see hierac_envs.moving), 96.8 / 97.6 / 96.0% greedy
# (96.4 / 97.8 / 97.4% sampled), against 93.0 / 83.2 / 93.8% without it. The env now terminates at its time
# limit (the observation carries the step and the limit costs -1: H-PPO's critic had bootstrapped past it
# to values of -5.3 to -6.5 at the limit, benchmarks/values_at_time_limit.py), so every Moving cell was run
# again. With the terminating env these settings won 93.8 / 93.2 / 1.0% greedy as cells: seed 2 never took
# off. Runs until 0.5 training success (the cells' schedule, stopped there or at 900k steps: benchmarks/
# probe.py --takeoff 0.5 900000), seeds 0-5: these settings took off on 3 of 6 seeds by 900k (seed 0 only at
# about 1M; seeds 2 and 5 never); with an entropy bonus of 0.01 on the option head too, on 6 of 6, after
# 202-510k steps (gamma 0.995: seeds 1 and 2 after 362k and 359k; 16 envs: seed 2 after 477k; gae_lambda 0.9:
# seed 2 never; init_log_std -0.5: seed 2 after 758k). Hence the option-head bonus: the first half explores
# the options, the second sharpens them. As cells: 93.8 / 91.4 / 93.4% greedy, 99.0 / 98.0 / 97.2% sampled.
# Football3Level: 98.0% and 93.0% greedy on seeds 0 and 1 after 1M steps (examples/tree_study.py) with the
# Football settings (ent_coef 0.01 had ended at 89.8% greedy). HalfFieldFootball, two levels, was still
# learning at 1M (75.4% and 35.2%), hence 3M. Its directions made periodic, 1.5M steps: seed 2 won 98.0%
# greedy in a run whose sampler kept the powers' std at 1 (a bug, since fixed); with the fix, seed 0 won 80.4%
# (about 60% training success, where the Gaussian tree's seed 0 had about 87%), so the tree keeps Gaussian
# directions. With ent_coef 0.001 seed 2 never scored in 3M steps (0.0% greedy; seeds 0 and 1: 96.2 and 95.4%);
# ent_coef 0.01 annealed to 0 (HALF_FIELD_HPPO) won 98.7% greedy on seed 2 (probe, 300 episodes), hence the cells.
# ChaseAttack, 1M steps: the defaults (lr 3e-4, no entropy bonus) won 2.6% greedy over 3 seeds; lr 1e-3 with
# ent_coef 0.01 won 67.8 / 66.4 / 93.4% greedy with Gaussian directions (93.0% sampled: the greedy mean
# points the wrong way near the seam at +-pi). With the directions periodic: 99.6 / 98.6 / 99.0% greedy and
# 100% sampled (the greedy policy still trailed); annealing the entropy bonus gave seed 1 100% greedy.
MOVING_HPPO = {"learning_rate": 1e-3, "ent_coef": {"action": 0.01, "accelerate": 0.02, "turn": 0.02},
               "anneal_ent": True, "ent_stop_frac": 0.5, "late_ent_coef": {"action": -0.02},
               "hidden_sizes": (128, 128)}  # fmt: skip
CATCH_CHASE_HPPO = {"learning_rate": 1e-3, "ent_coef": 0.01}
CHASE_HPPO = {**CATCH_CHASE_HPPO, "anneal_ent": True}
FOOTBALL_HPPO = {"learning_rate": 1e-3, "ent_coef": 0.001}  # Football3Level (and the tree study's two levels)
HALF_FIELD_HPPO = {**FOOTBALL_HPPO, "ent_coef": 0.01, "anneal_ent": True}
# Every baseline cell: 32 envs and one gradient step (of the paper's 32 transitions) per 32 env steps, i.e. one
# per vector step. With the paper's (256, 256, 128, 64) networks a gradient step costs about 7 ms here (P-DQN),
# so one per env step would make a 1M-step cell take hours; this way a cell takes minutes and each transition
# is still replayed about once on average.
BASELINE_TABLE = {"n_envs": 32, "train_freq": 32}

TASKS: dict[str, Task] = {
    "catching_point": Task("hierac_envs/CatchingPoint-v0", "catching_point.yaml", 1_000_000, CATCH_CHASE_HPPO,
                           paper={"hppo": 96.32, "pdqn": 82.52, "dqn": 6.13}),
    "moving": Task("hierac_envs/Moving-v0", "moving.yaml", 1_500_000, MOVING_HPPO,
                   paper={"hppo": 90.45, "pdqn": 1.56, "dqn": 0.00}),
    "chase_attack": Task("hierac_envs/ChaseAttack-v0", "chase_attack.yaml", 1_000_000, CHASE_HPPO,
                         paper={"hppo": 99.98, "pdqn": 99.85, "dqn": 99.91}),
    "half_field_football": Task("hierac_envs/HalfFieldFootball-v0", "half_field_football.yaml", 3_000_000,
                                HALF_FIELD_HPPO, paper={"hppo": 95.39, "pdqn": 76.31, "dqn": 0.00}),
}  # fmt: skip

EPILOG = "examples:\n  hierac table --quick\n  hierac table --tasks moving chase_attack --seeds 3 --jobs 2"
QUICK = {"steps": 4096, "seeds": 1, "episodes": 20}


def cell_pool(jobs: int) -> ProcessPoolExecutor:
    """Worker processes for cells, started with "spawn": a forked child of a process that has already run
    torch can hang (seen here: a test session's worker never started its cell)."""
    return ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"))


def cell_path(out: Path, task: str, algo: str, seed: int) -> Path:
    return out / "cells" / task / f"{algo}_seed{seed}.json"


def run_cell(task_name: str, task: Task, algo: str, seed: int, steps: int, episodes: int, out: str) -> dict[str, Any]:
    """Train and evaluate one cell and write its JSON atomically to ``cell_path``; returns the cell."""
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
    cell = {"task": task_name, "algo": algo, "seed": seed, "steps": steps, "config": config, "train_time": train_time,
            "eval": stats, "eval_stochastic": stochastic, "curve": curve}  # fmt: skip
    path = cell_path(Path(out), task_name, algo, seed)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(cell, allow_nan=True))
    os.replace(tmp, path)
    return cell


def first_reach(curve: list[dict[str, float]], rate: float) -> tuple[float, float] | None:
    """``(env steps, seconds)`` at the first update where the training success rate over the last 100
    episodes reached ``rate`` (a fraction), or None if it never did."""
    for point in curve:
        if point.get("episodes", 100) >= 100 and point["success_rate"] >= rate:
            return point["steps"], point["time"]
    return None


def load_cells(out: Path) -> list[dict[str, Any]]:
    return [json.loads(p.read_text()) for p in sorted((out / "cells").glob("*/*.json"))]


def _fmt(value: float, spec: str = ".2f") -> str:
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
    """One PNG per task: success rate and episode reward against env steps, one curve per algorithm."""
    from hierac.plot import plot_groups

    paths = []
    for task_name in TASKS:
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
    parser.add_argument("--jobs", type=int, default=1, help="cells trained in parallel processes (default 1)")
    parser.add_argument("--out", type=Path, default=Path("results"), help="output folder (default results/)")
    args = parser.parse_args(argv)
    defaults = QUICK if args.quick else {"seeds": 3, "episodes": 500}
    seeds = args.seeds or defaults["seeds"]
    episodes = args.episodes or defaults["episodes"]
    if args.quick and args.out == Path("results"):
        args.out = Path("results/quick")
    todo = [(t, a, s, args.steps or (QUICK["steps"] if args.quick else TASKS[t].steps))
            for t in args.tasks for a in args.algos for s in range(seeds)]  # fmt: skip
    pending = [c for c in todo if not cell_path(args.out, *c[:3]).exists()]
    print(f"{len(todo)} cells, {len(todo) - len(pending)} already done, {len(pending)} to run", flush=True)
    start = time.perf_counter()
    with cell_pool(args.jobs) as pool:
        futures = [pool.submit(run_cell, t, TASKS[t], a, s, n, episodes, str(args.out)) for t, a, s, n in pending]
        for i, future in enumerate(futures, 1):
            cell = future.result()
            elapsed = time.perf_counter() - start
            eta = elapsed / i * (len(futures) - i)
            rate = cell["eval"]["success_rate"]
            print(
                f"[{i}/{len(futures)}] {cell['task']} {LABELS[cell['algo']]} seed {cell['seed']}: success "
                f"{_fmt(None if rate is None else 100 * rate)}%, reward {cell['eval']['mean_return']:.3f}, "
                f"{cell['train_time']:.0f} s; elapsed {elapsed / 60:.1f} min, eta {eta / 60:.1f} min",
                flush=True,
            )
    cells = load_cells(args.out)  # the table shows every finished cell, also those of other invocations
    command = "python -m hierac.table " + " ".join(argv if argv is not None else sys.argv[1:])
    table = write_table(cells, args.out, command.strip(), time.perf_counter() - start)
    plots = write_plots(cells, args.out)
    print(f"wrote {table} and {len(plots)} plots in {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
