"""What the per-task examples share: command-line options, training into a run folder, greedy evaluation."""

import argparse
import shutil
from pathlib import Path
from typing import Any

import hierac
from hierac.table import Task

ROOT = Path(__file__).resolve().parent.parent
EVAL_SEED = 12_345  # evaluation episodes are seeded apart from the training envs (seeds 0, 1, ...)


def train_and_evaluate(task: Task, doc: str) -> dict[str, Any]:
    """Parse ``--steps/--seed/--out/--episodes``, train H-PPO on ``task`` (its env, tree, settings and budget,
    as in ``hierac.table``), evaluate the greedy policy, print and return its statistics. The agent is saved
    in ``<out>/agent.pt``."""
    parser = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=task.steps, help=f"env steps to train (default {task.steps:,})")
    parser.add_argument("--seed", type=int, default=0, help="seed of torch, numpy and the envs (default 0)")
    parser.add_argument("--episodes", type=int, default=500, help="greedy evaluation episodes (default 500)")
    parser.add_argument("--out", type=Path, help="run folder, replaced (default runs/<tree>_seed<seed>)")
    args = parser.parse_args()
    out = args.out or ROOT / "runs" / f"{Path(task.tree).stem}_seed{args.seed}"
    shutil.rmtree(out, ignore_errors=True)
    agent = hierac.train(task.load_tree(), task.env, total_steps=args.steps, seed=args.seed, config=task.hppo,
                         run_dir=out, stop_at_success=task.stop_at_success)  # fmt: skip
    last = agent.history[-1]
    print(f"trained {last['steps']:,} env steps in {last['time']:.0f} s ({last['sps']:,.0f} steps/s); training "
          f"success over the last 100 episodes {last['success_rate']:.0%}")  # fmt: skip
    stats = agent.evaluate(task.env, episodes=args.episodes, seed=EVAL_SEED)
    paper = f"; the paper's H-PPO: {task.paper['hppo']:.2f}%" if "hppo" in task.paper else ""
    print(f"greedy success rate over {stats['episodes']} episodes: {stats['success_rate']:.1%}, mean return "
          f"{stats['mean_return']:.3f}{paper}; agent: {out / 'agent.pt'}")  # fmt: skip
    return stats
