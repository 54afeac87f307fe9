"""What the per-task examples share: command-line options, training into a run folder, greedy evaluation."""

import argparse
import shutil
from pathlib import Path
from typing import Any

import hierac
import hierac_envs  # noqa: F401  (registers hierac_envs/<Name>-v0)

ROOT = Path(__file__).resolve().parent.parent


def train_and_evaluate(tree: str, env_id: str, steps: int, config: dict[str, Any], doc: str) -> dict[str, Any]:
    """Parse ``--steps/--seed/--out/--episodes``, train H-PPO on ``env_id`` with ``action_trees/<tree>``,
    evaluate the greedy policy, print and return its statistics. The agent is in ``<out>/agent.pt``."""
    parser = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=steps, help=f"most env steps to train (default {steps:,})")
    parser.add_argument("--seed", type=int, default=0, help="seed of torch and the envs (default 0)")
    parser.add_argument("--episodes", type=int, default=500, help="greedy evaluation episodes (default 500)")
    parser.add_argument("--out", type=Path, help="run folder, replaced (default runs/<tree>_seed<seed>)")
    args = parser.parse_args()
    out = args.out or ROOT / "runs" / f"{Path(tree).stem}_seed{args.seed}"
    shutil.rmtree(out, ignore_errors=True)
    agent = hierac.train(ROOT / "action_trees" / tree, env_id, total_steps=args.steps, seed=args.seed,
                         config=config, run_dir=out, stop_at_success=0.9)  # fmt: skip
    last = agent.history[-1]
    print(f"trained {last['steps']:,} env steps in {last['time']:.0f} s ({last['sps']:,.0f} steps/s)")
    stats = agent.evaluate(env_id, episodes=args.episodes, seed=12_345)
    print(f"greedy success rate over {stats['episodes']} episodes: {stats['success_rate']:.1%}, "
          f"mean return {stats['mean_return']:.3f}; agent: {out / 'agent.pt'}")  # fmt: skip
    return stats
